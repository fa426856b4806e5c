"""Random streams: one `SeedSequence` per run, one spawned child per consumer.

The consumers are listed once, in a fixed order, so that a run's streams depend only on
its seed; new consumers are appended at the end so that existing streams never change.
There is no global random state anywhere in twin.
"""

from __future__ import annotations

import numpy as np

#: Every consumer of randomness, in spawn order. Append only.
CONSUMERS = (
    "hexapod_geometry",  # as-built anchor errors of the hexapod
    "igps",
    "tracker",
    "plungers",
    "cameras",
    "encoders",
    "agv",
    "check_poses",  # random poses of `twin hexapod-check`
    "surface",      # the inspected product's deviation field
    "tour",         # the measurement tour's GA–ACO
)


def streams(seed: int) -> dict[str, np.random.Generator]:
    """One independent generator per consumer, all spawned from `SeedSequence(seed)`."""
    children = np.random.SeedSequence(seed).spawn(len(CONSUMERS))
    return {name: np.random.default_rng(child) for name, child in zip(CONSUMERS, children)}
