"""The predicted uncertainty of the global stage's measurement (issue 14): the covariance of
the part's pose relative to the fixed fixture, both registered from iGPS angles, propagated
to first order through the paper's own pipeline (ray intersection, then a rigid fit per body).

Inputs and their 1σ — what the estimation may know, never the truth:
- every averaged azimuth and elevation: the sweep noise over √n and the systematic field,
  which no averaging removes (`sigma` per body);
- every transmitter's calibrated pose: its calibration residual (6 per transmitter, shared by
  both bodies, so their errors correlate);
- every receiver's CAD point: its nest's position tolerance.
The Jacobian comes from finite differences of the pipeline's own steps (each receiver's ray
intersection, each body's rigid fit), chained, so the prediction is of the estimator that
runs (within 3e-8 of differencing the whole pipeline per input, which cost 3× more). The error vector ε = (rotation vector, translation) is that of the
relative pose E = T_F⁻¹·T_P in E's own frame: E_true = E_est·exp(ε).

ΔP (SPEC §4.7) of a small error ε is a quadratic form εᵀQε, so its distribution is a weighted
sum of χ²(1); its quantiles are taken from the Welch–Satterthwaite scaled χ² with the same
mean and variance (a deterministic rule: no random draw)."""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.solvers import rays, registration
from twin.solvers.quantiles import chi2_ppf
from twin.kernel.transforms import inv_T, make_T, rotvec_from_matrix, rotvec_to_matrix

#: Probability of a 1σ interval of a Gaussian, for the "1σ" of a non-Gaussian ΔP.
ONE_SIGMA = 0.6827
#: Finite-difference steps: angles [rad], positions [m], small rotations [rad].
STEP_ANGLE, STEP_POSITION = 1e-7, 1e-7


def _moved_transmitters(tx: dict[str, np.ndarray]) -> dict[str, list[np.ndarray]]:
    """Each transmitter's pose with each of its 6 calibration residuals stepped (about its rotor,
    as `calibrated_pose` draws them): the same for every receiver it sees."""
    steps = np.r_[np.full(3, STEP_ANGLE), np.full(3, STEP_POSITION)]
    return {t: [T @ pose_exp(steps[k] * np.eye(6)[k]) for k in range(6)] for t, T in tx.items()}


def _point_sensitivity(seen: dict, tx: dict[str, np.ndarray], moved_tx: dict) -> tuple[np.ndarray, dict, dict]:
    """A receiver's point (the batch's) and its derivatives: by each transmitter's (azimuth,
    elevation) (3, 2), and by each transmitter's calibration residual about its rotor (3, 6,
    from `_moved_transmitters`): finite differences of the ray intersection, in one batch."""
    names = list(seen)
    n = len(names)
    R = np.array([tx[t][:3, :3] for t in names])
    M0 = np.array([tx[t][:3, 3] for t in names])
    d0 = rays.ray_direction(*np.array([seen[t] for t in names]).T)            # (n, 3) local rays
    u0 = np.einsum("nij,nj->ni", R, d0)
    M, u = np.repeat(M0[None], 1 + 8 * n, axis=0), np.repeat(u0[None], 1 + 8 * n, axis=0)
    for j, t in enumerate(names):
        for k in range(2):                               # one angle of one ray
            ae = np.array(seen[t], float) + STEP_ANGLE * np.eye(2)[k]
            u[1 + 2 * j + k, j] = R[j] @ rays.ray_direction(*ae)
        for k, T in enumerate(moved_tx[t]):              # one transmitter's calibration
            b = 1 + 2 * n + 6 * j + k
            M[b, j], u[b, j] = T[:3, 3], T[:3, :3] @ d0[j]
    P = rays.intersect_batch(M, u)
    dP = P[1:] - P[0]
    steps6 = np.r_[np.full(3, STEP_ANGLE), np.full(3, STEP_POSITION)]
    by_angle = {t: (dP[2 * j:2 * j + 2] / STEP_ANGLE).T for j, t in enumerate(names)}
    by_tx = {t: (dP[2 * n + 6 * j:2 * n + 6 * j + 6] / steps6[:, None]).T for j, t in enumerate(names)}
    return P[0], by_angle, by_tx


def _fit(points: dict, design: dict) -> np.ndarray:
    names = list(points)
    fit = registration.fit_transform(np.array([design[n] for n in names]), np.array([points[n] for n in names]))
    return make_T(fit.R, fit.t)


def pose_log(T: np.ndarray) -> np.ndarray:
    """(rotation vector, translation) of a small transform."""
    return np.r_[rotvec_from_matrix(T[:3, :3]), T[:3, 3]]


def pose_exp(e: np.ndarray) -> np.ndarray:
    return make_T(rotvec_to_matrix(np.asarray(e[:3], float)), e[3:])


@dataclasses.dataclass(frozen=True)
class Sources:
    """1σ of each input (SI)."""

    angle_fixture: float        # per averaged angle of the fixture's receivers [rad]
    angle_part: float           # per averaged angle of the part's receivers [rad]
    tx_position: float          # per axis of each transmitter's calibrated position [m]
    tx_angle: float             # per axis of each transmitter's calibrated orientation [rad]
    mount: float                # per axis of each receiver's optical centre against CAD [m]


def relative_pose_covariance(obs_fixture: dict | None, obs_part: dict, tx: dict[str, np.ndarray],
                             design_fixture: dict, design_part: dict, sources: Sources,
                             T_fixture: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(E, Σ): the relative pose T_F⁻¹·T_P from the averaged angles, and the (6, 6) covariance
    of its error ε (E_true = E·exp(ε)) from every input's 1σ. Without fixture observations the
    fixture is taken at `T_fixture` (its design pose: then only the part's errors count)."""
    bodies = {"part": (obs_part, design_part)}
    if obs_fixture is not None:
        bodies["fixture"] = (obs_fixture, design_fixture)
    moved_tx = _moved_transmitters(tx)
    sens = {b: {n: _point_sensitivity(seen, tx, moved_tx) for n, seen in o.items() if len(seen) >= 2 and n in d}
            for b, (o, d) in bodies.items()}
    # the points themselves as the pipeline computes them (its checks, its rounding)
    pts = {b: {n: rays.fix_from_angles(bodies[b][0][n], tx)[0].point for n in sens[b]} for b in bodies}
    poses = {b: _fit(pts[b], bodies[b][1]) for b in bodies}

    def relative(p: dict) -> np.ndarray:
        return inv_T(p["fixture"] if "fixture" in p else T_fixture) @ p["part"]

    E0 = relative(poses)
    iE0 = inv_T(E0)

    def d_error(b: str, moved_points: dict, moved_design: dict, h: float) -> np.ndarray:
        return pose_log(iE0 @ relative({**poses, b: _fit(moved_points, moved_design)})) / h

    # chain rule: ε by each body's points and CAD points (finite differences of the fit), then
    # each input through the points it moves (`_point_sensitivity`)
    by_point, by_cad = {}, {}
    for b, (obs, design) in bodies.items():
        for name in pts[b]:
            e3 = STEP_POSITION * np.eye(3)
            by_point[b, name] = np.array([d_error(b, {**pts[b], name: pts[b][name] + e3[k]}, design, STEP_POSITION)
                                          for k in range(3)]).T
            if sources.mount:
                by_cad[b, name] = np.array([d_error(b, pts[b], {**design, name: design[name] + e3[k]},
                                                    STEP_POSITION) for k in range(3)]).T
    columns, sigmas = [], []
    for b in bodies:  # each averaged angle moves one point of one body
        s = sources.angle_fixture if b == "fixture" else sources.angle_part
        if not s:
            continue
        for name, (_, by_angle, _) in sens[b].items():
            for t in by_angle:
                columns += list((by_point[b, name] @ by_angle[t]).T)
                sigmas += [s, s]
    for t in tx:  # a transmitter's calibration moves every point it sees
        col = sum((by_point[b, name] @ sens[b][name][2][t] for b in bodies for name in sens[b]
                   if t in sens[b][name][2]), np.zeros((6, 6)))
        for k in range(6):
            sigma = sources.tx_angle if k < 3 else sources.tx_position
            if sigma:
                columns.append(col[:, k])
                sigmas.append(sigma)
    for J3 in by_cad.values():  # a receiver's nest moves its CAD point in its body's fit
        columns += list(J3.T)
        sigmas += [sources.mount] * 3
    J = np.array(columns).T
    return E0, (J * np.square(sigmas)) @ J.T


def dp_form(groups: list[np.ndarray], weights: np.ndarray) -> np.ndarray:
    """Q with ΔP² ≈ εᵀQε for a small ε = (ω, t) applied to point groups (each (n, 3), in the frame
    ε acts in): the point moves by ω × p + t, ΔP² = Σ_g w_g² · mean over the group of its |move|²."""
    Q = np.zeros((6, 6))
    for w, pts in zip(weights, groups):
        for p in np.asarray(pts, float):
            A = np.hstack([-np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]]), np.eye(3)])
            Q += w**2 / len(pts) * A.T @ A
    return Q


def quadratic_form_quantiles(Q: np.ndarray, cov: np.ndarray, probs: tuple[float, ...]) -> list[float]:
    """Quantiles of √(εᵀQε) for ε ~ N(0, cov): the Welch–Satterthwaite c·χ²(ν) of the weighted
    sum of χ²(1), the weights the eigenvalues of Q^½ cov Q^½."""
    w, V = np.linalg.eigh(Q)
    half = V @ np.diag(np.sqrt(np.clip(w, 0.0, None))) @ V.T
    lam = np.clip(np.linalg.eigvalsh(half @ cov @ half), 0.0, None)
    if lam.sum() <= 0:
        return [0.0 for _ in probs]
    c, nu = (lam**2).sum() / lam.sum(), lam.sum() ** 2 / (lam**2).sum()
    return [float(np.sqrt(c * chi2_ppf(p, nu))) for p in probs]


def nees(error: np.ndarray, cov: np.ndarray) -> float:
    """εᵀ Σ⁻¹ ε: χ²(6) if the covariance is right."""
    return float(error @ np.linalg.solve(cov, error))
