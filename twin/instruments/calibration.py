"""Calibrated instrument poses: the true pose with a seeded calibration error.

A calibration (a bundle adjustment of the iGPS network, a hand-eye calibration of a camera)
leaves a residual error; the twin draws it once per run, per instrument, from the scenario's
1σ, and gives the estimation code only the calibrated pose.
"""

from __future__ import annotations

import numpy as np

from twin.kernel.transforms import make_T, rotvec_to_matrix


def calibrated_pose(T_world_true: np.ndarray, rng: np.random.Generator, position_sigma: float,
                    angle_sigma: float) -> np.ndarray:
    """T_world_calibrated = T_world_true ∘ (small rotation about the instrument's origin, shift):
    per-axis 1σ `position_sigma` [m] and `angle_sigma` [rad]."""
    dp = rng.normal(0.0, position_sigma, 3)
    dw = rng.normal(0.0, angle_sigma, 3)
    return T_world_true @ make_T(rotvec_to_matrix(dw), dp)
