"""The paper's quintic pose path (SPEC §4.3), timed within the leg limits.

The platform moves from T0 to T1 on a straight line in position and a single-axis
rotation, both following s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (zero velocity and acceleration at
both ends). Leg set-points come from inverse kinematics at every control cycle (the path
is sampled at the control rate), so the platform — not each leg independently — follows
the intended path.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.spatial.transform import Rotation

from twin.hexapod.geometry import HexapodGeometry, leg_vectors_along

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

    def sample(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rotations (N, 3, 3), positions (N, 3) and twists (N, 6) [v (m/s), ω (rad/s),
        both in base] at the given times [s]."""
        t = np.asarray(times, dtype=float)
        if self.duration > 0:
            tau = np.clip(t / self.duration, 0.0, 1.0)
            ds = 30.0 * tau**2 * (1.0 - tau) ** 2 / self.duration
        else:
            tau, ds = np.ones_like(t), np.zeros_like(t)
        s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
        R = Rotation.from_rotvec(s[:, None] * self.w).as_matrix() @ self.T0[:3, :3]
        p = self.T0[:3, 3] + s[:, None] * self.dp
        return R, p, np.hstack([ds[:, None] * self.dp, ds[:, None] * self.w])


def quintic_path(geometry: HexapodGeometry, T0: np.ndarray, T1: np.ndarray, *,
                 max_velocity: float, max_acceleration: float, max_jerk: float,
                 samples: int = 50) -> QuinticPosePath:
    """The shortest quintic from T0 to T1 whose legs stay within the velocity,
    acceleration and jerk limits (leg travel taken from IK along the path)."""
    R, p, _ = QuinticPosePath(T0, T1, 1.0).sample(np.linspace(0.0, 1.0, samples))
    L = np.linalg.norm(leg_vectors_along(geometry, R, p), axis=2)
    travel = float(np.max(np.abs(L[-1] - L[0])))
    # Legs are not exactly quintic when the pose is (IK is nonlinear); 5 % margin covers it.
    travel = max(travel, float(np.max(np.abs(L - L[0])))) * 1.05
    if travel == 0.0:
        return QuinticPosePath(T0, T1, 0.0)
    duration = max(_S1 * travel / max_velocity, np.sqrt(_S2 * travel / max_acceleration),
                   np.cbrt(_S3 * travel / max_jerk))
    return QuinticPosePath(T0, T1, float(duration))

