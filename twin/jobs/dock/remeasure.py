"""The paper's evaluation of a docking, as the paper makes it (issue 41): the iGPS measures the
part's reference points and its evaluation points again after the local stage."""

from __future__ import annotations

import numpy as np

from twin.instruments.suite import EVALUATION_RECEIVERS, RECEIVERS
from twin.jobs.dock.global_stage import igps_pose, take_sweeps
from twin.jobs.dock.safety import StopRun
from twin.solvers import docking_metrics, plane_angles, registration
from twin.solvers.rays import averaged_angles, locate_averaged
from twin.kernel.transforms import inv_T, make_T, rotation_angle, transform_points


def remeasure(run) -> None:
    """The paper's evaluation after the local stage (§4, Fig. 10): "the attitude reference points
    and the docking-quality evaluation points are measured again". Two figures, against the
    fixture as measured, beside the last stage's truth (reports only: nothing moves):

    - `remeasured_points`, as the paper measures: the iGPS reads P_A1..6 and receivers at P_E1..8
      (`dock.remeasure_sweeps` sweeps, an assumed count), and eq. 20–22 take each point where it
      was measured; P_R, which carries no receiver, and α, γ come from the design model fitted
      to the measured points;
    - `remeasured`, the earlier figure, labelled as what it is: the design model fitted to P_A
      alone and every point placed by that fit, extrapolated up to 4 m from a 0.4 m cluster in
      the paper's cell.

    (After the global stage the stage's own estimate is the second kind.)"""
    try:
        T_est, _ = igps_pose(run)
    except StopRun:   # no pose from the receivers now: the docking stands, unevaluated
        return
    run.stages[-1].remeasured = run.design.quality(inv_T(run.target) @ T_est)
    run.stages[-1].remeasured_points = _points_quality(run)


def _points_quality(run) -> dict:
    """eq. 20–22 from the points measured each (`remeasure`); where one was not measured, the
    names measured and missing instead of figures."""
    design, f = run.design, run.design.features
    names = RECEIVERS + EVALUATION_RECEIVERS
    sweeps = take_sweeps(run, names, design.dock.remeasure_sweeps, noise_rng=run.cell.streams.remeasure)
    fixes = locate_averaged(averaged_angles(sweeps), run.ins.igps.calibrated_poses())
    if not all(n in fixes for n in names):
        return {"measured": sorted(fixes), "missing": [n for n in names if n not in fixes]}
    pts = transform_points(inv_T(run.target), np.array([fixes[n][0].point for n in names]))
    fit = registration.fit_transform(np.vstack([f.attitude, f.evaluation]), pts)
    T_fit = make_T(fit.R, fit.t)
    d_alpha, d_gamma = plane_angles.normal_angles(T_fit[:3, :3])
    q = docking_metrics.points_quality((pts[:6], pts[6:], transform_points(T_fit, f.lug_holes)),
                                       (f.attitude, f.evaluation, f.lug_holes), d_alpha, d_gamma,
                                       rotation_angle(T_fit[:3, :3]))
    return q.as_dict_mm_deg() | {"sweeps": design.dock.remeasure_sweeps}
