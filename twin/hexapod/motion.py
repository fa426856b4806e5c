"""The paper's quintic pose path (SPEC §4.3), timed within the leg limits.

The platform moves from T0 to T1 on a straight line in position and a single-axis
rotation, both following s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (zero velocity and acceleration at
both ends). Leg set-points come from inverse kinematics at every control cycle, so the
platform — not each leg independently — follows the intended path.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.spatial.transform import Rotation

from twin.hexapod.geometry import HexapodGeometry, leg_lengths
from twin.transforms import make_T, rotvec_to_matrix

# Peaks of s(τ)'s derivatives over τ ∈ [0, 1]: 15/8, 10/√3, 60.
_S1, _S2, _S3 = 1.875, 10.0 / np.sqrt(3.0), 60.0


@dataclasses.dataclass(frozen=True)
class QuinticPosePath:
    T0: np.ndarray
    T1: np.ndarray
    duration: float
    dp: np.ndarray = dataclasses.field(init=False, repr=False)
    w: np.ndarray = dataclasses.field(init=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "dp", self.T1[:3, 3] - self.T0[:3, 3])
        object.__setattr__(self, "w", Rotation.from_matrix(self.T1[:3, :3] @ self.T0[:3, :3].T).as_rotvec())

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Pose and twist [v (m/s), ω (rad/s), both in base] at time t."""
        tau = min(max(t / self.duration, 0.0), 1.0) if self.duration > 0 else 1.0
        s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
        ds = 30.0 * tau**2 * (1.0 - tau) ** 2 / self.duration if self.duration > 0 else 0.0
        T = make_T(rotvec_to_matrix(s * self.w) @ self.T0[:3, :3], self.T0[:3, 3] + s * self.dp)
        return T, np.r_[ds * self.dp, ds * self.w]


def quintic_path(geometry: HexapodGeometry, T0: np.ndarray, T1: np.ndarray, *,
                 max_velocity: float, max_acceleration: float, max_jerk: float,
                 samples: int = 50) -> QuinticPosePath:
    """The shortest quintic from T0 to T1 whose legs stay within the velocity,
    acceleration and jerk limits (leg travel taken from IK along the path)."""
    unit = QuinticPosePath(T0, T1, 1.0)
    L = np.array([leg_lengths(geometry, unit.at(t)[0]) for t in np.linspace(0.0, 1.0, samples)])
    travel = float(np.max(np.abs(L[-1] - L[0])))
    # Legs are not exactly quintic when the pose is (IK is nonlinear); 5 % margin covers it.
    travel = max(travel, float(np.max(np.abs(L - L[0])))) * 1.05
    if travel == 0.0:
        return QuinticPosePath(T0, T1, 0.0)
    duration = max(_S1 * travel / max_velocity, np.sqrt(_S2 * travel / max_acceleration),
                   np.cbrt(_S3 * travel / max_jerk))
    return QuinticPosePath(T0, T1, float(duration))

