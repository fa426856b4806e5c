"""`twin hexapod-check`: how well does the simulated hexapod put the platform where told?

Drives the loaded hexapod through random poses around home, lets it settle, and compares
the true platform pose (MuJoCo's ground truth) with the commanded one. Given the true
(calibrated) geometry, the error is the mechanism's own (servo, constraint softness).
Given the nominal geometry on the as-built machine, the error is what its anchor errors
imply — and the report puts beside it the error that kinematics alone predicts,
FK_true(L0_true + IK_nominal(T) − L0_nominal), so the two can be compared.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time

import numpy as np

from twin.kernel.arguments import count, natural, positive
from twin.solvers.hexapod_calibration import MIN_POSES
from twin.cell import build_cell
from twin.jobs.dock.actual import actual
from twin.controllers.hexapod.controller import LegController
from twin.controllers.hexapod.drive import DriveLog, move_to, settle
from twin.kernel.hexapod_geometry import check_workspace, forward_kinematics, leg_lengths
from twin.kernel.transforms import T_from_pose_vector, make_T, pose_error, pose_vector_from_T


@dataclasses.dataclass(frozen=True)
class PoseResult:
    commanded: np.ndarray       # pose vector in base [m, rad]
    true: np.ndarray            # settled pose vector from MuJoCo
    position_error: float       # |p_true − p_cmd| [m]
    angle_error: float          # rotation angle between them [rad]
    predicted_position_error: float
    predicted_angle_error: float


@dataclasses.dataclass(frozen=True)
class HexapodCheckReport:
    scenario: str
    seed: int
    geometry: str
    poses: tuple[PoseResult, ...]
    max_joint_residual: float   # worst leg–platform constraint gap over the run [m]
    sim_time: float
    wall_time: float
    calibration: object = None   # jobs/hexapod_calibrate.CalibrationRun, when calibrated first

    def summary(self) -> dict:
        pe = np.array([p.position_error for p in self.poses])
        ae = np.array([p.angle_error for p in self.poses])
        ppe = np.array([p.predicted_position_error for p in self.poses])
        return {
            "scenario": self.scenario,
            "seed": self.seed,
            "controller_geometry": self.geometry,
            "poses": len(self.poses),
            "max_position_error_um": float(pe.max() * 1e6),
            "median_position_error_um": float(np.median(pe) * 1e6),
            "max_angle_error_urad": float(ae.max() * 1e6),
            "max_predicted_position_error_um": float(ppe.max() * 1e6),
            "max_sim_minus_predicted_um": float(np.max(np.abs(pe - ppe)) * 1e6),
            "max_joint_residual_um": self.max_joint_residual * 1e6,
            "sim_time_s": self.sim_time,
            "wall_time_s": self.wall_time,
        } | self._per_axis() | self._calibration()

    def _per_axis(self) -> dict:
        """Each axis's largest and RMS error, as the paper states its calibrated machine's
        (4.5 / 3.3 / 4.7 µm and 0.0040 / 0.0030 / 0.0046° in X, Y, Z, §4)."""
        d = np.array([p.true - p.commanded for p in self.poses])
        return {"max_abs_error_xyz_mm": (np.abs(d[:, :3]).max(axis=0) * 1e3).tolist(),
                "rms_error_xyz_mm": (np.sqrt(np.mean(d[:, :3] ** 2, axis=0)) * 1e3).tolist(),
                "max_abs_error_xyz_deg": np.degrees(np.abs(d[:, 3:]).max(axis=0)).tolist(),
                "rms_error_xyz_deg": np.degrees(np.sqrt(np.mean(d[:, 3:] ** 2, axis=0))).tolist()}

    def _calibration(self) -> dict:
        if self.calibration is None:
            return {}
        c = self.calibration.calibration
        return {"calibration": {"poses_measured": self.calibration.poses_measured,
                                "poses_skipped": self.calibration.poses_skipped,
                                "base_nests_read": self.calibration.base_nests_read,
                                "leg_residual_rms_mm": c.residual_rms * 1e3,
                                "parameters_separated": int(c.separated.sum()),
                                "not_separated": [list(g) for g in c.unseparated],
                                "parameter_sigma_max_mm": float(np.nanmax(c.sigma) * 1e3) if c.separated.any() else None}}


def random_poses(rng: np.random.Generator, n: int, *, translation: float, rotation: float,
                 T_home: np.ndarray) -> list[np.ndarray]:
    """n poses uniformly within ±translation [m] and ±rotation [rad] per axis of home."""
    out = []
    for _ in range(n):
        D = T_from_pose_vector(np.r_[rng.uniform(-translation, translation, 3),
                                     rng.uniform(-rotation, rotation, 3)])
        out.append(make_T(D[:3, :3] @ T_home[:3, :3], T_home[:3, 3] + D[:3, 3]))
    return out


def run_hexapod_check(scenario, *, poses: int = 20, geometry: str | None = None, seed: int | None = None,
                      translation: float = 0.05, rotation: float = np.radians(2.0), calibrate: int = 0,
                      calibration_reach: tuple[float, float] | None = None,
                      progress=None) -> HexapodCheckReport:
    """Run the check; `geometry` is what the controller is given: "true" (the machine exactly)
    or "nominal" (the drawing); by default the scenario's `hexapod.controller_geometry`. With
    `calibrate` poses, the nominal machine is first calibrated from the tracker's readings of
    that many poses (jobs/hexapod_calibrate) and checked on the identified geometry."""
    t_wall = time.perf_counter()
    geometry = "calibrated" if calibrate else (geometry or scenario.hexapod.controller_geometry)
    cell = build_cell(actual(scenario), seed=seed)   # the machine as it is, not as stated
    true, nominal = cell.layout.hexapod_true, cell.layout.hexapod_nominal
    given = true if geometry == "true" else nominal
    controller = LegController(cell.model, cell.data, given)
    log = DriveLog()
    T_home = given.T_base_home
    calibration = None
    if calibrate:
        from twin.instruments.encoders import Encoders
        from twin.instruments.tracker import LaserTracker
        from twin.jobs.hexapod_calibrate import REACH, calibrate as run_calibration

        tracker = LaserTracker(cell.model, cell.data, scenario.tracker, cell.streams.tracker)
        legs = Encoders(cell.model, cell.data, [f"hexapod/leg{k}_encoder" for k in range(1, 7)],
                        scenario.hexapod.encoder_resolution)
        controller.hold(T_home)
        settle(cell, cell.scenario.sim.settle_s, log=log)
        calibration = run_calibration(cell, controller, tracker, legs, cell.streams.hexapod_calibration, calibrate,
                                      start=T_home, reach=calibration_reach or REACH, log=log)
        given = calibration.calibration.geometry
        controller.use(given)   # at home: the identified geometry holds it there, within its error
    controller.hold(T_home)
    settle(cell, cell.scenario.sim.settle_s, log=log)
    results = []
    T_prev = T_home
    for i, T_cmd in enumerate(random_poses(cell.streams.check_poses, poses, translation=translation,
                                           rotation=rotation, T_home=T_home)):
        check_workspace(given, T_cmd, f"check pose {i + 1}")
        move_to(cell, controller, T_prev, T_cmd, limits=cell.scenario.hexapod, log=log)
        settle(cell, cell.scenario.sim.settle_s, log=log)
        T_true = cell.T_base_platform_true()
        # What kinematics alone predicts: the true legs at the commanded encoder values.
        L_true = true.encoder_zero + (leg_lengths(given, T_cmd) - given.encoder_zero)
        T_pred = forward_kinematics(true, L_true, T_guess=T_cmd)
        dp, da = pose_error(T_cmd, T_true)
        pp, pa = pose_error(T_cmd, T_pred)
        results.append(PoseResult(pose_vector_from_T(T_cmd), pose_vector_from_T(T_true), dp, da, pp, pa))
        if progress:
            progress(i + 1, poses, dp, da)
        T_prev = T_cmd
    return HexapodCheckReport(scenario.path, cell.seed, geometry, tuple(results), log.max_joint_residual,
                              log.sim_time, time.perf_counter() - t_wall, calibration)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--poses", type=count, default=20, help="random poses to drive through")
    p.add_argument("--geometry", choices=("true", "nominal"),
                   help="geometry the leg controller is given: true (calibrated) or nominal "
                        "(default: the scenario's hexapod.controller_geometry)")
    p.add_argument("--translation-mm", type=positive, default=50.0, help="largest translation of a pose [mm]")
    p.add_argument("--rotation-deg", type=positive, default=2.0, help="largest rotation of a pose [°]")
    p.add_argument("--calibrate", type=natural, default=0, metavar="POSES",
                   help="first calibrate the machine from the laser tracker's readings of this many poses "
                        "(its 42 kinematic parameters), then check it on the identified geometry")
    p.add_argument("--calibration-reach-mm", type=positive, default=50.0,
                   help="largest translation of a calibration pose [mm]")
    p.add_argument("--calibration-reach-deg", type=positive, default=2.0,
                   help="largest rotation of a calibration pose [°]")
    p.add_argument("--seed", type=natural, help="the run's seed (default: the scenario's)")
    p.add_argument("--json", action="store_true", help="print the result as JSON instead of text")


def run_cli(scenario, args) -> int:
    from twin.reports.hexapod import pose_rows, print_hexapod_check

    def progress(i, n, dp, da):
        if not args.json:
            print(f"  pose {i:3d}/{n}: position error {dp * 1e3:.5f} mm, "
                  f"angle error {np.degrees(da):.6f}°", file=sys.stderr)

    if 0 < args.calibrate < MIN_POSES:
        from twin.kernel.errors import TwinError

        raise TwinError(f"--calibrate {args.calibrate}: the 42 kinematic parameters need at least {MIN_POSES} poses "
                        f"(6 equations each)")
    report = run_hexapod_check(scenario, poses=args.poses, geometry=args.geometry, seed=args.seed,
                               translation=args.translation_mm * 1e-3,
                               rotation=np.radians(args.rotation_deg), calibrate=args.calibrate,
                               calibration_reach=(args.calibration_reach_mm * 1e-3,
                                                  np.radians(args.calibration_reach_deg)),
                               progress=progress)
    summary = report.summary()
    if args.json:
        summary["per_pose"] = pose_rows(report.poses)
        print(json.dumps(summary, indent=2))
    else:
        print_hexapod_check(summary, report, args.translation_mm, args.rotation_deg)
    return 0
