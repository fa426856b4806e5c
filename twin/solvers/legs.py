"""The compensation step of the docking paper (eq. 17, SPEC §4.6) on top of the hexapod's
kinematics (`twin.kernel.hexapod_geometry`): the leg increments K = L' − L of a pose change, and
the B steps it is executed in.

The paper steps the leg lengths, L + (b/B)·K. The twin steps the pose instead
(`compensation_poses`: b/B of the way along the single-axis rotation and the straight
line), and the controller follows each step as a pose path with inverse kinematics at every
control cycle, so the platform, not each leg independently, moves on the intended line.
For the small compensation moves the two agree to first order (a test checks it).
"""

from __future__ import annotations

import numpy as np

from twin.kernel.errors import SolverError
from twin.kernel.hexapod_geometry import HexapodGeometry, check_workspace, leg_lengths
from twin.kernel.transforms import interpolate_T


def leg_increments(geometry: HexapodGeometry, T_base_platform: np.ndarray,
                   T_base_platform_new: np.ndarray) -> np.ndarray:
    """K = L(new) − L(current) [m] (6,); raises `WorkspaceError` if the new pose is out of reach."""
    check_workspace(geometry, T_base_platform_new, "the compensated pose")
    return leg_lengths(geometry, T_base_platform_new) - leg_lengths(geometry, T_base_platform)


def compensation_poses(T_start: np.ndarray, T_goal: np.ndarray, steps: int) -> list[np.ndarray]:
    """The B intermediate goals b/B of the way from T_start to T_goal, b = 1..B."""
    if steps < 1:
        raise SolverError(f"the number of compensation steps must be ≥ 1, got {steps}")
    return [interpolate_T(T_start, T_goal, b / steps) for b in range(1, steps + 1)]
