"""All instruments of the docking cell, built from a `Cell` and its seeded streams."""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.instruments.cameras import Camera
from twin.instruments.encoders import Encoders
from twin.instruments.igps import IgpsNetwork
from twin.instruments.plungers import PlungerSet
from twin.instruments.tracker import LaserTracker

#: Camera names in the composed cell, in the (fixed) order their streams are spawned.
CAMERAS = tuple(f"fixture/fork{k}_{kind}" for kind in ("measure", "monitor") for k in (1, 2, 3))


@dataclasses.dataclass
class DockingInstruments:
    igps: IgpsNetwork
    tracker: LaserTracker
    plungers: PlungerSet
    cameras: dict[str, Camera]
    leg_encoders: Encoders

    def close(self) -> None:
        next(iter(self.cameras.values())).close()  # the pool is shared


def build_instruments(cell, receivers: tuple[str, ...] | None = None) -> DockingInstruments:
    """The cell's instruments; calibration errors are drawn here, once per run."""
    s, m, d = cell.scenario, cell.model, cell.data
    names = receivers or tuple(f"P_A{i}" for i in range(1, 7))
    igps = IgpsNetwork(m, d, s.igps, cell.rng["igps"], {n: m.site(f"part/{n}").id for n in names})
    tracker = LaserTracker(m, d, s.tracker, cell.rng["tracker"])
    plungers = PlungerSet(m, d, s, cell.rng["plungers"])
    cam_rngs = cell.rng["cameras"].spawn(len(CAMERAS))
    renderers: dict = {}  # one renderer per resolution, shared
    cameras = {}
    for name, rng in zip(CAMERAS, cam_rngs):
        cameras[name] = Camera(m, d, name, downscale=s.camera.downscale, pixel_noise=s.camera.pixel_noise,
                               rng=rng, position_sigma=s.camera.calibration_position_error_mm * 1e-3,
                               angle_sigma=np.radians(s.camera.calibration_angle_error_deg),
                               mono=name.endswith("_measure"), renderers=renderers)
    legs = Encoders(m, d, [f"hexapod/leg{k}_encoder" for k in range(1, 7)],
                    s.hexapod.encoder_resolution_um * 1e-6)
    return DockingInstruments(igps, tracker, plungers, cameras, legs)
