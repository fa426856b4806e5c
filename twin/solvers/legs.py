"""Leg-length increments for a pose change (docking paper eq. 17, SPEC §4.6).

The inverse kinematics itself lives with the hexapod (`twin.hexapod.geometry`); this is
the paper's compensation step on top of it: K = L' − L, executed in B equal steps.
"""

from __future__ import annotations

import numpy as np

from twin.errors import SolverError
from twin.hexapod.geometry import HexapodGeometry, check_workspace, leg_lengths


def leg_increments(geometry: HexapodGeometry, T_base_platform: np.ndarray,
                   T_base_platform_new: np.ndarray) -> np.ndarray:
    """K = L(new) − L(current) [m] (6,); raises `WorkspaceError` if the new pose is out of reach."""
    check_workspace(geometry, T_base_platform_new, "the compensated pose")
    return leg_lengths(geometry, T_base_platform_new) - leg_lengths(geometry, T_base_platform)


def stepped_lengths(lengths: np.ndarray, increments: np.ndarray, steps: int) -> np.ndarray:
    """(B, 6) leg-length set-points L + (b/B)·K, b = 1..B: the paper's B small steps."""
    if steps < 1:
        raise SolverError(f"the number of compensation steps must be ≥ 1, got {steps}")
    fractions = np.arange(1, steps + 1)[:, None] / steps
    return np.asarray(lengths, float)[None, :] + fractions * np.asarray(increments, float)[None, :]
