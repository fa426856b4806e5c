"""Docking quality ΔP, Δθ, λ, η, χ (docking paper eq. 20–22, SPEC §4.7).

Evaluated the same way for the estimate (points placed by the measured pose) and for the
truth (points placed by the simulation's pose). Angles are computed in the target frame of
the part (axes of the fork frames: x span, y chord, z up), with signed arctangents of the
paper's ratios (eq. 21 takes absolute values, which would hide the sign of an error):

    λ = atan((z1 − z3)/(y1 − y3))                      installation angle (P_E1, P_E3)
    η = atan((z7 − z4 + z5 − z2)/(x7 − x4 + x5 − x2))  dihedral (P_E2–P_E5, P_E4–P_E7)
    χ = atan((x8 − x6)/(y8 − y6))                      sweep (P_E6, P_E8)

Each group error of eq. 22 is the RMS over its points (|ΔP_A|, |ΔP_E|, |ΔP_R|) or the
(signed) angle error; ΔP and Δθ are the weighted quadratic sums with the default weights
1/√3 and 1/√5, which make them quadratic means.

The 3-D deviation analysis of the paper's Fig. 10 (the design model fitted to the measured
points, then its deviation from the theoretical model) is read here as the largest |Δp| over
the part's named points: the ± range of its colour scale, at the points the twin knows.

Beside the paper's Δθ stands the rigid rotation itself, |θ| of R_targetᵀ·R_part (the angle of
the rotation vector): Δθ mixes five angles of which λ, η, χ each see only the component about
one axis, so for a rigid pose it understates the rotation: by √5/√2 ≈ 1.6 about the span (x:
α and λ see it) or the vertical (z: γ and χ), by √5 ≈ 2.2 about the chord (y: only η).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.kernel.transforms import rotation_angle, transform_points

W_POSITION = np.full(3, 1.0 / np.sqrt(3.0))
W_ANGLE = np.full(5, 1.0 / np.sqrt(5.0))


@dataclasses.dataclass(frozen=True)
class DockingQuality:
    dP_A: float      # RMS point error of P_A1..6 [m]
    dP_E: float      # RMS point error of P_E1..8 [m]
    dP_R: float      # RMS point error of P_R1..3 [m]
    d_alpha: float   # flip error [rad]
    d_gamma: float   # roll error [rad]
    d_lambda: float  # installation-angle error [rad]
    d_eta: float     # dihedral error [rad]
    d_chi: float     # sweep error [rad]
    dP: float        # composite position error [m]
    dtheta: float    # composite angle error [rad]
    rotation: float = 0.0  # the rigid rotation's magnitude [rad]
    deviation: float = 0.0  # the largest |Δp| over P_A, P_E and P_R [m]: Fig. 10's range

    def as_dict_mm_deg(self) -> dict:
        """Report form: mm and degrees, unit in every key."""
        out = {f"{k}_mm": getattr(self, k) * 1e3 for k in ("dP_A", "dP_E", "dP_R")}
        out |= {f"{k}_deg": float(np.degrees(getattr(self, k)))
                for k in ("d_alpha", "d_gamma", "d_lambda", "d_eta", "d_chi")}
        out["position_error_mm"] = self.dP * 1e3
        out["angle_error_deg"] = float(np.degrees(self.dtheta))
        out["rotation_deg"] = float(np.degrees(self.rotation))
        out["deviation_range_mm"] = self.deviation * 1e3
        return out


def evaluation_angles(E: np.ndarray) -> np.ndarray:
    """(λ, η, χ) [rad] of evaluation points P_E1..8 (8, 3) given in the target frame."""
    x, y, z = E[:, 0], E[:, 1], E[:, 2]
    lam = np.arctan2(z[0] - z[2], y[0] - y[2])
    eta = np.arctan2(z[6] - z[3] + z[4] - z[1], x[6] - x[3] + x[4] - x[1])
    chi = np.arctan2(x[7] - x[5], y[7] - y[5])
    return np.array([lam, eta, chi])


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def docking_quality(T_target_part: np.ndarray, attitude: np.ndarray, evaluation: np.ndarray,
                    lug_holes: np.ndarray, d_alpha: float, d_gamma: float,
                    w_position: np.ndarray = W_POSITION, w_angle: np.ndarray = W_ANGLE) -> DockingQuality:
    """Metrics of a part pose given relative to its target pose (T_target_part = identity when
    docked), from the design coordinates of the feature points in `part`, and the flip and
    roll errors (estimated by the plungers, or true from the pose)."""
    design = (attitude, evaluation, lug_holes)
    return points_quality(tuple(transform_points(T_target_part, pts) for pts in design), design, d_alpha, d_gamma,
                          rotation_angle(np.asarray(T_target_part)[:3, :3]), w_position, w_angle)


def points_quality(now: tuple, design: tuple, d_alpha: float, d_gamma: float, rotation: float,
                   w_position: np.ndarray = W_POSITION, w_angle: np.ndarray = W_ANGLE) -> DockingQuality:
    """Metrics of the points where they are (P_A, P_E, P_R, each (N, 3) in the target frame:
    measured each, as the paper re-measures them, or placed by a pose) against their design."""
    groups, largest = [], 0.0
    for pts, ref in zip(now, design):
        d = np.linalg.norm(np.asarray(pts, float) - ref, axis=1)
        groups.append(float(np.sqrt(np.mean(d * d))))
        largest = max(largest, float(d.max()))
    angles = _wrap(evaluation_angles(np.asarray(now[1], float)) - evaluation_angles(np.asarray(design[1], float)))
    dA = np.array([d_alpha, d_gamma, *angles])
    dP = float(np.sqrt(np.sum((np.asarray(w_position) * groups) ** 2)))
    dtheta = float(np.sqrt(np.sum((np.asarray(w_angle) * dA) ** 2)))
    return DockingQuality(*groups, float(d_alpha), float(d_gamma), *map(float, angles), dP, dtheta, float(rotation),
                          largest)
