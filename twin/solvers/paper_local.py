"""The paper's local estimate (docking paper §3.2, SPEC §4.4–4.6) as a pure function of readings:
per fork the plungers' α, γ and the camera's hole centre (`lug_in_fork`), the forks fused with
their weights, the correction pose composed (`compensation`) and, undone from the target, the
part's pose relative to it. The local stage runs it; `joint.propagated_covariance` differentiates
it to predict its error."""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.solvers import compensation, lug_in_fork, plane_angles, registration
from twin.solvers.rays import locate_averaged
from twin.kernel.transforms import inv_T, make_T


@dataclasses.dataclass(frozen=True)
class Local:
    forks: list[lug_in_fork.LugInFork]
    alpha: float                 # fused [rad]
    gamma: float
    beta: float                  # the pitch the correction undoes [rad]
    T_corr_world: np.ndarray     # the correction: the part moves from x to T x (world)
    E: np.ndarray                # the part's pose relative to the target, as the local sensors say


def pitch(T_target: np.ndarray, T_part: np.ndarray) -> float:
    """The part's rotation about the forks' y (the hole axes) against the target: what the
    plungers cannot see, from two iGPS poses."""
    R_err = T_target[:3, :3].T @ T_part[:3, :3]   # part vs target, in fork axes
    return float(np.arctan2(R_err[0, 2], R_err[2, 2]))


def estimate(travel: np.ndarray, centres: np.ndarray, Ks, T_world_cams, geometries, T_world_target: np.ndarray,
             angle_weights, position_weights, solve_beta: bool, beta: float | None, fork=lug_in_fork.estimate,
             tilt: str = "faces") -> Local:
    """`geometries`: each fork's `lug_in_fork.ForkGeometry` (its axes those of the target);
    `beta`: the measured pitch (e.g. `pitch`), or None to solve it from the centres
    (`solve_beta`) or leave it. `fork`: `lug_in_fork.estimate`, or a memo of it. `tilt`: the
    lugs' tilt from the plungers' faces (the paper) or from the hole centres
    (`compensation.correction`)."""
    forks = [fork(travel[k], centres[k], Ks[k], T_world_cams[k], g) for k, g in enumerate(geometries)]
    alpha = plane_angles.fuse(np.array([f.alpha for f in forks]), angle_weights)
    gamma = plane_angles.fuse(np.array([f.gamma for f in forks]), angle_weights)
    R_wf = geometries[0].R_world_fork
    to_F = R_wf.T
    measured = np.array([f.centre_world for f in forks])
    design = np.array([g.origin for g in geometries])
    corr = compensation.correction(alpha, gamma, measured @ to_F.T, design @ to_F.T, np.asarray(position_weights),
                                   solve_beta=solve_beta, beta=beta, tilt=tilt)
    alpha, gamma = corr.alpha, corr.gamma   # the tilt compensated (the faces' or the centres')
    T_F = make_T(R_wf)
    T_corr_world = T_F @ corr.T @ inv_T(T_F)
    E = inv_T(T_world_target) @ inv_T(T_corr_world) @ T_world_target   # the correction undone from the target
    return Local(forks, alpha, gamma, corr.beta, T_corr_world, E)


def igps_pose(angles: dict, tx: dict, design: dict, fixes: dict | None = None) -> np.ndarray:
    """A body's pose from its receivers' averaged angles: rays intersected, a rigid fit (the
    global stage's robust fit without its gross-error test: the same pose when none is named).
    `fixes`: a memo of the intersections, for calls with the same transmitter poses `tx`."""
    fixes = locate_averaged(angles, tx, fixes)
    names = [n for n in fixes if n in design]
    fit = registration.fit_transform(np.array([design[n] for n in names]), np.array([fixes[n][0].point for n in names]))
    return make_T(fit.R, fit.t)
