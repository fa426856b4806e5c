"""The gantry's axes: quintic set-point ramps, all three axes arriving together.

The axes are MuJoCo position servos (models/mjcf/agv_gantry); a move writes one set-point
per physics step along the quintic of `twin.kernel.timelaw`, timed by the longest axis so the
three speeds are apportioned and the axes arrive together.
"""

from __future__ import annotations

import numpy as np

from twin.kernel.timelaw import quintic, quintic_duration

#: Home: mid-stroke in x and y, the z axis at the top.
HOME = np.array([0.5, 0.4, 0.0])
#: Shortest move [s]: one control cycle or two.
MIN_MOVE = 2e-3


class GantryAxes:
    """Set-points of the three axes in `data.ctrl`; `step(n)` advances the world (the job's
    step, which also records)."""

    def __init__(self, cell, step):
        self.cell, self._step = cell, step
        self.cmd = HOME.copy()
        cell.data.ctrl[cell.axis_ctrl] = self.cmd

    def command(self, goal: np.ndarray) -> None:
        """Set the axes' set-points directly (one control cycle of a feed)."""
        self.cell.data.ctrl[self.cell.axis_ctrl] = goal

    def move(self, goal: np.ndarray, speed: float, accel: float) -> None:
        """Quintic set-point ramp to `goal`, all axes arriving together."""
        start = self.cmd.copy()
        dist = float(np.max(np.abs(goal - start)))
        if dist == 0.0:
            return
        T = max(quintic_duration(dist, speed, accel), MIN_MOVE)
        n = int(np.ceil(T / self.cell.model.opt.timestep))
        for i in range(1, n + 1):
            self.cell.data.ctrl[self.cell.axis_ctrl] = start + quintic(i / n) * (goal - start)
            self._step()
        self.cmd = goal.copy()

    def in_reach(self, g: np.ndarray) -> bool:
        lo, hi = self.cell.axis_range[:, 0] + 1e-3, self.cell.axis_range[:, 1] - 1e-3
        return bool(np.all(g >= lo) and np.all(g <= hi))
