"""The global stage (docking paper §3.1, SPEC §4.1–4.3): the iGPS measures the receivers in
line of sight (sweeps averaged), a robust registration gives the part's pose and names gross
errors, the legs' forward kinematics places the AGV-parked base, and the hexapod turns the
part to the target attitude about the lug-hole centroid (position held), then moves it to
the stand-off pose (attitude held). Measure and correct `dock.global_iterations` times
there, then insert along the forks' axis (−x) with the plungers retracted, and settle."""

from __future__ import annotations

import numpy as np

from twin.errors import SolverError
from twin.hexapod.geometry import forward_kinematics
from twin.jobs.dock.safety import StopRun
from twin.solvers import registration
from twin.solvers.rays import locate_receivers
from twin.transforms import inv_T, make_T, transform_points

#: Time between iGPS sweeps [s] (40 Hz).
IGPS_PERIOD = 0.025


def encoder_pose(run) -> np.ndarray:
    """T_base_platform from the leg encoders through the controller's geometry (FK)."""
    travel = np.array([r.measured[0] for r in run.ins.leg_encoders.measure()])
    return forward_kinematics(run.ctl.geometry, run.ctl.L0 + travel, T_guess=run.T_bp_cmd)


def igps_pose(run, sweeps: int | None = None) -> tuple[np.ndarray, dict]:
    """The part's pose in world from averaged iGPS sweeps and registration (the iGPS runs
    at 40 Hz: consecutive sweeps are 25 ms of simulated time apart)."""
    igps = run.ins.igps
    k = run.design.dock.igps_sweeps if sweeps is None else sweeps
    taken = []
    for i in range(k):
        if i:
            run.hold(IGPS_PERIOD)
        taken.append(igps.measure())
    fixes = locate_receivers(taken, igps.calibrated_poses())
    design_all = run.design.features.named()
    names = [n for n in igps.receivers if n in fixes]
    pts = [fixes[n][0].point for n in names]
    design = [design_all[n] for n in names]
    rays_out = [(o, fixes[n][0].point) for n in names for o in fixes[n][1]]
    if len(names) < 3:
        seen = ", ".join(names) or "none"
        raise StopRun(f"too few iGPS receivers in view: {len(names)} of {len(igps.receivers)} "
                      f"measured ({seen}); a pose needs 3")
    try:
        result = registration.robust_fit(np.array(design), np.array(pts))
    except SolverError as exc:
        raise StopRun(f"iGPS registration: {exc}") from None
    gross = [names[i] for i in result.gross_errors]
    for g in gross:
        if g not in run.gross_errors:
            run.gross_errors.append(g)
    T = make_T(result.fit.R, result.fit.t)
    if run.rec is not None:
        run.rec.at(run.cell.data.time)
        run.rec.points("cell/igps/measured", np.array(pts), (255, 140, 0), labels=names)
        run.rec.points("cell/igps/true", run.truth.receivers([igps.receivers[n] for n in names]), (40, 200, 40))
        run.rec.rays("cell/igps/rays", np.array([o for o, _ in rays_out]),
                     np.array([e for _, e in rays_out]), (255, 200, 80))
    return T, {"receivers": names, "gross_errors": gross, "rms_mm": result.fit.rms * 1e3}


def base_estimate(run, T_world_part_est: np.ndarray) -> np.ndarray:
    """Where the hexapod base stands in world (the AGV parked it): from the part's measured
    pose and the legs' own forward kinematics."""
    T_pp = run.design.T_platform_part
    return T_world_part_est @ inv_T(T_pp) @ inv_T(encoder_pose(run))


def platform_goal(run, T_world_base_est: np.ndarray, T_world_part_goal: np.ndarray) -> np.ndarray:
    return inv_T(T_world_base_est) @ T_world_part_goal @ inv_T(run.design.T_platform_part)


def global_stage(run) -> None:
    design = run.design
    T_target = design.T_world_target
    T_target_aim, T_standoff = design.standoff()
    run.ins.plungers.retract(True)
    run.settle(0.3)
    T_est, _ = igps_pose(run)
    run.add_stage("initial", design.quality(inv_T(T_target) @ T_est))
    pivot = design.pivot_part
    for it in range(design.dock.global_iterations):
        T_wb = base_estimate(run, T_est)
        # phase 1: attitude, control point held
        c_world = transform_points(T_est, pivot[None])[0]
        R_goal = T_standoff[:3, :3]
        T_att = make_T(R_goal, c_world - R_goal @ pivot)
        run.move(platform_goal(run, T_wb, T_att), f"global attitude move {it + 1}")
        # phase 2: position, attitude held
        run.move(platform_goal(run, T_wb, T_standoff), f"global position move {it + 1}")
        run.settle()
        T_est, _ = igps_pose(run)
    run.add_stage("stand-off", design.quality(inv_T(T_standoff) @ T_est), reference=T_standoff)
    # insertion along the forks' axis, from the base as measured at the stand-off
    T_wb = base_estimate(run, T_est)
    run.move(platform_goal(run, T_wb, T_target_aim), "insertion into the forks")
    run.settle()
    T_est, _ = igps_pose(run)
    run.add_stage("global", design.quality(inv_T(T_target) @ T_est), forks=run.truth.forks())
