"""Position encoders: hexapod legs and gantry axes.

An encoder reports its joint's position quantised to its resolution (the nearest count);
the reading's true value is the exact joint position. Leg encoders read slide travel from
their homing reference; the leg length is that plus the leg's (calibrated) zero length,
which is the hexapod's business, not the encoder's.
"""

from __future__ import annotations

import mujoco
import numpy as np

from twin.instruments.reading import Reading


class Encoders:
    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, sensors: list[str], resolution: float,
                 names: list[str] | None = None, scale_errors: np.ndarray | None = None):
        """`scale_errors` (one per sensor): each reads (1 + ε) × the joint's travel, as an
        uncompensated scale does; none: exact scales."""
        if not resolution > 0:
            raise ValueError("encoder resolution must be positive")
        self.model, self.data, self.resolution = model, data, resolution
        self.names = names or [s.split("/")[-1] for s in sensors]
        self.adr = np.array([model.sensor_adr[model.sensor(s).id] for s in sensors])
        self.scale = None if scale_errors is None or not np.any(scale_errors) else 1.0 + np.asarray(scale_errors)

    def measure(self) -> list[Reading]:
        true = self.data.sensordata[self.adr].copy()
        values = self._counted(true)
        return [Reading(self.data.time, name, name.removesuffix("_encoder"), ("position_m",),
                        values[i:i + 1].copy(), true[i:i + 1], True) for i, name in enumerate(self.names)]

    def values(self) -> np.ndarray:
        """`measure`'s values alone: what a controller polling its encoders reads."""
        return self._counted(self.data.sensordata[self.adr])

    def _counted(self, true: np.ndarray) -> np.ndarray:
        counts = np.round((true if self.scale is None else true * self.scale) / self.resolution)
        return counts * self.resolution
