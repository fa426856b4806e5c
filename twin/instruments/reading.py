"""The record every instrument returns."""

from __future__ import annotations

import dataclasses

import numpy as np


@dataclasses.dataclass(frozen=True)
class Reading:
    time: float               # simulation time the reading was taken [s]
    instrument: str           # e.g. "igps3", "tracker", "fork1_plunger2", "leg4_encoder"
    target: str               # what was measured, e.g. "P_A1", "smr", "lug1_face"
    quantities: tuple[str, ...]  # names and units of the components, e.g. ("azimuth_rad", …)
    measured: np.ndarray      # NaN where the reading is invalid: never a made-up number
    true: np.ndarray          # the same quantities from the simulation's ground truth
    valid: bool
    fault: str | None = None  # why not valid: "not in line of sight", "out of stroke", …

    def as_dict(self) -> dict:
        return {"time_s": self.time, "instrument": self.instrument, "target": self.target,
                "quantities": list(self.quantities),
                "measured": [None if not np.isfinite(v) else float(v) for v in np.atleast_1d(self.measured)],
                "true": [float(v) for v in np.atleast_1d(self.true)],
                "valid": self.valid, "fault": self.fault}


def invalid(time: float, instrument: str, target: str, quantities: tuple[str, ...],
            true: np.ndarray, fault: str) -> Reading:
    return Reading(time, instrument, target, quantities, np.full(len(quantities), np.nan),
                   np.asarray(true, float), False, fault)


@dataclasses.dataclass
class ReadingLog:
    """All readings of a run, with the run's seed (which goes into every output)."""

    seed: int
    readings: list[Reading] = dataclasses.field(default_factory=list)

    def extend(self, readings) -> None:
        self.readings.extend(readings)

    def as_dict(self) -> dict:
        return {"seed": self.seed, "readings": [r.as_dict() for r in self.readings]}
