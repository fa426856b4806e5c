"""Flip angle α and roll angle γ of a lug face from its plunger contacts (SPEC §4.4).

Per fork, the plunger tips touching the lug face give points of the face plane S2; the
nominal (docked) face plane S1 has normal n1 = +y of the fork frame (the hole axis). The
rotation from n1 to n2 is decomposed as n2 = Rz(γ) Rx(α) n1, so

    n2 = (−sin γ cos α, cos γ cos α, sin α),  α = asin(n2_z),  γ = atan2(−n2_x, n2_y).

This is the exact form of the paper's eq. 9–10 (whose arccos and law-of-cosines forms give
the magnitudes of the same two angles); the pitch β about y leaves the face plane
unchanged and is invisible to plungers. The forks are combined with weights ω summing to 1
(eq. 9 written correctly: one term per fork).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.kernel.errors import SolverError

#: Nominal face normal in the fork frame: the hole axis.
N1 = np.array([0.0, 1.0, 0.0])


@dataclasses.dataclass(frozen=True)
class FaceAngles:
    alpha: float        # flip, about x [rad]
    gamma: float        # roll, about z [rad]
    offset: float       # signed distance of the face from the nominal plane along n1, at the
                        # contacts' centroid [m]
    normal: np.ndarray  # fitted unit normal n2 (sign chosen to agree with n1)
    rms: float          # RMS distance of the contacts from the fitted plane [m]


def contact_points(mounts: np.ndarray, axes: np.ndarray, zero_reach: float, readings: np.ndarray) -> np.ndarray:
    """Contact points (n, 3) of plungers mounted at `mounts` (n, 3), measuring along unit
    `axes` (n, 3 or 3,; the direction in which the reading grows), whose tip front is
    `zero_reach` [m] from the mount at reading 0: mount + (zero_reach + reading) · axis."""
    reach = zero_reach + np.asarray(readings, float)
    return np.asarray(mounts, float) + reach[:, None] * np.asarray(axes, float)


def face_angles(points: np.ndarray, nominal_offset: float = 0.0) -> FaceAngles:
    """α, γ of the plane through ≥ 3 contact points (n, 3) given in the fork frame."""
    p = np.asarray(points, float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 3:
        raise SolverError(f"a face plane needs at least 3 contact points (n, 3), got {p.shape}")
    c = p.mean(axis=0)
    _, s, Vt = np.linalg.svd(p - c)
    if s[1] < 1e-9 * max(s[0], 1e-300):
        raise SolverError("the plunger contacts are collinear: the face plane is undetermined")
    n = Vt[2]
    if n @ N1 < 0:
        n = -n
    alpha = float(np.arcsin(np.clip(n[2], -1.0, 1.0)))
    gamma = float(np.arctan2(-n[0], n[1]))
    rms = float(np.sqrt(np.mean(((p - c) @ n) ** 2)))
    return FaceAngles(alpha, gamma, float(c @ N1) - nominal_offset, n, rms)


def normal_angles(R_fork_lug: np.ndarray) -> tuple[float, float]:
    """α, γ of a lug orientation relative to its fork (the truth the plungers estimate)."""
    a, g = axis_angles(R_fork_lug @ N1)
    return float(a), float(g)


def axis_angles(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """α, γ of lug hole axes `n` (…, 3) in their forks' frames (R_fork_lug @ N1), many at once."""
    return np.arcsin(np.clip(n[..., 2], -1.0, 1.0)), np.arctan2(-n[..., 0], n[..., 1])


def fuse(values: np.ndarray, weights: np.ndarray | None = None) -> float:
    """Weighted combination over forks, weights normalised to sum to 1 (ω1 + ω2 + ω3 = 1)."""
    v = np.asarray(values, float)
    w = np.full(len(v), 1.0 / len(v)) if weights is None else np.asarray(weights, float)
    if w.shape != v.shape or np.any(w < 0) or w.sum() <= 0:
        raise SolverError(f"fork weights must be {len(v)} non-negative numbers with a positive sum")
    return float(v @ (w / w.sum()))
