"""Bursa–Wolf 7-parameter similarity by Gauss–Newton (gantry paper eq. 5–12, SPEC §5.5).

    P_L = (1 + ε) R(rx, ry, rz) P_P + ΔP

Two rotation conventions are in use for the same seven numbers, and they differ in the sign
of the angles (R versus Rᵀ); we name them as EPSG and PROJ do:

- ``position_vector`` (EPSG 9606): R rotates the position vector,
  R = Rx(rx) Ry(ry) Rz(rz) — the exact (not small-angle) matrix PROJ's
  ``+proj=helmert +exact +convention=position_vector`` applies;
- ``coordinate_frame`` (EPSG 9607): the angles rotate the axes, R_cf(r) = R_pv(r)ᵀ.

Parameters are SI: translations [m], angles [rad], ε dimensionless (ppm × 1e-6 at the edges).
The Gauss–Newton iteration is seeded with the closed-form Umeyama similarity, so it
converges in a couple of steps even from large rotations.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.kernel.errors import SolverError
from twin.solvers.registration import check_points, fit_transform

CONVENTIONS = ("position_vector", "coordinate_frame")


def _axis(i: int, a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    j, k = (i + 1) % 3, (i + 2) % 3
    R = np.eye(3)
    R[j, j], R[j, k], R[k, j], R[k, k] = c, -s, s, c
    return R


_G = [np.array([[0, 0, 0], [0, 0, -1], [0, 1, 0]], float),   # generators of Rx, Ry, Rz
      np.array([[0, 0, 1], [0, 0, 0], [-1, 0, 0]], float),
      np.array([[0, -1, 0], [1, 0, 0], [0, 0, 0]], float)]


def rotation(angles: np.ndarray, convention: str = "position_vector") -> np.ndarray:
    """The Bursa–Wolf rotation matrix for angles (rx, ry, rz) [rad] in `convention`."""
    _check_convention(convention)
    rx, ry, rz = angles
    R = _axis(0, rx) @ _axis(1, ry) @ _axis(2, rz)
    return R if convention == "position_vector" else R.T


def angles_from_rotation(R: np.ndarray, convention: str = "position_vector") -> np.ndarray:
    """Inverse of `rotation` (angles in (−π, π], ry in [−π/2, π/2])."""
    _check_convention(convention)
    M = R if convention == "position_vector" else R.T
    # M = Rx Ry Rz: M[0,2] = sin ry, M[1,2] = −sin rx cos ry, M[0,1] = −cos ry sin rz.
    ry = np.arcsin(np.clip(M[0, 2], -1.0, 1.0))
    rx = np.arctan2(-M[1, 2], M[2, 2])
    rz = np.arctan2(-M[0, 1], M[0, 0])
    return np.array([rx, ry, rz])


@dataclasses.dataclass(frozen=True)
class BursaWolf:
    translation: np.ndarray   # ΔP [m]
    angles: np.ndarray        # (rx, ry, rz) [rad] in `convention`
    scale: float              # ε (dimensionless)
    convention: str
    residuals: np.ndarray | None = None  # (n, 3) P_L − model(P_P) after the fit
    iterations: int = 0

    @property
    def R(self) -> np.ndarray:
        return rotation(self.angles, self.convention)

    def apply(self, points: np.ndarray) -> np.ndarray:
        return (1.0 + self.scale) * np.asarray(points, float) @ self.R.T + self.translation

    def inverse(self, points: np.ndarray) -> np.ndarray:
        """The points (n, 3) that `apply` maps onto `points`."""
        return (np.asarray(points, float) - self.translation) @ self.R / (1.0 + self.scale)

    @property
    def rms(self) -> float:
        return float(np.sqrt(np.mean(np.sum(self.residuals ** 2, axis=1))))


def _check_convention(convention: str) -> None:
    if convention not in CONVENTIONS:
        raise SolverError(f"unknown rotation convention {convention!r}; "
                          f"choose one of {', '.join(CONVENTIONS)}")


def fit_bursa_wolf(from_pts: np.ndarray, to_pts: np.ndarray,
                   convention: str = "position_vector", tol: float = 1e-14,
                   max_iterations: int = 20) -> BursaWolf:
    """The seven parameters mapping `from_pts` (P_P) onto `to_pts` (P_L) in least squares."""
    _check_convention(convention)
    a, b = check_points(from_pts, to_pts)
    seed = fit_transform(a, b, "similarity")
    x = np.concatenate([seed.t, angles_from_rotation(seed.R, "position_vector"), [seed.scale - 1.0]])
    n = len(a)
    for it in range(1, max_iterations + 1):
        Rx, Ry, Rz = (_axis(i, x[3 + i]) for i in range(3))
        R = Rx @ Ry @ Rz
        k = 1.0 + x[6]
        r = (b - (k * a @ R.T + x[:3])).ravel()
        J = np.zeros((3 * n, 7))
        J[:, :3] = np.tile(np.eye(3), (n, 1))
        dRs = (Rx @ _G[0] @ Ry @ Rz, Rx @ Ry @ _G[1] @ Rz, Rx @ Ry @ Rz @ _G[2])
        for i, dR in enumerate(dRs):
            J[:, 3 + i] = (k * a @ dR.T).ravel()
        J[:, 6] = (a @ R.T).ravel()
        step, *_ = np.linalg.lstsq(J, r, rcond=None)
        x = x + step
        if np.max(np.abs(step)) < tol * max(1.0, np.max(np.abs(x))):
            break
    R = rotation(x[3:6], "position_vector")
    residuals = b - ((1.0 + x[6]) * a @ R.T + x[:3])
    angles = angles_from_rotation(R, convention)
    return BursaWolf(translation=x[:3].copy(), angles=angles, scale=float(x[6]),
                     convention=convention, residuals=residuals, iterations=it)
