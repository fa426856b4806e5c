"""Driving the simulated hexapod: a planned path executed by the legs in physics.

One control cycle per physics step: the path gives the platform pose and twist, the
controller turns them into slide set-points and velocity feed-forward (all cycles of a
path at once), MuJoCo moves the legs, and the legs move the part. Nothing is written into
the state.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.controllers.hexapod.controller import LegController
from twin.controllers.hexapod.motion import quintic_path


@dataclasses.dataclass
class DriveLog:
    """What the legs did: worst constraint residual [m] and simulated time spent [s]."""

    max_joint_residual: float = 0.0
    sim_time: float = 0.0
    #: whether to track the residual, every `monitor_every` steps: the hexapod check reports
    #: it; a docking run does not, and would pay 3 % of its time for it
    joint_residual: bool = True


def move_to(cell, controller: LegController, T_from: np.ndarray, T_to: np.ndarray, *, limits,
            log: DriveLog, monitor_every: int = 10) -> float:
    """Move the platform from pose `T_from` to `T_to` (both in `base`) on the quintic path
    within the legs' `limits` (the `[hexapod]` table's max_velocity, max_acceleration and
    max_jerk); returns the path duration [s]."""
    path = quintic_path(controller.geometry, T_from, T_to, max_velocity=limits.max_velocity,
                        max_acceleration=limits.max_acceleration, max_jerk=limits.max_jerk)
    follow(cell, controller, path, log=log, monitor_every=monitor_every)
    return path.duration


def follow(cell, controller: LegController, path, *, log: DriveLog, monitor_every: int = 10,
           monitor=None) -> str | None:
    """Execute `path` (anything with `.duration` and `.sample(times)`), one control cycle per
    physics step. Every `monitor_every` steps `monitor()` may return a reason to stop: the
    legs then hold where they are commanded (no feed-forward) and the reason is returned."""
    dt = cell.model.opt.timestep
    n = int(np.ceil(path.duration / dt))
    if n == 0:
        return None
    # IK for every control cycle up front: a path leaving the stroke is refused before
    # anything moves, and the loop below only writes rows and steps the physics.
    q, qd = controller.plan(*path.sample(np.arange(1, n + 1) * dt))
    rows = controller.cycles(q, qd)
    for i in range(n):
        controller.write_cycle(rows[i])
        cell.step()
        if (i + 1) % monitor_every == 0:
            if log.joint_residual:
                log.max_joint_residual = max(log.max_joint_residual, cell.leg_joint_residual())
            reason = monitor() if monitor is not None else None
            if reason:
                controller.write(q[i], np.zeros(6))
                log.sim_time += (i + 1) * dt
                return reason
    controller.write(q[-1], np.zeros(6))
    log.sim_time += n * dt
    return None


def settle(cell, seconds: float, *, log: DriveLog, monitor_every: int = 10) -> None:
    """Hold the current set-points for `seconds` of simulated time."""
    n = int(round(seconds / cell.model.opt.timestep))
    for i in range(0, n, monitor_every):
        cell.step(min(monitor_every, n - i))
        if log.joint_residual:
            log.max_joint_residual = max(log.max_joint_residual, cell.leg_joint_residual())
    log.sim_time += n * cell.model.opt.timestep
