"""A bore probe: the instrument that reads a joint's coaxiality itself (issue 44).

A mandrel goes through each fork's ear bores once the lug is in place; it centres itself in them
(an expanding arbor) and carries, at two stations inside the lug's thickness, four radial contact
probes at 0°, 90°, 180° and 270° about the ears' axis. Each probe reads the lug bore's wall
along its ray as a gap from the nominal radius: opposite probes give the lug bore's centre offset
from the mandrel's axis along their line (exactly, for a circular bore: the two rays share the
chord), the two stations its tilt. What it cannot see: the ears' own bores, which locate it.

Its errors: each reading's noise (1σ `noise_um`, quantised to `resolution_um`) and the mandrel's
centring in the ears, a 2-D offset of its axis from theirs drawn anew at every insertion (1σ
`centring_um` per axis; parallel to their axis: a tilt across the ear span is left out). A lug
bore offset beyond the mandrel's radial room (`reach_mm`) stops it going in: no reading. It reads
the lug's bore as built, the circle of the lug's design diameter about the lug body's axis (the
rendered mesh's polygon would put its chords' 18 µm sagitta into a µm reading).
"""

from __future__ import annotations

import mujoco
import numpy as np

from twin.instruments.reading import Reading, invalid
from twin.kernel.transforms import T_from_mujoco, inv_T

#: The probes' directions about the ears' axis (fork frame x–z plane) [rad].
ANGLES = np.radians([0.0, 90.0, 180.0, 270.0])


def ray_to_bore(origin: np.ndarray, direction: np.ndarray, radius: float) -> float:
    """The distance along a ray (lug frame) from a point inside a bore of `radius` about the
    lug's y axis to its wall."""
    o, d = origin[[0, 2]], direction[[0, 2]]
    a, b, c = d @ d, 2.0 * o @ d, o @ o - radius ** 2
    return float((-b + np.sqrt(b * b - 4.0 * a * c)) / (2.0 * a))


class BoreProbe:
    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, config, lug_thickness: float,
                 lug_radius: float, rng: np.random.Generator, forks: int = 3):
        """`config`: the `[bore_probe]` table."""
        self.model, self.data, self.config = model, data, config
        self.radius = lug_radius
        self.stations = np.array([-1.0, 1.0]) * (lug_thickness / 2.0 - config.station_margin_mm * 1e-3)
        self._noise = rng
        self._lugs = [model.body(f"part/lug{k}").id for k in range(1, forks + 1)]
        self._forks = [model.body(f"fixture/fork{k}").id for k in range(1, forks + 1)]
        self.names = [f"fork{k}_bore_probe" for k in range(1, forks + 1)]

    def _pose(self, body: int) -> np.ndarray:
        return T_from_mujoco(self.data.xpos[body], self.data.xmat[body])

    def measure(self) -> list[Reading]:
        """One insertion into every fork: per fork, station and probe a gap reading [m]."""
        c = self.config
        out = []
        for name, lug, fork in zip(self.names, self._lugs, self._forks):
            T_lug_fork = inv_T(self._pose(lug)) @ self._pose(fork)
            centring = self._noise.normal(0.0, c.centring_um * 1e-6, 2)    # drawn for every fork: aligned
            noise = self._noise.normal(0.0, c.noise_um * 1e-6, (len(self.stations), len(ANGLES)))
            for i, y in enumerate(self.stations):
                # the mandrel's point at this station (fork frame: on the ears' axis, off by its
                # centring), in the lug's frame, where the bore is the circle about y
                centre = T_lug_fork[:3, :3] @ np.array([centring[0], y, centring[1]]) + T_lug_fork[:3, 3]
                off = np.hypot(centre[0], centre[2])
                for j, phi in enumerate(ANGLES):
                    target, q = f"lug{name[4]}_bore_y{i}_{int(np.degrees(phi))}", ("gap_m",)
                    u = T_lug_fork[:3, :3] @ np.array([np.cos(phi), 0.0, np.sin(phi)])
                    true_gap = ray_to_bore(centre, u, self.radius) - self.radius
                    if off > c.reach_mm * 1e-3:
                        out.append(invalid(self.data.time, name, target, q, [true_gap],
                                           "the mandrel does not pass the lug bore (offset beyond its reach)"))
                        continue
                    v = true_gap + noise[i, j]
                    if c.resolution_um > 0:
                        v = np.round(v / (c.resolution_um * 1e-6)) * c.resolution_um * 1e-6
                    out.append(Reading(self.data.time, name, target, q, np.array([v]), np.array([true_gap]), True))
        return out
