"""Platform pose paths (SPEC §4.3), timed within the leg limits.

A path moves a *control point* c (fixed in the platform, e.g. the lug-hole centroid) on a
straight line and turns the platform about it by a single-axis rotation, so the lugs move
on the intended path whatever the platform's own origin does. Two time laws:

- `QuinticPosePath`: the paper's quintic (`twin.kernel.timelaw`), timed so the legs stay within
  their limits;
- `RuckigPosePath`: a jerk-limited, time-synchronised (phase-synchronised: a straight line
  in pose space) trajectory from ruckig over the six pose coordinates, with pose-space limits
  derived from the leg limits and checked against the legs by inverse kinematics.

Both sample at the control rate: leg set-points come from inverse kinematics at every
control cycle, so the platform — not each leg independently — follows the path.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from ruckig import InputParameter, Result, Ruckig, Synchronization, Trajectory
from scipy.spatial.transform import Rotation

from twin.kernel.errors import KinematicsError
from twin.kernel.hexapod_geometry import HexapodGeometry, leg_vectors_along
from twin.kernel.timelaw import quintic, quintic_duration, quintic_rate



@dataclasses.dataclass(frozen=True)
class _Line:
    """Endpoints of a straight pose line about a control point (all in `base`)."""

    T0: np.ndarray
    T1: np.ndarray
    pivot: np.ndarray  # control point in the platform frame

    @property
    def c0(self) -> np.ndarray:
        return self.T0[:3, :3] @ self.pivot + self.T0[:3, 3]

    @property
    def c1(self) -> np.ndarray:
        return self.T1[:3, :3] @ self.pivot + self.T1[:3, 3]

    @property
    def w(self) -> np.ndarray:
        return Rotation.from_matrix(self.T1[:3, :3] @ self.T0[:3, :3].T).as_rotvec()

    def poses(self, c: np.ndarray, theta: np.ndarray, cdot: np.ndarray, omega: np.ndarray):
        """(R, p, twist) from control-point positions/velocities and rotation vectors/rates."""
        R = Rotation.from_rotvec(theta).as_matrix() @ self.T0[:3, :3]
        arm = R @ self.pivot
        p = c - arm
        v = cdot - np.cross(omega, arm)
        return R, p, np.hstack([v, omega])


@dataclasses.dataclass(frozen=True)
class QuinticPosePath:
    T0: np.ndarray
    T1: np.ndarray
    duration: float
    pivot: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(3))

    def sample(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rotations (N, 3, 3), positions (N, 3) and twists (N, 6) [v (m/s) of the platform
        origin, ω (rad/s), both in base] at the given times [s]."""
        line = _Line(self.T0, self.T1, np.asarray(self.pivot, float))
        t = np.asarray(times, dtype=float)
        if self.duration > 0:
            tau = np.clip(t / self.duration, 0.0, 1.0)
            ds = quintic_rate(tau) / self.duration
        else:
            tau, ds = np.ones_like(t), np.zeros_like(t)
        s = quintic(tau)
        dc, w = line.c1 - line.c0, line.w
        return line.poses(line.c0 + s[:, None] * dc, s[:, None] * w, ds[:, None] * dc, ds[:, None] * w)


def _leg_travel(geometry, path) -> np.ndarray:
    R, p, _ = path.sample(np.linspace(0.0, path.duration, 50) if path.duration > 0 else np.zeros(1))
    return np.linalg.norm(leg_vectors_along(geometry, R, p), axis=2)


def quintic_path(geometry: HexapodGeometry, T0: np.ndarray, T1: np.ndarray, *,
                 max_velocity: float, max_acceleration: float, max_jerk: float,
                 pivot: np.ndarray | None = None) -> QuinticPosePath:
    """The shortest quintic from T0 to T1 whose legs stay within the velocity,
    acceleration and jerk limits (leg travel taken from IK along the path)."""
    pivot = np.zeros(3) if pivot is None else np.asarray(pivot, float)
    L = _leg_travel(geometry, QuinticPosePath(T0, T1, 1.0, pivot))
    # Legs are not exactly quintic when the pose is (IK is nonlinear); 5 % margin covers it.
    travel = max(float(np.max(np.abs(L[-1] - L[0]))), float(np.max(np.abs(L - L[0])))) * 1.05
    if travel == 0.0:
        return QuinticPosePath(T0, T1, 0.0, pivot)
    duration = quintic_duration(travel, max_velocity, max_acceleration, max_jerk)
    return QuinticPosePath(T0, T1, float(duration), pivot)


@dataclasses.dataclass(frozen=True)
class RuckigPosePath:
    T0: np.ndarray
    T1: np.ndarray
    pivot: np.ndarray
    trajectory: Trajectory

    @property
    def duration(self) -> float:
        return float(self.trajectory.duration)

    def sample(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        line = _Line(self.T0, self.T1, np.asarray(self.pivot, float))
        t = np.clip(np.asarray(times, dtype=float), 0.0, self.duration)
        pos, vel = states_at(self.trajectory, t)
        return line.poses(pos[:, :3], pos[:, 3:], vel[:, :3], vel[:, 3:])


def states_at(trajectory: Trajectory, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions and velocities (N, dofs) of a ruckig trajectory at times `t`: what
    `Trajectory.at_time` returns, bit for bit, evaluated for all N at once from its profiles'
    phases (one Python call per sample was 0.2 s a docking trial). A trajectory with a braking
    pre-phase or several sections (not made here: every path starts and ends at rest) goes
    through `at_time` itself."""
    sections = trajectory.profiles
    if len(sections) != 1 or any(p.brake.duration != 0.0 for p in sections[0]):
        state = np.array([trajectory.at_time(ti)[:2] for ti in t.tolist()]).reshape(len(t), 2, -1)
        return state[:, 0], state[:, 1]
    pos, vel = np.empty((len(t), len(sections[0]))), np.empty((len(t), len(sections[0])))
    for d, p in enumerate(sections[0]):
        t_sum = np.cumsum(p.t)   # ruckig's own partial sums, in its order
        ps, vs, acc, jerk = (np.asarray(x, float) for x in (p.p, p.v, p.a, p.j))
        k = np.minimum(np.searchsorted(t_sum, t, side="right"), len(t_sum) - 1)   # the phase t falls in
        tau = t - np.where(k > 0, t_sum[np.maximum(k - 1, 0)], 0.0)
        # at or past the end: from the final state, its acceleration held, no jerk (as at_time)
        end = (t >= trajectory.duration) | (t >= t_sum[-1])
        tau = np.where(end, t - t_sum[-1], tau)
        p0, v0, a0 = (np.where(end, x[-1], x[k]) for x in (ps, vs, acc))
        j = np.where(end, 0.0, jerk[k])
        pos[:, d] = p0 + tau * (v0 + tau * (a0 / 2 + tau * j / 6))   # ruckig's integrate(), its operation order
        vel[:, d] = v0 + tau * (a0 + tau * j / 2)
    return pos, vel


def ruckig_path(geometry: HexapodGeometry, T0: np.ndarray, T1: np.ndarray, *,
                max_velocity: float, max_acceleration: float, max_jerk: float,
                pivot: np.ndarray | None = None) -> RuckigPosePath:
    """A jerk-limited straight pose line from T0 to T1 about `pivot`.

    Pose-space limits: a leg's rate is at most |v_c| + |ω| ρ, ρ the largest distance of a
    platform anchor from the control point; the leg limit is split between the two. The
    sampled legs are checked by IK and the limits scaled down until they hold."""
    pivot = np.zeros(3) if pivot is None else np.asarray(pivot, float)
    line = _Line(T0, T1, pivot)
    rho = float(np.max(np.linalg.norm(geometry.platform_anchors - pivot, axis=1)))
    start, target = np.zeros(6), np.concatenate([line.c1 - line.c0, line.w])
    scale = 1.0
    for _ in range(6):
        inp = InputParameter(6)
        inp.current_position = np.concatenate([line.c0, np.zeros(3)]).tolist()
        inp.target_position = (np.concatenate([line.c0, np.zeros(3)]) + target - start).tolist()
        lin = [scale * max_velocity, scale * max_acceleration, scale * max_jerk]
        inp.max_velocity = [lin[0]] * 3 + [lin[0] / rho] * 3
        inp.max_acceleration = [lin[1]] * 3 + [lin[1] / rho] * 3
        inp.max_jerk = [lin[2]] * 3 + [lin[2] / rho] * 3
        inp.synchronization = Synchronization.Phase
        traj = Trajectory(6)
        result = Ruckig(6).calculate(inp, traj)
        if result not in (Result.Working, Result.Finished):
            raise KinematicsError(f"ruckig could not plan the pose path: {result}")
        path = RuckigPosePath(T0, T1, pivot, traj)
        if path.duration == 0.0:
            return path
        dt = 1e-3
        t = np.arange(0.0, path.duration + dt, dt)
        R, p, _ = path.sample(t)
        L = np.linalg.norm(leg_vectors_along(geometry, R, p), axis=2)
        v = np.abs(np.diff(L, axis=0)) / dt
        peak = float(v.max())
        if peak <= max_velocity * 1.001:
            return path
        scale *= 0.95 * max_velocity / peak
    raise KinematicsError("ruckig pose path: leg velocity limit not met after re-planning")
