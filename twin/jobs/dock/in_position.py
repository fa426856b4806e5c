"""Holds that end in position (issue 26): what the cell's own signals say, not a fixed time.

A motion controller reports an axis in position once its feedback has stayed inside a window
for a dwell time, and raises a fault when that takes longer than a timeout (PI's on-target,
Aerotech's InPositionDistance / InPositionTime / timeout, Beckhoff's exact-stop window and
maximum settling time). Three watches, each on signals the cell has:

- `Legs`: every leg's encoder within its window of the set-point the controller holds;
- `Plungers`: the lug at rest on its plungers (released, in the local stage): each plunger's
  mean over a 10 ms cycle (10 reads at 1 kHz) within its window of its mean 50 ms before;
- `Igps`: the parked AGV at rest as the iGPS sees the part: each receiver–transmitter angle's
  mean over 10 sweeps within k σ of its difference from the 10 before (the systematic field
  cancels in the difference, the white noise does not).

A watch is polled once per 10 ms control cycle and answers whether it is inside its window;
`DockingRun.settle` counts the dwell and the timeout. Nothing reads the truth. The watches'
readings draw their noise from a stream of their own, so that a measurement taken after a
hold draws what it drew with a fixed one (common random numbers against the fixed holds).
"""

from __future__ import annotations

import collections

import numpy as np

from twin.instruments.igps import SWEEP_PERIOD
from twin.instruments.suite import RECEIVERS

#: The control cycle a watch is polled at [s].
CYCLE = 0.01
#: Plunger reads per cycle (1 kHz), and cycles between the two means compared (50 ms).
PLUNGER_READS, PLUNGER_LAG = 10, 5
#: iGPS sweeps per mean (40 Hz: 0.25 s).
IGPS_SWEEPS = 10


class Legs:
    """Every leg's encoder within the window of its set-point."""

    def __init__(self, run):
        self.run, self.window = run, run.design.in_position.legs_window_um * 1e-6
        self.dwell = run.design.in_position.legs_dwell_s

    def inside(self) -> bool:
        travel = self.run.ins.leg_encoders.values()
        return bool(np.all(np.abs(travel - self.run.ctl.setpoints()) <= self.window))


class Plungers:
    """The lug at rest on its released plungers."""

    def __init__(self, run):
        c = run.design.in_position
        self.run, self.window, self.dwell = run, c.plungers_window_um * 1e-6, c.plungers_dwell_s
        self.means: collections.deque = collections.deque(maxlen=PLUNGER_LAG + 1)

    def inside(self) -> bool:
        run, reads = self.run, []
        for i in range(PLUNGER_READS):   # 10 reads 1 ms apart: the cycle's last 10 steps
            values = run.ins.plungers.values(noise_rng=run.watch_rng)
            if np.isnan(values).any():
                self.means.clear()   # a tip still lifting off its face: not at rest
                return False
            reads.append(values)
            if i < PLUNGER_READS - 1:
                run.cell.step()
        self.means.append(np.mean(reads, axis=0))
        return len(self.means) > PLUNGER_LAG and bool(np.all(np.abs(self.means[-1] - self.means[0]) <= self.window))

    #: the watch steps the physics itself while it reads (the cycle's other steps)
    steps_inside = PLUNGER_READS - 1


class Igps:
    """The parked AGV at rest, as far as the iGPS can tell from the part's receivers."""

    def __init__(self, run):
        c = run.design.in_position
        self.run, self.k, self.dwell = run, c.igps_window_sigma, c.igps_dwell_s
        self.sigma = run.design.igps.angle_noise_rad
        self.sweeps: collections.deque = collections.deque(maxlen=2 * IGPS_SWEEPS)
        self.period, self.verdict = 0.0, False

    def inside(self) -> bool:
        # one sweep per 25 ms: the watch is polled every 10 ms and sweeps when one is due
        self.period += CYCLE
        if self.period + 1e-9 < SWEEP_PERIOD:
            return self.verdict
        self.period = 0.0
        run = self.run
        sweep = {(r.instrument, r.target): r.measured for r in run.ins.igps.measure(
            list(RECEIVERS), noise_rng=run.watch_rng) if r.valid}
        self.sweeps.append(sweep)
        self.verdict = self._at_rest()
        return self.verdict

    def _at_rest(self) -> bool:
        if len(self.sweeps) < 2 * IGPS_SWEEPS:
            return False
        old, new = list(self.sweeps)[:IGPS_SWEEPS], list(self.sweeps)[IGPS_SWEEPS:]
        keys = sorted(set.intersection(*(set(s) for s in self.sweeps)))
        if len(keys) < 3:
            return False
        a = np.array([[s[k] for k in keys] for s in old]).mean(axis=0)
        b = np.array([[s[k] for k in keys] for s in new]).mean(axis=0)
        d = (b - a + np.pi) % (2.0 * np.pi) - np.pi
        return bool(np.all(np.abs(d) <= self.k * self.sigma * np.sqrt(2.0 / IGPS_SWEEPS)))
