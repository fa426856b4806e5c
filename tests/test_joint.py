"""The joint estimator (twin.solvers.joint) on a synthetic docking cell with a known truth: the
observations are made here by independent geometry (ray angles, line–plane intersections,
OpenCV's projection), never by the estimator's forward model."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from conftest import DEFAULT
from twin.cell.compose import plunger_mounts
from twin.cell.layout import feature_points
from twin.kernel.errors import ScenarioError, SolverError
from twin.scenario import load_scenario
from twin.solvers import joint, lug_in_fork
from twin.solvers.rays import azimuth_elevation
from twin.solvers.uncertainty import pose_log
from twin.kernel.transforms import inv_T, make_T, rotvec_to_matrix

SCENARIO = "scenarios/fork_lug_docking.toml"
N_SOLVES = 2000


def _exp(e):
    return make_T(rotvec_to_matrix(np.asarray(e[:3], float)), np.asarray(e[3:], float))


class Cell:
    """A docking cell's design and a drawn truth: the fixture, the part just off its target."""

    def __init__(self, sigmas: joint.Sigmas | None = None):
        s = load_scenario(SCENARIO)
        f = feature_points(s)
        self.t_half = s.part.lug_thickness / 2.0
        self.zero_reach = 0.01
        self.mounts = plunger_mounts(s.part, s.forks)
        self.tx = {}
        for i, t in enumerate(s.igps.transmitters, start=1):
            yaw = np.radians(t.yaw_deg)
            R = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
            self.tx[f"T{i}"] = make_T(R, np.asarray(t.position_m, float))
        self.rec_fixture = feature_points(s).fixture_named()
        self.rec_part = f.named()
        self.K = np.array([[3636.0, 0.0, 1294.0], [0.0, 3636.0, 970.0], [0.0, 0.0, 1.0]])
        forks = []
        for o in f.lug_holes:
            # the camera on the fork's +y side, looking along −y at the lug's near face
            R_cam = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])  # columns: x, y, z (optical)
            T_fc = make_T(R_cam, o + np.array([0.0, 0.15, 0.0]))
            forks.append(joint.Fork(o, self.mounts, self.zero_reach, self.t_half, self.K, T_fc))
        self.sigmas = sigmas or joint.Sigmas(
            angle_fixture=2.2e-5, angle_part=2.2e-5, travel=2.3e-6, centre_px=0.38, tx_position=3e-5,
            tx_angle=4.8e-6, mount=2.5e-5, feature_position=3.5e-5, feature_angle=1.7e-4,
            cam_position=1e-5, cam_angle=8.7e-5, principal_px=0.5, part_strain=2.7e-5, fixture_strain=1.4e-5)
        self.design = joint.Design(self.tx, self.rec_fixture, self.rec_part, tuple(forks), self.sigmas)
        self.X = make_T(rotvec_to_matrix(np.radians([0.01, -0.02, 0.015])), [2.00004, -0.00003, 1.56002])
        self.E = make_T(rotvec_to_matrix(np.radians([0.004, -0.006, 0.003])), [0.00012, -0.00008, 0.00005])

    def observe(self, rng=None, nuisance: bool = False):
        """Observations of the truth; with `rng`, every observation's noise and (with
        `nuisance`) every prior's drawn deviation, at the stated 1σ."""
        s = self.sigmas
        g = (lambda sig, n: rng.normal(0.0, sig, n)) if rng is not None else (lambda sig, n: np.zeros(n))
        gn = g if nuisance else (lambda sig, n: np.zeros(n))
        tx_true = {t: T @ _exp(np.r_[gn(s.tx_angle, 3), gn(s.tx_position, 3)]) for t, T in self.tx.items()}
        P = self.X @ self.E
        # the part grows about its origin, the fixture about its forks' centroid
        anchor = np.mean([f.origin for f in self.design.forks], axis=0)
        g_part, g_fix = 1.0 + gn(s.part_strain, 1)[0], 1.0 + gn(s.fixture_strain, 1)[0]
        grow_part = lambda p: g_part * p  # noqa: E731
        grow_fix = lambda p: anchor + g_fix * (p - anchor)  # noqa: E731

        def angles(rec, T_body, sigma, grow):
            out = {}
            for name, p in rec.items():
                w = T_body[:3, :3] @ (grow(p) + gn(s.mount, 3)) + T_body[:3, 3]
                out[name] = {}
                for t, T in tx_true.items():
                    az, el = azimuth_elevation(inv_T(T)[:3, :3] @ w + inv_T(T)[:3, 3])
                    out[name][t] = np.array([az, el]) + g(sigma, 2)
            return out

        travel, centres = [], []
        for f in self.design.forks:
            L = inv_T(make_T(p=grow_fix(f.origin))) @ self.E @ make_T(p=grow_part(f.origin)) \
                @ _exp(np.r_[gn(s.feature_angle, 3), gn(s.feature_position, 3)])
            n, c = L[:3, :3] @ np.array([0.0, 1.0, 0.0]), L[:3, 3]
            face_pt = c - self.t_half * n
            row = []
            for m in f.mounts:   # the line m + s·y meets the face plane
                s_hit = np.dot(face_pt - m, n) / n[1]
                row.append(s_hit - f.zero_reach)
            travel.append(np.array(row) + g(s.travel, 4))
            T_fc = f.T_fixture_cam @ _exp(np.r_[gn(s.cam_angle, 3), gn(s.cam_position, 3)])
            K = f.K.copy()
            K[:2, 2] += gn(s.principal_px, 2)
            near = grow_fix(f.origin) + c + self.t_half * n
            T_cf = inv_T(T_fc)
            rvec, _ = cv2.Rodrigues(T_cf[:3, :3])
            uv, _ = cv2.projectPoints(near[None], rvec, T_cf[:3, 3], K, None)
            centres.append(uv.reshape(2) + g(s.centre_px, 2))
        return joint.Observations(angles(self.rec_fixture, self.X, s.angle_fixture, grow_fix),
                                  angles(self.rec_part, P, s.angle_part, grow_part), np.array(travel), np.array(centres))

    def guesses(self):
        """First guesses a millimetre and a few hundredths of a degree off (the iGPS's)."""
        return self.X @ _exp([2e-4, -1e-4, 3e-4, 1e-3, -5e-4, 8e-4]), self.E @ _exp([-3e-4, 2e-4, 1e-4, -8e-4, 6e-4, 1e-3])


def _err(res, cell):
    """ε with E_true = E_est·exp(ε)."""
    return pose_log(inv_T(res.E) @ cell.E)


def test_noise_free_recovers_the_truth():
    cell = Cell()
    res = joint.solve(cell.observe(), cell.design, *cell.guesses())
    assert np.abs(_err(res, cell)).max() < 1e-9
    assert np.abs(pose_log(inv_T(res.T_world_fixture) @ cell.X)).max() < 1e-9
    assert res.blunders == []
    # the covariance split by source sums to the whole
    np.testing.assert_allclose(sum(res.by_source.values()), res.cov, rtol=1e-9, atol=1e-30)


def test_the_paper_pipeline_reads_the_same_synthetic_observations():
    """The synthetic plungers and camera follow the conventions of the paper's per-fork
    estimate: noise-free, it gives back each lug's true α, γ and hole offset."""
    from twin.solvers import plane_angles
    cell = Cell()
    obs = cell.observe()
    for k, f in enumerate(cell.design.forks):
        g = lug_in_fork.ForkGeometry(f.mounts, np.array([0.0, 1.0, 0.0]), f.zero_reach, f.half_thickness,
                                     np.eye(3), f.origin)
        est = lug_in_fork.estimate(obs.travel[k], obs.centre_px[k], f.K, f.T_fixture_cam, g)
        T_o = make_T(p=f.origin)
        L = inv_T(T_o) @ cell.E @ T_o
        a, gm = plane_angles.normal_angles(L[:3, :3])
        assert est.alpha == pytest.approx(a, abs=1e-10) and est.gamma == pytest.approx(gm, abs=1e-10)
        np.testing.assert_allclose(est.delta, L[:3, 3], atol=1e-9)


def test_predicted_covariance_matches_2000_noisy_solves():
    """Every observation's noise and every prior's deviation drawn at its stated 1σ: the
    errors' empirical covariance matches the predicted one (each variance within 10 %, the
    mean NEES 6 within 5 %) — too small a spread fails as surely as too large."""
    cell = Cell()
    rng = np.random.default_rng(20261212)
    guesses = cell.guesses()
    errs, covs = [], []
    for _ in range(N_SOLVES):
        res = joint.solve(cell.observe(rng, nuisance=True), cell.design, *guesses)
        errs.append(_err(res, cell))
        covs.append(res.cov)
    errs, P = np.array(errs), np.mean(covs, axis=0)
    ratio = np.var(errs, axis=0) / np.diag(P)
    assert np.all(np.abs(ratio - 1.0) < 0.10), ratio
    nees = np.mean([e @ np.linalg.solve(c, e) for e, c in zip(errs, covs)])
    assert abs(nees - 6.0) < 0.3, nees


@pytest.mark.parametrize("which", ["igps", "plunger", "camera", "all"])
def test_a_planted_blunder_is_named_and_the_pose_recovered(which):
    cell = Cell()
    rng = np.random.default_rng(7)
    clean = cell.observe(rng, nuisance=True)
    ref = joint.solve(clean, cell.design, *cell.guesses())
    angles_part = {n: dict(v) for n, v in clean.angles_part.items()}
    travel, centre = clean.travel.copy(), clean.centre_px.copy()
    planted = []
    if which in ("igps", "all"):
        angles_part["P_A4"]["T2"] = angles_part["P_A4"]["T2"] + np.radians([60.0 / 3600.0, 0.0])  # 60″
        planted.append("iGPS P_A4 / T2")
    if which in ("plunger", "all"):
        travel[1, 2] += 0.1e-3    # a chip under the tip
        planted.append("plunger 2.3")
    if which in ("camera", "all"):
        centre[2] += [8.0, -5.0]  # the fit locked on a burr
        planted.append("camera 3")
    bad = joint.Observations(clean.angles_fixture, angles_part, travel, centre)
    res = joint.solve(bad, cell.design, *cell.guesses())
    assert sorted(res.blunders) == sorted(planted)
    sd = np.sqrt(np.diag(ref.cov))
    assert np.all(np.abs(_err(res, cell)) < 4.0 * sd)           # recovered: within the prediction
    assert np.all(np.abs(_err(res, cell) - _err(ref, cell)) < sd)  # and close to the clean solve


def test_bad_inputs_are_refused():
    cell = Cell()
    obs = cell.observe()
    with pytest.raises(SolverError, match="too few iGPS"):
        joint.solve(joint.Observations({}, {}, obs.travel, obs.centre_px), cell.design, *cell.guesses())
    import dataclasses
    zero = dataclasses.replace(cell.design, sigmas=dataclasses.replace(cell.sigmas, travel=0.0))
    with pytest.raises(SolverError, match="1σ must be positive"):
        joint.solve(obs, zero, *cell.guesses())


def test_the_requirement_is_the_modelled_joints_pin_fit():
    """Issue 41: the joint's requirement is computed from the pin's and the bores' ISO 286
    sizes, which belong to the modelled joint. ISO 286-2's published limits: Ø30 H8 0/+33 µm,
    Ø30 f7 −20/−41 µm, Ø32 H8 0/+39 µm, Ø32 f7 −25/−50 µm. The default (an f7 pin in H8 bores
    at Ø30: the ears' Ø32 holes take Ø30 H8 bushes) allows the lug-hole axis 10 + 10 = 20 µm
    from the ears', radially (coaxiality Ø0.040 mm), and atan(20 µm / 20 mm) of tilt. A lug
    planted at that offset is in; 10 µm past it, out."""
    from twin.kernel.fits import PinFit, limits
    from twin.scenario import load_scenario
    from twin.solvers import joints

    um = lambda spec: tuple(round((v - float(spec.split()[0]) * 1e-3) * 1e6, 6) for v in limits(spec))  # noqa: E731
    assert um("30 H8") == (0.0, 33.0) and um("30 f7") == (-41.0, -20.0)
    assert um("32 H8") == (0.0, 39.0) and um("32 f7") == (-50.0, -25.0)
    s = load_scenario(DEFAULT)
    fit = s.joints.pin_fit()
    assert fit.radial_offset == pytest.approx(20e-6, abs=1e-12)
    assert fit.coaxiality_zone == pytest.approx(40e-6, abs=1e-12)
    req = joints.requirement_of(fit, s.part.lug_thickness, s.joints.gap)
    assert np.degrees(req.tilt) == pytest.approx(np.degrees(np.arctan(0.020 / 20.0)), abs=1e-12)
    lug = joints.LugGeometry(s.part.lug_thickness, s.forks.clearance, s.part.lug_width / 2.0)
    for direction in (np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, -1.0]), np.array([0.6, 0.0, 0.8])):
        at = joints.rate(joints.figures(direction * (fit.radial_offset - 1e-9), 0.0, 0.0, lug), req, lug)
        past = joints.rate(joints.figures(direction * (fit.radial_offset + 10e-6), 0.0, 0.0, lug), req, lug)
        assert at["meets"] and not past["meets"]
    with pytest.raises(ScenarioError, match="interference"):
        PinFit(limits("30 h7"), limits("30 f7"), limits("30 H8"))


def test_a_line_reamed_joint_is_judged_by_its_ream_allowance():
    """`joints.requirement = "ream"`: holes drilled 0.3 mm undersize and line-reamed after
    positioning clean up while the lug-hole axis stands within 0.15 mm of the ears' at each face
    (coaxiality Ø0.30 mm); a lug there is in, 10 µm past it out, and the report says what sets it."""
    from twin.scenario import load_scenario
    from twin.solvers import joints

    s = load_scenario(DEFAULT, {"joints.requirement": "ream", "joints.ream_allowance_mm": 0.3})
    req = joints.requirement_of(s.joints.limit(), s.part.lug_thickness, s.joints.gap)
    assert req.coaxiality == pytest.approx(150e-6, abs=1e-12) and "reaming allowance" in req.source
    assert np.degrees(req.tilt) == pytest.approx(np.degrees(np.arctan(0.15 / 20.0)), abs=1e-12)
    lug = joints.LugGeometry(s.part.lug_thickness, s.forks.clearance, s.part.lug_width / 2.0)
    for direction in (np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])):
        at = joints.rate(joints.figures(direction * (150e-6 - 1e-9), 0.0, 0.0, lug), req, lug)
        past = joints.rate(joints.figures(direction * (150e-6 + 10e-6), 0.0, 0.0, lug), req, lug)
        assert at["meets"] and not past["meets"]
    fit = joints.requirement_of(load_scenario(DEFAULT).joints.limit(), s.part.lug_thickness, s.joints.gap)
    assert fit.coaxiality == pytest.approx(20e-6, abs=1e-12)   # the default stays the pin's fit
    assert (req.kind, fit.kind) == ("ream", "fit")
    # the sign-off asks the question the requirement answers
    from twin.reports.sign_off import verdict

    so = {"joints_in": 2, "joints": 3, "kc": {"worst_mm": 0.1, "in_tolerance": True, "tolerance_mm": 0.2},
          "believed": {}}
    reamed = verdict({"status": "docked", "sign_off": so, "requirement": {"kind": "ream"}})
    pinned = verdict({"status": "docked", "sign_off": so, "requirement": {"kind": "fit"}})
    assert "2 of 3 joints' holes would clean up" in reamed and "pins" not in reamed
    assert "2 of 3 pins would go in" in pinned


@pytest.mark.parametrize("key, value, msg", [
    ("lug_bore", "32 H8", "not the modelled lug hole"),
    ("ear_bore", "35 H8", "larger than the modelled ear hole"),
    ("pin", "30 x7", "ISO 286-2 table"),
    ("pin", "thirty", "not an ISO 286 size"),
    ("requirement", "press", "requirement"),
])
def test_a_fit_that_is_not_the_modelled_joints_is_refused(tmp_path, key, value, msg):
    from twin.scenario import load_scenario

    f = tmp_path / "s.toml"
    f.write_text(f'base = "{DEFAULT}"\n[joints]\n{key} = "{value}"\n')
    with pytest.raises(ScenarioError, match=msg):
        load_scenario(f)
