"""The compensation pose of the local stage (docking paper eq. 14–19, SPEC §4.6).

The paper's eq. 14, 16 and 18 are garbled; the correction is composed from proper
rotations here. All quantities are in one frame F whose axes are the fork frames' (every
fork frame has the axes of `part` at the target pose), e.g. F = world rotated into them.

1. Angle compensation: the measured tilt of the lugs is n2 = Rz(γ) Rx(α) n1, so the lugs are
   rotated by R_a = (Rz(γ) Rx(α))ᵀ about a pivot (the weighted centroid of the measured hole
   centres, so that the rotation moves the lugs as little as possible).
2. Pitch β (optional): the plungers cannot see the rotation about the hole axis y; with
   three forks the hole centres can (SPEC §4.5). β is the weighted 2-D Procrustes rotation
   in the x–z plane taking the rotated measured centres onto the theoretical ones — or a
   pitch error measured otherwise (the iGPS) is undone.
3. Position compensation: the translation taking the weighted centroid of the (rotated)
   measured centres onto that of the theoretical ones: −(Δa, Δb, Δc) of eq. 13 when no
   rotation is applied.

The result is T_F_corr with x_new = T_F_corr x_old for every point of the part.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from scipy.spatial.transform import Rotation

from twin.kernel.errors import SolverError
from twin.solvers import registration
from twin.kernel.transforms import make_T


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


@dataclasses.dataclass(frozen=True)
class Correction:
    T: np.ndarray             # T_F_corr: the part moves from x to T x
    alpha: float              # compensated flip [rad] (the measured tilt; the part turns by −α)
    gamma: float              # compensated roll [rad]
    beta: float               # rotation about y the correction applies [rad] (0 if not solved)
    centre_error: np.ndarray  # (Δa, Δb, Δc) = Σ ω (measured − theoretical) before correction [m]
    translation: np.ndarray   # the translation part of T [m]


def centre_error(measured: np.ndarray, theoretical: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Eq. 13: (Δa, Δb, Δc) = Σ_k ω_k (P_Rk − P_Rk') over the forks."""
    return _weights(weights, len(measured)) @ (np.asarray(measured, float) - np.asarray(theoretical, float))


def _weights(weights, n):
    w = np.asarray(weights, float)
    if w.shape != (n,) or np.any(w < 0) or w.sum() <= 0:
        raise SolverError(f"weights must be {n} non-negative numbers with a positive sum")
    return w / w.sum()


def tilt_from_centres(measured: np.ndarray, theoretical: np.ndarray, weights: np.ndarray) -> tuple[float, float]:
    """(α, γ) of the tilt that the hole centres show, in the angles' own convention: the
    weighted rigid fit of the theoretical centres onto the measured ones, R = Rz(γ) Rx(α) Ry(·)
    (the rotation about y, β, is the pitch's business). Over the outer forks' 1.4 m a hole
    centre's 15 µm is worth 1e-5 rad; the plungers' faces, on a 64 mm circle and as machined
    (0.007°), give the same tilt 10× worse at the outer lugs' lever."""
    if len(measured) < 3:
        raise SolverError("the tilt from the hole centres needs 3 forks")
    fit = registration.fit_transform(np.asarray(theoretical, float), np.asarray(measured, float),
                                     weights=np.asarray(weights, float))
    gamma, alpha, _ = Rotation.from_matrix(fit.R).as_euler("ZXY")
    return float(alpha), float(gamma)


def correction(alpha: float, gamma: float, measured: np.ndarray, theoretical: np.ndarray,
               weights: np.ndarray, solve_beta: bool = True, beta: float | None = None,
               tilt: str = "faces") -> Correction:
    """The correction pose from the fused plunger angles and the measured hole centres (k, 3).

    The pitch about y comes from the centres (`solve_beta`), or is given as the measured
    pitch error `beta` from another instrument (e.g. the iGPS, whose receivers span the
    part), or is left alone. `tilt`: the lugs' tilt (α, γ) as the plungers' faces give it
    (the paper), or from the hole centres (`tilt_from_centres`; the faces' α, γ are then not
    used)."""
    measured = np.asarray(measured, float)
    theoretical = np.asarray(theoretical, float)
    if measured.shape != theoretical.shape or measured.ndim != 2 or measured.shape[1] != 3:
        raise SolverError("measured and theoretical hole centres must both be (k, 3)")
    w = _weights(weights, len(measured))
    if tilt == "centres":
        alpha, gamma = tilt_from_centres(measured, theoretical, w)
    elif tilt != "faces":
        raise SolverError(f"tilt must be 'faces' or 'centres', got {tilt!r}")
    pivot = w @ measured
    R_a = (_rz(gamma) @ _rx(alpha)).T
    rotated = (measured - pivot) @ R_a.T + pivot
    if beta is not None:
        beta = -float(beta)          # undo the measured pitch
        R_b = _ry(beta)
        rotated = (rotated - pivot) @ R_b.T + pivot
    elif solve_beta:
        if len(measured) < 2:
            raise SolverError("the pitch β needs at least 2 hole centres")
        a = (rotated - w @ rotated)[:, [2, 0]]        # (z, x): rotation about +y turns z into x
        b = (theoretical - w @ theoretical)[:, [2, 0]]
        cross = np.sum(w * (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]))
        dot = np.sum(w * (a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1]))
        beta = float(np.arctan2(cross, dot))
        R_b = _ry(beta)
        rotated = (rotated - pivot) @ R_b.T + pivot
    else:
        beta, R_b = 0.0, np.eye(3)
    R = R_b @ R_a
    t_rot = pivot - R @ pivot
    shift = w @ theoretical - w @ rotated
    T = make_T(R, t_rot + shift)
    return Correction(T=T, alpha=float(alpha), gamma=float(gamma), beta=beta,
                      centre_error=centre_error(measured, theoretical, w), translation=T[:3, 3].copy())
