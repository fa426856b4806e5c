"""The simulated hexapod against MuJoCo's ground truth (issue: the cell in MuJoCo).

With the true geometry the settled platform must sit within 1 µm / 1 µrad of the
commanded pose; with the nominal geometry on the as-built machine, the error must be the
one kinematics predicts from the geometric errors. Kinematics only: the legs, the part and
the AGV's stance are rigid here (the legs' series compliance, which moves the platform by its load, and the
wing's sag are tested in tests/test_physical_world.py)."""

import numpy as np
import pytest

from twin.jobs.hexapod_check import run_hexapod_check
from twin.scenario import load_scenario


@pytest.fixture(scope="module")
def rigid_legs(default_scenario):
    return load_scenario(default_scenario.path, {"hexapod.leg_stiffness_n_per_um": 0.0, "part.structure": "rigid",
                                                     "agv.wheel_stiffness_n_per_um": 0.0})


@pytest.fixture(scope="module")
def true_run(rigid_legs):
    return run_hexapod_check(rigid_legs, poses=20, geometry="true")


def test_true_geometry_holds_1um_1urad(true_run):
    pe = np.array([p.position_error for p in true_run.poses])
    ae = np.array([p.angle_error for p in true_run.poses])
    assert len(pe) == 20
    assert pe.max() < 1e-6, pe.max()
    assert ae.max() < 1e-6, ae.max()
    assert true_run.max_joint_residual < 1e-6


def test_poses_span_the_requested_box(true_run):
    cmd = np.array([p.commanded for p in true_run.poses])
    dz = cmd[:, 2] - np.median(cmd[:, 2])
    assert np.ptp(cmd[:, 0]) > 0.05 and np.ptp(dz) > 0.05 and np.ptp(cmd[:, 3]) > np.radians(2.0)


def test_nominal_geometry_error_is_the_predicted_one(rigid_legs):
    run = run_hexapod_check(rigid_legs, poses=4, geometry="nominal")
    for p in run.poses:
        # Anchor errors of 50 µm and zero errors of 30 µm misplace the platform by tens of µm...
        assert 5e-6 < p.position_error < 1e-3
        # ...and the simulation agrees with FK_true(IK_nominal) to well under a micron.
        assert abs(p.position_error - p.predicted_position_error) < 0.5e-6
        assert abs(p.angle_error - p.predicted_angle_error) < 0.5e-6


def test_same_seed_same_trajectory(default_scenario):
    a = run_hexapod_check(default_scenario, poses=1, geometry="nominal", seed=5)
    b = run_hexapod_check(default_scenario, poses=1, geometry="nominal", seed=5)
    c = run_hexapod_check(default_scenario, poses=1, geometry="nominal", seed=6)
    assert np.array_equal(a.poses[0].true, b.poses[0].true)
    assert not np.array_equal(a.poses[0].true, c.poses[0].true)


def test_calibrating_in_physics_reads_the_machine_and_leaves_it_where_it_belongs(default_scenario):
    """`hexapod-check --calibrate`: the tracker reads the nests at every pose (none skipped in the
    default cell), the identification names what the poses leave unseparated, and the machine,
    driven home again before it takes the identified geometry, is checked within a tenth of a
    millimetre (a step to home on the new geometry once threw it 0.3 m)."""
    from twin.jobs.hexapod_check import run_hexapod_check

    report = run_hexapod_check(default_scenario, poses=2, calibrate=8)
    s = report.summary()
    c = s["calibration"]
    assert c["poses_measured"] == 8 and c["poses_skipped"] == 0 and c["base_nests_read"] >= 3
    named = {name for group in c["not_separated"] for name in group}
    assert c["parameters_separated"] + len(named) == 42   # each parameter separated, or named as not
    assert 0.0 < c["leg_residual_rms_mm"] < 0.1
    assert s["controller_geometry"] == "calibrated" and s["max_position_error_um"] < 100.0
    assert s["max_joint_residual_um"] < 20.0
