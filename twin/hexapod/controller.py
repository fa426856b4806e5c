"""Leg control: a platform pose in `base` → six slide set-points for the legs' servos.

The servos are MuJoCo `pid` actuators on the slide joints (models/mjcf/hexapod): the
set-point is a position and a velocity feed-forward. The controller computes them by
inverse kinematics with *its* geometry — nominal, or calibrated — and the encoder zero
`L0` of that geometry. On a machine built with anchor and zero errors, the nominal geometry
places the platform wrong by exactly what those errors imply; that is the point.
"""

from __future__ import annotations

import numpy as np

from twin.errors import WorkspaceError
from twin.hexapod.geometry import HexapodGeometry, leg_rates, leg_vectors


class LegController:
    """Writes leg set-points into `data.ctrl` for the hexapod attached with `prefix`."""

    def __init__(self, model, data, geometry: HexapodGeometry, *, prefix: str = "hexapod/"):
        self.data = data
        self.geometry = geometry
        self.L0 = geometry.encoder_zero
        adr = np.array([model.actuator_ctrladr[model.actuator(f"{prefix}leg{k}").id] for k in range(1, 7)])
        self._pos = adr        # pid ctrl[0]: position target
        self._vel = adr + 1    # pid ctrl[1]: velocity target (feed-forward)
        self.half_stroke = geometry.stroke / 2.0

    def set_points(self, T_base_platform: np.ndarray, v: np.ndarray | None = None) -> np.ndarray:
        """(6,) [m] slide set-points for a platform pose; raises if out of stroke."""
        if v is None:
            v = leg_vectors(self.geometry, T_base_platform)
        q = np.sqrt(np.einsum("ij,ij->i", v, v)) - self.L0
        over = np.flatnonzero(np.abs(q) > self.half_stroke)
        if over.size:
            k = over[0]
            raise WorkspaceError(f"leg {k + 1} would need {q[k] * 1e3:+.2f} mm, stroke is "
                                 f"±{self.half_stroke * 1e3:.1f} mm")
        return q

    def command(self, T_base_platform: np.ndarray, twist: np.ndarray | None = None) -> np.ndarray:
        """Send the set-points for `T_base_platform`; with the platform `twist` [v, ω]
        (in `base`) also the legs' velocity feed-forward."""
        v = leg_vectors(self.geometry, T_base_platform)
        q = self.set_points(T_base_platform, v)
        self.data.ctrl[self._pos] = q
        self.data.ctrl[self._vel] = 0.0 if twist is None else leg_rates(self.geometry, T_base_platform, twist, v)
        return q
