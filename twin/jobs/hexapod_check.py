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

from twin.arguments import count, natural, positive
from twin.cell import build_cell
from twin.jobs.dock.actual import actual
from twin.hexapod.controller import LegController
from twin.hexapod.drive import DriveLog, move_to, settle
from twin.hexapod.geometry import check_workspace, forward_kinematics, leg_lengths
from twin.transforms import T_from_pose_vector, make_T, pose_error, pose_vector_from_T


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
        }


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
                      translation: float = 0.05, rotation: float = np.radians(2.0),
                      progress=None) -> HexapodCheckReport:
    """Run the check; `geometry` is what the controller is given: "true" (calibrated) or
    "nominal"; by default the scenario's `hexapod.controller_geometry`."""
    t_wall = time.perf_counter()
    geometry = geometry or scenario.hexapod.controller_geometry
    cell = build_cell(actual(scenario), seed=seed)   # the machine as it is, not as stated
    true, nominal = cell.layout.hexapod_true, cell.layout.hexapod_nominal
    given = true if geometry == "true" else nominal
    controller = LegController(cell.model, cell.data, given)
    log = DriveLog()
    T_home = given.T_base_home
    controller.hold(T_home)
    settle(cell, cell.scenario.sim.settle_s, log=log)
    results = []
    T_prev = T_home
    for i, T_cmd in enumerate(random_poses(cell.streams.check_poses, poses, translation=translation,
                                           rotation=rotation, T_home=T_home)):
        check_workspace(given, T_cmd, f"check pose {i + 1}")
        move_to(cell, controller, T_prev, T_cmd, log=log)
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
                              log.sim_time, time.perf_counter() - t_wall)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--poses", type=count, default=20, help="random poses to drive through")
    p.add_argument("--geometry", choices=("true", "nominal"),
                   help="geometry the leg controller is given: true (calibrated) or nominal "
                        "(default: the scenario's hexapod.controller_geometry)")
    p.add_argument("--translation-mm", type=positive, default=50.0, help="largest translation of a pose [mm]")
    p.add_argument("--rotation-deg", type=positive, default=2.0, help="largest rotation of a pose [°]")
    p.add_argument("--seed", type=natural, help="the run's seed (default: the scenario's)")
    p.add_argument("--json", action="store_true", help="print the result as JSON instead of text")


def run_cli(scenario, args) -> int:
    from twin.reports.hexapod import pose_rows, print_hexapod_check

    def progress(i, n, dp, da):
        if not args.json:
            print(f"  pose {i:3d}/{n}: position error {dp * 1e3:.5f} mm, "
                  f"angle error {np.degrees(da):.6f}°", file=sys.stderr)

    report = run_hexapod_check(scenario, poses=args.poses, geometry=args.geometry, seed=args.seed,
                               translation=args.translation_mm * 1e-3,
                               rotation=np.radians(args.rotation_deg), progress=progress)
    summary = report.summary()
    if args.json:
        summary["per_pose"] = pose_rows(report.poses)
        print(json.dumps(summary, indent=2))
    else:
        print_hexapod_check(summary, report, args.translation_mm, args.rotation_deg)
    return 0
