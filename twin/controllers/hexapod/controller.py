"""Leg control: platform poses in `base` → slide set-points for the legs' servos.

The servos are MuJoCo `pid` actuators on the slide joints (models/mjcf/hexapod): the
set-point is a position and a velocity feed-forward. The controller computes them by
inverse kinematics with *its* geometry — nominal, or calibrated — and the encoder zero
`L0` of that geometry. On a machine built with anchor and zero errors, the nominal geometry
places the platform wrong by exactly what those errors imply; that is the point.

A path is turned into set-points for all its control cycles at once (`plan`), so a path
that would leave the stroke is refused before the legs move, and the control loop itself
only writes precomputed rows.
"""

from __future__ import annotations

import numpy as np

from twin.kernel.errors import WorkspaceError
from twin.kernel.hexapod_geometry import HexapodGeometry, leg_rates_along, leg_vectors_along


class LegController:
    """Writes leg set-points into `data.ctrl` for the hexapod attached with `prefix`."""

    def __init__(self, model, data, geometry: HexapodGeometry, *, prefix: str = "hexapod/"):
        self.data = data
        self.use(geometry)
        adr = np.array([model.actuator_ctrladr[model.actuator(f"{prefix}leg{k}").id] for k in range(1, 7)])
        self._pos = adr        # pid ctrl[0]: position target
        self._vel = adr + 1    # pid ctrl[1]: velocity target (feed-forward)
        # one control cycle's 12 values interleaved as the pid actuators lay them out: one
        # slice assignment per cycle (the legs' actuators are consecutive), else an index
        both = np.empty(12, dtype=int)
        both[0::2], both[1::2] = self._pos, self._vel
        first = int(both[0])
        self._cycle = slice(first, first + 12) if np.array_equal(both, np.arange(first, first + 12)) else both

    def use(self, geometry: HexapodGeometry) -> None:
        """Plan with `geometry` from now on (a calibration's result): its anchors, its encoder
        zero and its stroke."""
        self.geometry = geometry
        self.L0 = geometry.encoder_zero
        self.half_stroke = geometry.stroke / 2.0

    def plan(self, R: np.ndarray, p: np.ndarray, twist: np.ndarray | None = None
             ) -> tuple[np.ndarray, np.ndarray]:
        """Set-points (N, 6) [m] and leg-rate feed-forward (N, 6) [m/s] for N platform
        poses (rotations (N, 3, 3), positions (N, 3)) and twists (N, 6); raises
        `WorkspaceError` if any sample needs more than the stroke."""
        v = leg_vectors_along(self.geometry, R, p)
        q = np.linalg.norm(v, axis=2) - self.L0
        over = np.argwhere(np.abs(q) > self.half_stroke)
        if over.size:
            i, k = over[0]
            raise WorkspaceError(f"leg {k + 1} would need {q[i, k] * 1e3:+.2f} mm, stroke is "
                                 f"±{self.half_stroke * 1e3:.1f} mm")
        qd = np.zeros_like(q) if twist is None else leg_rates_along(self.geometry, R, v, twist)
        return q, qd

    @staticmethod
    def cycles(q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """(N, 12) rows for `write_cycle` from `plan`'s set-points and feed-forward."""
        rows = np.empty((len(q), 12))
        rows[:, 0::2], rows[:, 1::2] = q, qd
        return rows

    def write_cycle(self, row: np.ndarray) -> None:
        """Send one control cycle as a row of `cycles` (the control loop's one write)."""
        self.data.ctrl[self._cycle] = row

    def write(self, q: np.ndarray, qd: np.ndarray) -> None:
        """Send one control cycle's set-points (6,) and feed-forward (6,)."""
        self.write_cycle(self.cycles(q[None], qd[None])[0])

    def setpoints(self) -> np.ndarray:
        """The position set-points (6,) last written."""
        return self.data.ctrl[self._pos]

    def hold(self, T_base_platform: np.ndarray) -> np.ndarray:
        """Command a standstill at `T_base_platform`; returns the set-points."""
        q, qd = self.plan(T_base_platform[None, :3, :3], T_base_platform[None, :3, 3])
        self.write(q[0], qd[0])
        return q[0]
