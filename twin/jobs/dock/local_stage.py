"""The local stage (docking paper §3.2, SPEC §4.4–4.6): the plungers are released onto the
lug faces — α, γ and the lugs' axial position per fork; the measurement cameras are
rendered, the hole is fitted and back-projected onto the lug face plane the plungers
measured — Δa, Δc per fork. The forks are fused with their weights, the correction pose
composed (angles, the pitch β, then the translation) and executed in B steps; settle,
measure again, until inside tolerance or the iteration limit."""

from __future__ import annotations

import functools

import numpy as np

from twin.kernel.errors import SolverError
from twin.jobs.dock import in_position
from twin.jobs.dock.design import PLUNGER_READS  # 1 ms apart: read at 1 kHz
from twin.jobs.dock.global_stage import base_estimate, igps_pose
from twin.jobs.dock.report import DOCKED, NOT_CONVERGED, record_forks
from twin.jobs.dock.safety import StopRun
from twin.solvers import joint, legs, lug_in_fork, monocular, paper_local, plane_angles
from twin.solvers.circle import find_circle
from twin.solvers.quantiles import chi2_ppf
from twin.solvers.uncertainty import pose_log
from twin.kernel.transforms import inv_T, transform_points

#: Each plunger measures along +y of its fork (the hole axis).
PLUNGER_AXIS = np.array([0.0, 1.0, 0.0])


#: A plunger whose status flickers (a released tip still ringing on its face) is re-read
#: from scratch every 50 ms, for at most this long [s]; then its fault stops the run.
PLUNGER_RETRY = 3.0


#: The joint's sources a new local measurement draws afresh (`twin.solvers.joint`'s names).
REMEASURED = ("iGPS angles, part", "plungers", "cameras")
#: χ²₆ at 95 %: a correction whose Mahalanobis distance under that repeatability is below it
#: is not significant.
REPEATABLE = float(chi2_ppf(0.95, 6))


def plunger_travels(run) -> np.ndarray:
    """(3, 4) averaged plunger readings per fork; a plunger that stays faulted stops the run."""
    waited = 0.0
    while True:
        samples, bad = [], None
        for i in range(PLUNGER_READS):
            if i:
                run.cell.step()
            readings = run.ins.plungers.measure()
            bad = next((r for r in readings if not r.valid), None)
            if bad:
                break
            samples.append([r.measured[0] for r in readings])
        if bad is None:
            return np.mean(samples, axis=0).reshape(3, 4)
        if waited >= PLUNGER_RETRY:
            raise StopRun(f"plunger {bad.instrument}: {bad.fault}")
        run.settle(0.05)
        waited += 0.05


def read_forks(run) -> tuple[np.ndarray, list, list]:
    """The forks' readings, taken together: the plungers' averaged travels (3, 4), each
    measurement camera's frame and the hole fitted in it."""
    design, dock = run.design, run.design.dock
    travel = plunger_travels(run)
    frames, fits = [], []
    for k in range(3):
        frame = run.ins.cameras[f"fixture/fork{k + 1}_measure"].capture()
        r_px = frame.K[0, 0] * design.hole_radius / design.camera_depth  # expected radius in the image
        undistort = None
        if frame.dist is not None and frame.dist.any():  # the edge points out of the lens, then the fit
            undistort = lambda p, f=frame: monocular.undistort_points(p, f.K, f.dist)  # noqa: E731
        try:
            fit = find_circle(frame.image, radius_px=r_px, method="paper",
                              radius_tolerance=dock.hole_radius_tolerance, undistort=undistort)
        except SolverError as exc:
            run.frames[k] = (frame.image, None)   # the frame it failed on, kept for the report
            if run.rec is not None:
                run.rec.image(run.rec.scene.camera_path(f"fixture/fork{k + 1}_measure"), frame.on_sensor())
            raise StopRun(f"measurement camera of fork {k + 1}: {exc}") from None
        frames.append(frame)
        fits.append(fit)
        if run.runlog is not None:   # the vision system's result, in the sensor's pixels
            run.runlog.fit(frame.time, f"fixture/fork{k + 1}_measure", fit.centre + frame.origin_px, fit.radius, fit.rms)
        run.frames[k] = (frame.image, (fit.centre, fit.radius))  # the last, for the run's report
        if run.rec is not None:
            run.rec.at(run.cell.data.time)
            run.rec.image(run.rec.scene.camera_path(f"fixture/fork{k + 1}_measure"), frame.on_sensor(),
                          circle=(fit.centre + frame.origin_px, fit.radius))
            for j in range(4):
                run.rec.scalar(f"plungers/fork{k + 1}_plunger{j + 1}", run.cell.data.time, travel[k, j] * 1e3)
    return travel, frames, fits


def local_measure(run, readings) -> dict:
    """The forks' readings (and, for the pitch or the joint estimate, the iGPS) → per-fork α, γ,
    hole centres → the part's pose against the forks → the correction."""
    design, dock = run.design, run.design.dock
    travel, frames, fits = readings
    design_world = transform_points(design.T_world_target, design.features.lug_holes)
    geometries = [lug_in_fork.ForkGeometry(design.plunger_mounts, PLUNGER_AXIS, design.plunger_zero_reach,
                                           design.lug_half_thickness, design.R_world_fork, o) for o in design_world]
    centres = np.array([f.centre for f in fits])
    Ks = [f.K for f in frames]
    T_cams = [f.T_world_cam_calibrated for f in frames]
    part_angles = beta = None
    if dock.pitch_source == "igps" or dock.estimator == "joint" or dock.compare_estimators:
        T_est, info = igps_pose(run, sweeps=dock.local_igps_sweeps)
        part_angles = info["angles"]
        if dock.pitch_source == "igps":
            beta = paper_local.pitch(run.target, T_est)
    local = paper_local.estimate(travel, centres, Ks, T_cams, geometries, design.T_world_target, dock.angle_weights,
                                 dock.position_weights, dock.pitch_source == "centres", beta, tilt=dock.tilt_source)
    forks = []
    for k, lug in enumerate(local.forks):
        cov = lug_in_fork.covariance(travel[k], centres[k], Ks[k], T_cams[k], geometries[k], design.fork_sources)
        sd = np.sqrt(np.diag(cov))
        delta = lug.delta
        forks.append({"fork": k + 1, "alpha_deg": float(np.degrees(lug.alpha)),
                      "gamma_deg": float(np.degrees(lug.gamma)), "da_mm": delta[0] * 1e3,
                      "db_mm": delta[1] * 1e3, "dc_mm": delta[2] * 1e3,
                      # on the sensor, wherever the AOI sits
                      "circle_px": [float(fits[k].centre[0] + frames[k].origin_px[0]),
                                    float(fits[k].centre[1] + frames[k].origin_px[1]), fits[k].radius],
                      "circle_rms_px": fits[k].rms,
                      "predicted_1sigma": {"alpha_deg": float(np.degrees(sd[0])), "gamma_deg": float(np.degrees(sd[1])),
                                           "da_mm": sd[2] * 1e3, "db_mm": sd[3] * 1e3, "dc_mm": sd[4] * 1e3}})
    obs = None
    if run.fixture_angles is not None and part_angles is not None:
        obs = joint.Observations(run.fixture_angles, part_angles, travel, centres)
    prediction, blunders, repeat, adjustment = None, [], None, None
    E, T_corr_world = local.E, local.T_corr_world
    alpha, gamma = local.alpha, local.gamma
    estimates = {}
    if obs is not None:
        jd = design.joint_design(run.ins.igps.calibrated_poses(), Ks, T_cams)
        drive, estimates = _estimates(run, obs, jd, local, design, dock)
        E, cov, res = estimates.get(drive, (E, None, None))
        prediction = None if cov is None else (E, cov)
        if res is not None:
            blunders = res.blunders
            # the part moves from X·E onto the fixture as measured, X
            T_corr_world = res.T_world_fixture @ inv_T(E) @ inv_T(res.T_world_fixture)
            alpha, gamma = plane_angles.normal_angles(E[:3, :3])
            # the part of that covariance that a new measurement redraws (what the fixture's
            # readings, the priors and the field hold stays): what iterating can only chase
            repeat = sum(res.by_source[g] for g in REMEASURED if g in res.by_source)
        # the adjustment's verdict on the datasheets: the one with variance components if it ran
        name = next((n for n in ("joint+VCE", "joint") if estimates.get(n)), None)
        if name is not None:
            res = estimates[name][2]
            adjustment = {"estimator": name, "global_test": res.global_test.as_dict()}
            if res.components is not None:
                adjustment["variance_components"] = [c.as_dict() for c in res.components]
    if run.rec is not None:
        run.rec.pose("cell/ghosts/estimated", run.target @ E)
    # how far the correction moves each lug hole: what compensation can still do
    measured_world = np.array([f.centre_world for f in local.forks]) if dock.estimator == "paper" else \
        transform_points(design.T_world_target @ E, design.features.lug_holes)
    moved = transform_points(T_corr_world, measured_world) - measured_world
    # what the best rigid motion by the hole centres would still do, whatever the estimator's
    # tilt: a residual is unremovable only when this is inside tolerance too
    centred = local if dock.tilt_source == "centres" else paper_local.estimate(
        travel, centres, Ks, T_cams, geometries, design.T_world_target, dock.angle_weights, dock.position_weights,
        dock.pitch_source == "centres", beta, tilt="centres")
    held = transform_points(centred.T_corr_world, measured_world) - measured_world
    return {"forks": forks, "alpha": alpha, "gamma": gamma, "T_corr_world": T_corr_world,
            "correction_mm": float(np.max(np.linalg.norm(moved, axis=1)) * 1e3),
            "rigid_mm": float(np.max(np.linalg.norm(held, axis=1)) * 1e3),
            "estimated": design.quality(E, local.alpha, local.gamma) if dock.estimator == "paper"
            else design.quality(E), "beta": local.beta, "prediction": prediction, "blunders": blunders,
            "adjustment": adjustment,
            "compare": {n: (e[0], e[1]) for n, e in estimates.items() if e[1] is not None}
            if dock.compare_estimators else None,
            "significance": None if repeat is None else float(pose_log(E) @ np.linalg.solve(repeat, pose_log(E)))}


#: The estimators a run can compare on the same readings (`dock.compare_estimators`).
ESTIMATORS = ("paper", "joint", "joint+VCE")


def _estimates(run, obs, jd, local, design, dock) -> tuple[str, dict]:
    """The estimator that drives the docking and each estimate the run asks for: name → (E, the
    covariance of its error or None, the joint adjustment's result or None)."""
    drive = "joint+VCE" if dock.variance_components else dock.estimator
    out = {}
    for name in ESTIMATORS if dock.compare_estimators else (drive,):
        if name == "paper":   # its covariance is for reports only: made when one reads it
            out[name] = (local.E, functools.partial(_paper_covariance, obs, jd, run.target, local.E, design, dock), None)
            continue
        try:
            res = joint.solve(obs, jd, run.target, local.E, with_components=name == "joint+VCE")
        except SolverError as exc:
            if name == drive:
                raise StopRun(f"joint estimate: {exc}") from None
            continue   # a comparison only: the run goes on without it
        out[name] = (res.E, res.cov, res)
    return drive, out


def _paper_covariance(obs, jd, target, E, design, dock):
    """The paper's estimate's propagated covariance (`joint.propagated_covariance`), or None
    when its instruments are stated perfect (an error budget's "all off"): nothing to predict."""
    try:
        return joint.propagated_covariance(paper_estimator(jd, design, dock), obs, jd, target, E)
    except SolverError:
        return None


def paper_estimator(jd, design, dock):
    """The paper's local estimate of E as a function of the observations alone (for its
    propagated covariance): the forks in the design world, the pitch from the two iGPS poses.
    A finite difference moves one observation, so what the others give is remembered: each
    body's pose for its angles, each receiver's intersection, each fork's α, γ and centre for
    its readings (the functions are pure: the memo changes nothing but the time)."""
    T_wt = design.T_world_target
    geometries = [lug_in_fork.ForkGeometry(f.mounts, PLUNGER_AXIS, f.zero_reach, f.half_thickness, T_wt[:3, :3],
                                           transform_points(T_wt, f.origin[None])[0]) for f in jd.forks]
    Ks, T_cams = [f.K for f in jd.forks], [T_wt @ f.T_fixture_cam for f in jd.forks]
    poses: dict = {}
    fixes: dict = {}
    forks: dict = {}

    def pose(angles: dict, receivers: dict) -> np.ndarray:
        key = tuple((n, t, a.tobytes()) for n, seen in angles.items() for t, a in seen.items())
        if key not in poses:
            poses[key] = paper_local.igps_pose(angles, jd.tx, receivers, fixes)
        return poses[key]

    def fork(travel, centre, K, T_cam, g):
        key = (id(g), travel.tobytes(), np.asarray(centre, float).tobytes())
        if key not in forks:
            forks[key] = lug_in_fork.estimate(travel, centre, K, T_cam, g)
        return forks[key]

    def estimate(obs) -> np.ndarray:
        beta = None
        if dock.pitch_source == "igps":
            beta = paper_local.pitch(pose(obs.angles_fixture, jd.receivers_fixture),
                                     pose(obs.angles_part, jd.receivers_part))
        return paper_local.estimate(obs.travel, obs.centre_px, Ks, T_cams, geometries, T_wt, dock.angle_weights,
                                    dock.position_weights, dock.pitch_source == "centres", beta, fork,
                                    tilt=dock.tilt_source).E
    return estimate


def local_stage(run) -> tuple[str, str | None]:
    dock = run.design.dock
    run.ins.plungers.retract(False)
    run.wait(0.5, "after the plungers' release", in_position.Legs(run), in_position.Plungers(run))
    T_wb = None
    for it in range(dock.max_iterations + 1):
        readings = read_forks(run)
        # the truth the forks' estimates describe, at the instant they were read: the part still
        # moves while the iGPS sweeps (0.5 s), by up to a micrometre (the hexapod's servo
        # settling from the plungers' preload), and an estimate is judged against what it saw
        true_forks = run.truth.forks()
        meas = local_measure(run, readings)
        if run.watch is not None:
            run.watch.local_reference(meas["T_corr_world"], run.T_bp_cmd)
        for e in meas["forks"] + true_forks:   # will each pin go in, as the cell believes and truly
            e["joint"] = run.design.joint(e)
        table = [{"fork": e["fork"], "estimated": e, "true": t} for e, t in zip(meas["forks"], true_forks)]
        if run.forks_before is None:
            run.forks_before = table
            if run.rec is not None:
                record_forks(run.rec, "before", table)
        run.forks_after = table
        for b in meas["blunders"]:
            if b not in run.blunders:
                run.blunders.append(b)
        if meas["adjustment"] is not None:
            run.adjustment = meas["adjustment"]
        run.add_stage(f"local {it}" if it else "local start", meas["estimated"], forks=table,
                      prediction=meas["prediction"], compare=meas["compare"])
        # converged when the compensation left to do is inside tolerance: the angles and
        # the largest move of a lug hole. What is left of the hole centres is called
        # unremovable only when no rigid motion reduces it either (`rigid_mm`): a tilt taken
        # from the faces can hold a residual that the centres' own fit would take
        worst_angle = max(abs(np.degrees(meas["alpha"])), abs(np.degrees(meas["gamma"])))
        if worst_angle <= dock.tolerance_deg and meas["correction_mm"] <= dock.tolerance_mm:
            if meas["rigid_mm"] > dock.tolerance_mm:
                run.notes.append(f"inside tolerance by its own correction ({meas['correction_mm']:.4f} mm), but a "
                                 f"rigid motion would still move a lug hole {meas['rigid_mm']:.4f} mm: the tilt from "
                                 f"the plungers' faces holds it (dock.tilt_source = \"centres\" takes it)")
            return DOCKED, None
        # a correction the estimator cannot tell from its own repeatability is noise: moving by
        # it only draws the next one (the paper's pipeline predicts no such split). After a
        # compensation the pose carries the last measurement's noise and the new one adds its
        # own: the correction's repeatability is then twice the measurement's (without the 2,
        # d² ran 13–25 against 12.6 for 5 iterations on a 0.015–0.036 mm correction that
        # never shrank: trial 17 of a 200-trial joint study, seed 13)
        d2 = meas["significance"]
        if d2 is not None and it:
            d2 /= 2.0
        if d2 is not None and d2 <= REPEATABLE:
            against = "twice the measurement's repeatability, after a move" if it else "the measurement's repeatability"
            return DOCKED, (f"the correction left, {meas['correction_mm']:.4f} mm / {worst_angle:.5f}°, is inside "
                            f"{against} (d² = {d2:.1f} ≤ {REPEATABLE:.1f})")
        if it == dock.max_iterations:
            return NOT_CONVERGED, (f"local stage: {it} iterations, the correction left is still "
                                   f"{meas['correction_mm']:.4f} mm / {worst_angle:.5f}° (tolerance "
                                   f"{dock.tolerance_mm} mm / {dock.tolerance_deg}°)")
        run.iterations = it + 1
        if T_wb is None:  # the base as the global stage left it (iGPS + encoders)
            T_est, _ = igps_pose(run)
            T_wb = run.T_wb_est = base_estimate(run, T_est)
        # T_bp' = T_wb⁻¹ T_corr T_wb T_bp, in B steps
        T_goal = inv_T(T_wb) @ meas["T_corr_world"] @ T_wb @ run.T_bp_cmd
        steps = legs.compensation_poses(run.T_bp_cmd, T_goal, dock.compensation_steps)
        for b, T_b in enumerate(steps, start=1):
            run.move(T_b, f"local compensation {it + 1}, step {b}")
        run.wait(None, "after a compensation", in_position.Legs(run), in_position.Plungers(run))
    return NOT_CONVERGED, "unreachable"


def moved_since_read(run) -> None:
    """Reports only: how far each lug's hole centre moved in its fork between the cell's last
    reading and the run's end [µm] (`forks_after[k]["moved_after_reading_um"]`). The part is
    still settling when the in-position watch lets the cell read (the hexapod's servo taking up
    the plungers' preload rings at about 1 Hz): the estimates are judged against the truth at
    their reading, and this says how much of that truth had changed by the end."""
    if run.forks_after is None:
        return
    for entry, now in zip(run.forks_after, run.truth.forks()):
        read = entry["true"]
        entry["moved_after_reading_um"] = 1e3 * float(np.linalg.norm(
            [now[k] - read[k] for k in ("da_mm", "db_mm", "dc_mm")]))
