"""Hexapod kinematics as plain functions: round trips, Jacobian, workspace checks."""

import numpy as np
import pytest

from twin.cell.layout import hexapod_as_built, hexapod_nominal
from twin.errors import WorkspaceError
from twin.jobs.hexapod_check import random_poses
from twin.hexapod.geometry import (check_workspace, forward_kinematics, leg_jacobian, leg_lengths,
                                   leg_rates_along, leg_vectors_along, workspace_violations)
from twin.transforms import T_from_pose_vector, make_T, rotvec_to_matrix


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
