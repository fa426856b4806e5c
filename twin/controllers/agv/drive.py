"""Driving the inspection AGV to a station under laser-tracker feedback (gantry paper §3.2).

The AGV drives along x on its velocity servos. Every feedback period the tracker fixes the
parked SMR (tracking mode, while it moves); the heading is corrected by line interpolation:
the direction of the displacement since the last fix against the intended line (+x through
the goal) gives the lateral velocity that brings the AGV back onto the line. (The chassis
is modelled holonomic — x, y slides and a yaw hinge — and the SMR parks over the yaw axis,
so the yaw servo just holds.) It stops with a stopping error — its odometry between fixes —
so the gantry frame is re-established at every station.
"""

from __future__ import annotations

import numpy as np

from twin.kernel.errors import SolverError

#: Fixes at most per drive before it is given up.
MAX_FIXES = 400
#: The drive ends when the last fix is this close to the goal along x [m].
ARRIVED = 0.5e-3
#: Largest lateral correction speed [m/s].
MAX_LATERAL = 0.02


def drive_to(cell, tracker, fix, step, goal_xy: np.ndarray, agv, smr_radius: float,
             rng: np.random.Generator) -> None:
    """Drive to `goal_xy` (world). `fix()` is a still tracker fix of the SMR, (point, fault);
    `step(n)` advances the world; `agv` is the scenario's `[agv]` table; `rng` draws the
    stopping error."""
    d = cell.data
    v_max = agv.speed
    period = max(1, int(round(agv.feedback_period_s / cell.model.opt.timestep)))
    goal = np.asarray(goal_xy, float) + rng.normal(0.0, agv.stopping_error, 2)
    yaw_error = rng.normal(0.0, agv.stopping_error_rad)
    p0, fault = fix()
    if p0 is None:
        raise SolverError(f"AGV: the tracker cannot see the parked SMR ({fault})")
    cell.park(False)
    # parked at the gantry's home the SMR sits over the AGV's centre: the AGV is steered by it
    est_prev = p0[:2]
    vy = 0.0
    for _ in range(MAX_FIXES):
        remaining = goal[0] - est_prev[0]
        if abs(remaining) < ARRIVED:
            break
        vx = np.sign(remaining) * min(v_max, abs(remaining) / agv.feedback_period_s)
        d.ctrl[cell.drive_ctrl] = [vx, vy, 0.0]
        step(period)
        r = tracker.measure(cell.smr_body, smr_radius, "AGV feedback", require_still=False)
        if not r.valid:
            d.ctrl[cell.drive_ctrl] = [0.0, 0.0, 0.0]
            raise SolverError(f"AGV: tracker feedback lost while driving ({r.fault})")
        est = tracker.to_world(r.measured)[:2]
        moved = est - est_prev
        if abs(moved[0]) > 1e-4:
            # line interpolation: where the present heading leads by the goal's x, against
            # the line y = goal y; steer out that offset over the next few fixes
            slope = moved[1] / moved[0]
            y_at_goal = est[1] + slope * (goal[0] - est[0])
            vy = float(np.clip(vy - (y_at_goal - goal[1]) / (4 * agv.feedback_period_s),
                               -MAX_LATERAL, MAX_LATERAL))
        est_prev = est
    d.ctrl[cell.drive_ctrl] = [0.0, 0.0, yaw_error / 0.2]
    step(200)
    d.ctrl[cell.drive_ctrl] = [0.0, 0.0, 0.0]
    cell.park(True)
    step(int(0.5 / cell.model.opt.timestep))
