"""Hexapod kinematics as plain functions: round trips, Jacobian, workspace checks."""

import numpy as np
import pytest

from twin.cell.layout import hexapod_as_built, hexapod_nominal
from twin.kernel.errors import WorkspaceError
from twin.jobs.hexapod_check import random_poses
from twin.kernel.hexapod_geometry import (check_workspace, forward_kinematics, leg_jacobian, leg_lengths,
                                   leg_rates_along, leg_vectors_along, workspace_violations)
from twin.kernel.transforms import T_from_pose_vector, make_T, rotvec_to_matrix


def _random_pose(rng, home):
    return random_poses(rng, 1, translation=0.05, rotation=np.radians(2.0), T_home=home)[0]


def test_fk_inverts_ik_to_1e9(default_scenario):
    rng = np.random.default_rng(1)
    g = hexapod_as_built(default_scenario.hexapod, np.random.default_rng(2))
    for _ in range(50):
        T = _random_pose(rng, g.T_base_home)
        T_fk = forward_kinematics(g, leg_lengths(g, T))
        assert np.max(np.abs(T_fk[:3, 3] - T[:3, 3])) < 1e-9
        assert np.max(np.abs(T_fk[:3, :3] - T[:3, :3])) < 1e-9


def test_jacobian_matches_finite_differences(default_scenario):
    g = hexapod_nominal(default_scenario.hexapod)
    T = _random_pose(np.random.default_rng(3), g.T_base_home)
    J = leg_jacobian(g, T)
    h = 1e-7
    for i in range(6):
        dx = np.zeros(6)
        dx[i] = h
        Tp = make_T(rotvec_to_matrix(dx[3:]) @ T[:3, :3], T[:3, 3] + dx[:3])
        Tm = make_T(rotvec_to_matrix(-dx[3:]) @ T[:3, :3], T[:3, 3] - dx[:3])
        np.testing.assert_allclose((leg_lengths(g, Tp) - leg_lengths(g, Tm)) / (2 * h), J[:, i], atol=1e-7)


def test_batched_ik_and_rates_equal_single_pose_ones(default_scenario):
    g = hexapod_nominal(default_scenario.hexapod)
    rng = np.random.default_rng(4)
    Ts = [_random_pose(rng, g.T_base_home) for _ in range(5)]
    R, p = np.array([T[:3, :3] for T in Ts]), np.array([T[:3, 3] for T in Ts])
    twist = rng.normal(size=(5, 6))
    v = leg_vectors_along(g, R, p)
    rates = leg_rates_along(g, R, v, twist)
    for i, T in enumerate(Ts):
        np.testing.assert_allclose(np.linalg.norm(v[i], axis=1), leg_lengths(g, T), rtol=0, atol=1e-15)
        np.testing.assert_allclose(rates[i], leg_jacobian(g, T) @ twist[i], rtol=1e-12, atol=1e-15)


def test_workspace_limits(default_scenario):
    g = hexapod_nominal(default_scenario.hexapod)
    assert workspace_violations(g, g.T_base_home) == []
    up = g.T_base_home.copy()
    up[2, 3] += 0.2  # legs need ~+180 mm, stroke is ±125 mm
    problems = workspace_violations(g, up)
    assert len(problems) == 6 and all("stroke" in p for p in problems)
    with pytest.raises(WorkspaceError, match="test pose"):
        check_workspace(g, up, "test pose")
    tilt = g.T_base_home @ T_from_pose_vector([0, 0, 0, np.radians(60), 0, 0])
    assert any("joint tilts" in p for p in workspace_violations(g, tilt))


def test_as_built_geometry_is_seeded(default_scenario):
    cfg = default_scenario.hexapod
    a = hexapod_as_built(cfg, np.random.default_rng(7))
    b = hexapod_as_built(cfg, np.random.default_rng(7))
    c = hexapod_as_built(cfg, np.random.default_rng(8))
    assert np.array_equal(a.base_anchors, b.base_anchors) and np.array_equal(a.zero_offsets, b.zero_offsets)
    assert not np.array_equal(a.base_anchors, c.base_anchors)
    nominal = hexapod_nominal(cfg)
    err = (a.base_anchors - nominal.base_anchors) * 1e3
    assert 0.005 < err.std() < 0.2  # drawn at anchor_error_mm = 0.05


def _calibration_data(geo, true, rng, n, rotation=True, pose_noise=0.0, reach=(0.1, 6.0)):
    """n poses about home (within ±reach [m, °] per axis, or translations alone), the true
    machine's encoder readings at them, the poses as measured (`pose_noise` [m] on the
    position)."""
    from twin.kernel.transforms import T_from_pose_vector

    T, q = [], []
    for _ in range(n):
        d = np.r_[rng.uniform(-reach[0], reach[0], 3), rng.uniform(-1, 1, 3) * np.radians(reach[1]) * rotation]
        Tk = geo.T_base_home @ T_from_pose_vector(d)
        q.append(leg_lengths(true, Tk) - true.encoder_zero)
        Tm = Tk.copy()
        Tm[:3, 3] += rng.normal(0.0, pose_noise, 3)
        T.append(Tm)
    return np.array(T), np.array(q)


def test_the_calibration_recovers_planted_parameters_within_their_intervals(default_scenario):
    """Issue 41: the hexapod's 42 parameters identified from measured poses. Planted: 50 µm
    (1σ) anchor errors and 30 µm zero errors; 40 poses over ±100 mm and ±6°, measured with 2 µm
    position noise. Every parameter is separated, and the planted values lie within their 99.9 %
    intervals (a calibration that claims too little uncertainty fails as surely as one that is
    wrong). Over a docking's ±40 mm and ±2° the same poses cannot tell each leg's base joint,
    moved along its leg, from its zero length: six directions, named."""
    from twin.solvers.hexapod_calibration import identify

    rng = np.random.default_rng(41)
    geo = hexapod_nominal(default_scenario.hexapod)
    true = geo.with_errors(rng.normal(0, 50e-6, (6, 3)), rng.normal(0, 50e-6, (6, 3)), rng.normal(0, 30e-6, 6))
    T, q = _calibration_data(geo, true, rng, 40, pose_noise=2e-6)
    cal = identify(geo, T, q)
    assert cal.separated.all() and cal.unseparated == ()
    planted = np.concatenate([true.base_anchors.ravel(), true.platform_anchors.ravel(), true.encoder_zero])
    z = (cal.parameters - planted) / cal.sigma
    assert np.max(np.abs(z)) < 3.3, np.max(np.abs(z))
    assert 0.3 < np.sqrt(np.mean(z ** 2)) < 3.0            # the intervals are not vastly too wide either
    # the identified machine predicts the true one's poses better than the drawing does
    Tc, qc = _calibration_data(geo, true, rng, 10)
    from twin.kernel.hexapod_geometry import forward_kinematics
    from twin.kernel.transforms import pose_error

    err = lambda g: max(pose_error(Tk, forward_kinematics(g, g.encoder_zero + qk, T_guess=Tk))[0]  # noqa: E731
                        for Tk, qk in zip(Tc, qc))
    assert err(cal.geometry) < 10e-6 < err(geo)
    small = identify(geo, *_calibration_data(geo, true, rng, 40, pose_noise=2e-6, reach=(0.04, 2.0)))
    assert len(small.unseparated) == 6
    assert all(any(g.startswith("base joint") for g in grp) and any("zero length" in g for g in grp)
               for grp in small.unseparated)


def test_the_calibration_names_what_translations_alone_cannot_separate(default_scenario):
    """Poses that only translate the platform see each base and platform joint only through
    their difference: 18 directions the poses cannot separate. They are named (each base joint
    coordinate with its platform joint's) and left at the drawing's values, not guessed; the
    zero lengths and the differences are still found."""
    from twin.solvers.hexapod_calibration import identify

    rng = np.random.default_rng(42)
    geo = hexapod_nominal(default_scenario.hexapod)
    true = geo.with_errors(rng.normal(0, 50e-6, (6, 3)), rng.normal(0, 50e-6, (6, 3)), rng.normal(0, 30e-6, 6))
    T, q = _calibration_data(geo, true, rng, 30, rotation=False)
    cal = identify(geo, T, q)
    assert len(cal.unseparated) == 18
    for group in cal.unseparated:
        kinds = {g.split(" joint ")[0] for g in group}
        assert kinds == {"base", "platform"}, group
    assert not cal.separated[:36].any() and cal.separated[36:].all()
    nominal = np.concatenate([geo.base_anchors.ravel(), geo.platform_anchors.ravel()])
    diff_true = (true.platform_anchors - true.base_anchors).ravel()
    cal_b, cal_a = cal.parameters[:18].reshape(6, 3), cal.parameters[18:36].reshape(6, 3)
    assert np.allclose((cal_a - cal_b).ravel(), diff_true, atol=1e-9)     # the difference is found
    assert np.max(np.abs(cal.parameters[:36] - nominal)) < 200e-6         # and nothing guessed far off


def test_the_calibration_refuses_too_few_poses(default_scenario):
    from twin.kernel.errors import SolverError
    from twin.solvers.hexapod_calibration import identify

    geo = hexapod_nominal(default_scenario.hexapod)
    with pytest.raises(SolverError, match="at least 7 poses"):
        identify(geo, np.stack([geo.T_base_home] * 6), np.zeros((6, 6)))
