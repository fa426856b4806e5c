"""Kinematic calibration of a hexapod from measured platform poses (issue 41).

The usual 42 parameters of a 6-UPS hexapod: each leg's base joint centre b_k (3) and platform
joint centre a_k (3), and the leg length at which its encoder reads zero, L0_k (1). A pose
T_k = (R_k, p_k) of the platform in the base frame, measured (a laser tracker on nests of both),
and the encoders' readings q_k (6) give six equations

    |p_k + R_k a_i − b_i| − (L0_i + q_ki) = 0,

the inverse-kinematic calibration of Zhuang (1997) and Wampler et al. (1995). They are solved by
Gauss–Newton restricted to the directions the poses observe: the identification Jacobian's
singular values say which those are. A direction whose singular value vanishes (relative to
the largest) or whose predicted standard deviation exceeds `SEPARATION_LIMIT` is one the poses
cannot separate: the solution takes no step along it (its parameters stay at about the drawing's
values) and names them, not guessed. The
residuals are taken as equally weighted leg-length errors (the poses' noise projected onto the
legs, about equal for a platform near home), their scale estimated from the fit.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.kernel.errors import SolverError
from twin.kernel.hexapod_geometry import HexapodGeometry, leg_lengths

#: A direction of the parameters the poses determine worse than this (1σ) [m] is not separated:
#: anchor and zero errors of a built machine are tens of µm, so a millimetre says nothing.
SEPARATION_LIMIT = 1e-3
#: ... and one whose singular value is below this share of the largest is not observed at all.
RANK_RATIO = 1e-9
#: Fewest poses: six equations each, for 42 parameters.
MIN_POSES = 7
NAMES = tuple(f"base joint {k + 1} {ax}" for k in range(6) for ax in "xyz") + \
    tuple(f"platform joint {k + 1} {ax}" for k in range(6) for ax in "xyz") + \
    tuple(f"leg {k + 1} zero length" for k in range(6))


@dataclasses.dataclass(frozen=True)
class Calibration:
    geometry: HexapodGeometry       # the identified machine (no step along what is not separated)
    parameters: np.ndarray          # (42,) b (18), a (18), L0 (6) [m]
    sigma: np.ndarray               # (42,) 1σ of each, nan where not separated [m]
    separated: np.ndarray           # (42,) bool: the poses determine it
    singular_values: np.ndarray     # of the identification Jacobian, descending
    unseparated: tuple[tuple[str, ...], ...]   # per direction not separated, the parameters in it
    residual_rms: float             # leg-length residual RMS at the solution [m]
    poses: int


def _unpack(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return theta[:18].reshape(6, 3), theta[18:36].reshape(6, 3), theta[36:]


def _residuals(theta: np.ndarray, R: np.ndarray, p: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(K·6,) residuals and (K·6, 42) their Jacobian."""
    b, a, L0 = _unpack(theta)
    Ra = np.einsum("kij,nj->kni", R, a)                     # (K, 6, 3)
    v = Ra + p[:, None, :] - b[None]
    L = np.linalg.norm(v, axis=2)
    u = v / L[..., None]
    r = (L - L0[None] - q).ravel()
    K = len(R)
    J = np.zeros((K, 6, 42))
    for i in range(6):
        J[:, i, 3 * i:3 * i + 3] = -u[:, i]
        J[:, i, 18 + 3 * i:18 + 3 * i + 3] = np.einsum("kji,kj->ki", R, u[:, i])   # Rᵀ u
        J[:, i, 36 + i] = -1.0
    return r, J.reshape(K * 6, 42)


def _strong(s: np.ndarray, r: np.ndarray) -> np.ndarray:
    """The directions (singular values s, descending) determined to better than SEPARATION_LIMIT
    at the residuals' scale, and observed at all."""
    observed = s > RANK_RATIO * s[0]
    scale = float(np.sqrt(r @ r / max(len(r) - int(observed.sum()), 1)))
    return observed & (scale < SEPARATION_LIMIT * s)


def identify(nominal: HexapodGeometry, T_base_platform: np.ndarray, encoders: np.ndarray,
             iterations: int = 20) -> Calibration:
    """The machine's parameters from K measured poses (K, 4, 4) and the encoders' readings at
    them (K, 6) [m], starting from the drawing (`nominal`)."""
    T = np.asarray(T_base_platform, float)
    q = np.asarray(encoders, float)
    if T.ndim != 3 or T.shape[1:] != (4, 4) or q.shape != (len(T), 6):
        raise SolverError(f"poses (K, 4, 4) and encoder readings (K, 6) expected, got "
                          f"{T.shape} and {q.shape}")
    if len(T) < MIN_POSES:
        raise SolverError(f"{len(T)} poses give {6 * len(T)} equations for 42 parameters; "
                          f"at least {MIN_POSES} poses are needed")
    R, p = T[:, :3, :3], T[:, :3, 3]
    theta0 = np.concatenate([nominal.base_anchors.ravel(), nominal.platform_anchors.ravel(), nominal.encoder_zero])
    # Gauss–Newton from the drawing, each step only along the directions the poses determine to
    # better than SEPARATION_LIMIT at the current residuals' scale (a step along a weak direction
    # would be the noise amplified): the set grows as the residuals fall.
    theta = theta0.copy()
    for _ in range(iterations):
        r, J = _residuals(theta, R, p, q)
        U, s, Vt = np.linalg.svd(J, full_matrices=False)
        strong = _strong(s, r)
        step = -(Vt[strong].T @ ((U[:, strong].T @ r) / s[strong]))
        theta = theta + step
        if np.max(np.abs(step)) < 1e-12:
            break
    r, J = _residuals(theta, R, p, q)
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    strong = _strong(s, r)
    weak = ~strong
    scale = float(np.sqrt(r @ r / max(len(r) - int(strong.sum()), 1)))
    sd_direction = scale / s
    cov = (Vt[strong].T * (sd_direction[strong] ** 2)) @ Vt[strong]
    touched = np.abs(Vt[weak]).max(axis=0) > 0.1 if weak.any() else np.zeros(42, bool)
    sigma = np.where(touched, np.nan, np.sqrt(np.clip(np.diag(cov), 0.0, None)))
    groups = tuple(tuple(NAMES[j] for j in np.flatnonzero(np.abs(v) > 0.1)) for v in Vt[weak])
    b, a, L0 = _unpack(theta)
    home = dataclasses.replace(nominal, base_anchors=b, platform_anchors=a, zero_offsets=np.zeros(6))
    geometry = dataclasses.replace(home, zero_offsets=L0 - leg_lengths(home, nominal.T_base_home))
    return Calibration(geometry, theta, sigma, ~touched, s, groups, float(np.sqrt(np.mean(r ** 2))), len(T))
