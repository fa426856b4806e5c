"""Will the pin go in, and the best these parts allow (issue 23): `solvers.joints` on known
lug poses, and `solvers.floor` on synthetic parts whose truth is known."""

import numpy as np
import pytest

from twin.solvers import floor, joints
from twin.solvers.uncertainty import pose_exp
from twin.kernel.transforms import make_T, transform_points

LUG = joints.LugGeometry(thickness=0.02, clearance=0.5e-3, face_half_width=0.04)
REQ = joints.Requirement(coaxiality=20e-6, tilt=np.radians(0.0573), gap=0.0)
HOLES = np.array([[-2.15, -0.7, 1.4], [-2.15, 0.0, 1.6], [-2.15, 0.7, 1.4]])
KCS = np.array([[0.0, 1.0, 1.45], [-1.8, 0.4, 1.5], [0.0, -1.0, 1.45], [1.8, -0.4, 1.5], [1.8, 1.0, 1.45]])
T_WT = make_T(p=[5.0, 4.0, 1.2])


def setting(part_error=np.zeros(6), lug_errors=None):
    """The part off its target by `part_error` (ξ), each lug off its CAD by `lug_errors`."""
    T_wp = T_WT @ pose_exp(np.asarray(part_error, float))
    dev = lug_errors if lug_errors is not None else [np.eye(4)] * 3
    lugs = np.array([T_wp @ make_T(p=h) @ d for h, d in zip(HOLES, dev)])
    forks = np.array([T_WT @ make_T(p=h) for h in HOLES])
    return floor.Setting(T_wp, lugs, forks, KCS, transform_points(T_WT, KCS), LUG, REQ)


# --------------------------------------------------------------------------- one joint

def test_a_lug_offset_and_tilted_reads_its_coaxiality_at_each_face():
    """Δa = 10 µm and a flip α = 0.5 mrad tilt the hole axis towards z: at the faces y = ±10 mm
    the axis is 10 µm off in x and ±5 µm in z."""
    alpha = 0.5e-3
    f = joints.figures(np.array([10e-6, 0.0, 0.0]), alpha, 0.0, LUG)
    expect = np.hypot(10e-6, np.tan(alpha) * 0.01)
    assert f["coaxiality"] == pytest.approx([expect, expect], rel=1e-9)
    assert f["tilt"] == pytest.approx(alpha, rel=1e-12)
    # centred (Δb = 0), the tilt closes each 0.25 mm gap by tan α × 40 mm
    assert f["gaps"] == pytest.approx([0.25e-3 - 0.04 * np.tan(alpha)] * 2, rel=1e-9)
    f = joints.figures(np.array([0.0, 0.1e-3, 0.0]), 0.0, 0.0, LUG)
    assert f["gaps"] == pytest.approx([0.35e-3, 0.15e-3], rel=1e-9)   # pushed 0.1 mm towards +y


@pytest.mark.parametrize("offset, meets", [(19.9e-6, True), (20.1e-6, False)])
def test_the_requirement_is_met_up_to_its_limit_and_not_beyond(offset, meets):
    f = joints.figures(np.array([0.0, 0.0, offset]), 0.0, 0.0, LUG)
    r = joints.rate(f, REQ, LUG)
    assert r["meets"] is meets
    assert r["margins"]["coaxiality"] == pytest.approx(20e-6 - offset, abs=1e-15)
    assert r["used"] == pytest.approx(offset / 20e-6, rel=1e-9)
    # a lug bearing on its ear is out, however coaxial
    pushed = joints.figures(np.array([0.0, 0.26e-3, 0.0]), 0.0, 0.0, LUG)
    assert joints.rate(pushed, REQ, LUG)["meets"] is False


@pytest.mark.parametrize("offset, sd, proven", [
    (5e-6, 2e-6, True),      # 5 µm read, U = 2.45 × 2 µm = 4.9 µm: 9.9 µm ≤ 20 µm
    (15e-6, 2.1e-6, False),  # in as read (15 µm), but within U (5.1 µm) of the limit
    (0.0, 8.2e-6, False),    # U alone (20.1 µm) above the limit: no reading can prove it
])
def test_a_joint_is_proven_in_only_inside_its_limits_by_their_expanded_uncertainty(offset, sd, proven):
    """ISO 14253-1's rule for proving conformity: the reading inside the limit by U (95 %).
    The coaxiality's U is the radial 95 % of its σ per axis (√χ²₂ = 2.448)."""
    f = joints.figures(np.array([0.0, 0.0, offset]), 0.0, 0.0, LUG)
    assert joints.rate(f, REQ, LUG)["meets"]
    u = joints.expanded(np.array([sd, 0.1e-6, sd]), np.zeros(2), LUG)
    assert u["coaxiality"] == pytest.approx(2.447746830680816 * sd, rel=1e-12)
    assert joints.proven(f, u, REQ) is proven


def test_a_gap_and_a_tilt_are_proven_by_their_own_expanded_uncertainty():
    """A lug pushed to 5 µm of its ear is in; with Δb's 1σ of 3 µm (U = 5.9 µm) it is not proven,
    with 2 µm (U = 3.9 µm) it is. A tilt read at 0.05° against 0.0573° is proven only while the
    tilt's U, 2.448 × its σ per axis, is below the 0.0073° left."""
    f = joints.figures(np.array([0.0, 0.245e-3, 0.0]), 0.0, 0.0, LUG)   # gaps 0.495 and 0.005 mm
    assert joints.rate(f, REQ, LUG)["meets"]
    assert not joints.proven(f, joints.expanded(np.array([0.0, 3e-6, 0.0]), np.zeros(2), LUG), REQ)
    assert joints.proven(f, joints.expanded(np.array([0.0, 2e-6, 0.0]), np.zeros(2), LUG), REQ)
    tilted = joints.figures(np.zeros(3), np.radians(0.05), 0.0, LUG)
    assert joints.proven(tilted, joints.expanded(np.zeros(3), np.radians([0.002, 0.002]), LUG), REQ)
    assert not joints.proven(tilted, joints.expanded(np.zeros(3), np.radians([0.004, 0.004]), LUG), REQ)


# --------------------------------------------------------------------------- the floor

def test_with_no_tolerances_both_floor_poses_are_the_design():
    s = setting(part_error=[1e-4, -2e-4, 5e-5, 3e-4, -1e-4, 2e-4])
    achieved = floor.evaluate(s)
    xi, hole = floor.hole_on_hole(s)
    best = floor.best_kcs(s, xi)
    assert achieved.kc.max() > 1e-4 and not achieved.all_in      # the part is off by ~0.3 mm
    for p in (hole, best):
        assert p.kc.max() < 1e-10 and p.all_in
        assert np.allclose(p.T_world_part, T_WT, atol=1e-10)


def test_a_lug_planted_far_off_fails_its_joint_even_at_the_floor():
    """Lug 2 machined 0.1 mm off in z (5× the 20 µm requirement): no rigid pose of the part
    puts it in its fork, so the hole-on-hole fit leaves it out and no pose meets every joint."""
    s = setting(lug_errors=[np.eye(4), make_T(p=[0.0, 0.0, 1e-4]), np.eye(4)])
    xi, hole = floor.hole_on_hole(s)
    assert not hole.joints[1]["meets"] and max(hole.joints[1]["coaxiality"]) > REQ.coaxiality
    assert floor.best_kcs(s, xi) is None


@pytest.mark.parametrize("seed", range(4))
def test_neither_floor_pose_is_worse_than_the_achieved_one_on_its_own_objective(seed):
    """Lugs off by a few µm (inside the requirement), the part where a docking left it: the
    hole-on-hole fit fits the holes at least as well, the best-KC pose places the KCs at least
    as well while every joint stays in."""
    rng = np.random.default_rng(seed)
    lugs = [make_T(p=rng.normal(0.0, 4e-6, 3)) for _ in range(3)]
    s = setting(part_error=np.r_[rng.normal(0.0, 2e-6, 3), rng.normal(0.0, 3e-6, 3)], lug_errors=lugs)
    achieved = floor.evaluate(s)
    xi, hole = floor.hole_on_hole(s)
    best = floor.best_kcs(s, xi)
    holes_sq = lambda x: float(np.sum(floor._hole_residuals(s, x / floor.SCALE) ** 2))  # noqa: E731
    assert holes_sq(xi) <= holes_sq(np.zeros(6)) + 1e-12
    assert achieved.all_in, [j["used"] for j in achieved.joints]
    assert best is not None and best.all_in
    assert np.mean(best.kc ** 2) <= np.mean(achieved.kc ** 2) + 1e-18
    assert np.mean(best.kc ** 2) <= np.mean(hole.kc ** 2) + 1e-18
    # and the parts' own tolerances do leave something: the hole fit is not the design
    assert hole.kc.max() > 1e-6


@pytest.mark.parametrize("seed", [2, 3, 4])
def test_the_best_kc_fit_converges_where_a_joint_limits_it(seed):
    """Lugs off by ~12 µm: the best-KC pose rides a joint's limit. Started 1 nm / 1 nrad apart,
    the fit lands on the same pose to 0.05 nm at the worst KC (with SLSQP's own forward
    differences it ended 2–9 nm apart on these seeds: its line search stopped short)."""
    rng = np.random.default_rng(seed)
    lugs = [make_T(p=rng.normal(0.0, 12e-6, 3)) for _ in range(3)]
    s = setting(part_error=np.r_[rng.normal(0.0, 2e-6, 3), rng.normal(0.0, 3e-6, 3)], lug_errors=lugs)
    xi, hole = floor.hole_on_hole(s)
    a, b = floor.best_kcs(s, xi), floor.best_kcs(s, xi + 1e-9)
    assert a is not None and b is not None
    margin = min(min(j["margins"].values()) for j in a.joints)
    assert abs(margin) < 1e-9   # on a joint's limit (to the fit's 1e-3 µm acceptance)
    assert a.kc.max() > 1e-6 and abs(a.kc.max() - b.kc.max()) < 5e-11


@pytest.mark.parametrize("seed", [2, 3, 4])
def test_the_hole_on_hole_fit_does_not_depend_on_where_the_part_was(seed):
    """The fit is weakly determined about the line through the holes, with the KCs 2.6 m
    off it: the part left 1 nm / 1 nrad elsewhere, its fitted pose puts the worst KC within
    0.01 µm of the same place (with forward differences it moved by up to 0.95 µm on these seeds)."""
    rng = np.random.default_rng(seed)
    lugs = [make_T(p=rng.normal(0.0, 12e-6, 3)) for _ in range(3)]
    error = np.r_[rng.normal(0.0, 2e-6, 3), rng.normal(0.0, 3e-6, 3)]
    _, a = floor.hole_on_hole(setting(part_error=error, lug_errors=lugs))
    _, b = floor.hole_on_hole(setting(part_error=error + 1e-9, lug_errors=lugs))
    assert a.kc.max() > 1e-6 and abs(a.kc.max() - b.kc.max()) < 1e-8
