"""The forks' spring plungers (Keyence GT2-S5 class): physical probes in MuJoCo.

Each plunger is a rod on a slide joint, pushed towards the lug face by a preloaded spring
and pulled back by an air actuator (`fixture/fork<k>_plunger<j>_air`, control 1 = retract).
Its reading is the rod's travel from the retracted stop (the joint position sensor) seen
through the rod bearing's friction — a play operator of width `hysteresis_um`: the reading
lags the travel by up to half the band and follows only once the rod has moved further, so a
face approached by extending reads lower than the same face pushing the rod in (the cell
calls `follow` after every step call, so the operator sees the path between readings; a
retract resets it) — with Gaussian noise, quantised to the resolution. Mount tilts (the
cosine error) are in the MuJoCo model itself. A reading is a fault — NaN, with the reason
— when the tip does not touch a lug (no contact force) or the rod is at either end of its
stroke (nothing to measure against, or pressed solid), never a clipped number.

Where the contact points lie — the tip's front at reading q is, in the fork frame,
``mount + (tip_centre + r_tip + q) ŷ`` — is estimation: `twin.solvers.plane_angles.contact_points`
from the readings and the design geometry only.
"""

from __future__ import annotations

import mujoco
import numpy as np

from twin.instruments.reading import Reading, invalid

QUANTITIES = ("travel_m",)
#: Closer than this to a stroke end, a plunger is out of its measuring range [m].
END_MARGIN = 50e-6
#: Smallest normal force that counts as touching [N].
MIN_FORCE = 0.01


class PlungerSet:
    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, config, geometry: dict, rng: np.random.Generator,
                 forks: int = 3, per_fork: int = 4, prefix: str = "fixture/"):
        """`config`: the `[plungers]` table; `geometry`: `cell.compose.plunger_geometry`'s."""
        self.model, self.data = model, data
        self.config = config
        self.geometry = geometry
        self._noise = rng
        self.names = [f"fork{k}_plunger{j}" for k in range(1, forks + 1) for j in range(1, per_fork + 1)]
        self.sensor_adr = np.array([model.sensor_adr[model.sensor(f"{prefix}{n}_reading").id] for n in self.names])
        self.tip_geoms = np.array([model.geom(f"{prefix}{n}_tip").id for n in self.names])
        # ctrl addresses, not actuator ids: pid actuators before these take 2 controls each
        self.ctrl_adr = np.array([model.actuator_ctrladr[model.actuator(f"{prefix}{n}_air").id]
                                  for n in self.names])
        self.joints = np.array([model.joint(f"{prefix}{n}_slide").id for n in self.names])
        self.bodies = np.array([model.body(f"{prefix}{n}").id for n in self.names])
        self._force = np.zeros(6)
        self._half_band = self.config.hysteresis_um * 1e-6 / 2.0
        self._lagged: np.ndarray | None = None  # the play operator's state, per plunger
        self._tip_index = {int(g): i for i, g in enumerate(self.tip_geoms)}
        self._is_tip = np.zeros(model.ngeom, dtype=bool)
        self._is_tip[self.tip_geoms] = True

    def retract(self, retracted: bool = True) -> None:
        """Air on (retract) or off (the springs push the tips out): an actuator command."""
        self.data.ctrl[self.ctrl_adr] = 1.0 if retracted else 0.0
        # released, every rod approaches its face extending; retracted, there is nothing to lag
        self._lagged = None if retracted else self.data.sensordata[self.sensor_adr] - self._half_band

    def follow(self) -> None:
        """The play operator's step: the reading follows the travel only beyond half the band."""
        if self._lagged is not None:
            x = self.data.sensordata[self.sensor_adr]
            np.clip(self._lagged, x - self._half_band, x + self._half_band, out=self._lagged)

    def contact_forces(self) -> np.ndarray:
        """(n,) normal contact force on each tip [N]."""
        d = self.data
        out = np.zeros(len(self.names))
        if d.ncon == 0:
            return out
        index = self._tip_index
        geoms = d.contact.geom   # (ncon, 2)
        # the contacts that touch a tip, in order (the forces add up as they always did)
        for c in np.flatnonzero(self._is_tip[geoms].any(axis=1)).tolist():
            for g in geoms[c].tolist():
                if g in index:
                    mujoco.mj_contactForce(self.model, d, c, self._force)
                    out[index[g]] += abs(self._force[0])
        return out

    def faults(self) -> list[str | None]:
        """Each plunger's status output (no reading taken): why it cannot measure, or None."""
        travel = self.data.sensordata[self.sensor_adr]
        force = self.contact_forces()
        stroke = self.geometry["stroke"]
        out = []
        for i in range(len(self.names)):
            if travel[i] <= END_MARGIN:
                out.append("out of stroke (retracted or pressed solid)")
            elif travel[i] >= stroke - END_MARGIN:
                out.append("out of stroke (fully extended: nothing to touch)")
            elif force[i] < MIN_FORCE:
                out.append("not touching a lug")
            else:
                out.append(None)
        return out

    def measure(self, noise_rng: np.random.Generator | None = None) -> list[Reading]:
        """Every plunger's reading; `noise_rng`: draw the noise from it instead (a watch's reads,
        so that the measurements' draws do not depend on how long a hold lasted)."""
        d = self.data
        travel, status, values = self._read(noise_rng)
        out = []
        for i, name in enumerate(self.names):
            true = travel[i:i + 1]
            if status[i]:
                out.append(invalid(d.time, name, "lug_face", QUANTITIES, true, status[i]))
            else:
                out.append(Reading(d.time, name, "lug_face", QUANTITIES, values[i:i + 1].copy(), true, True))
        return out

    def values(self, noise_rng: np.random.Generator | None = None) -> np.ndarray:
        """`measure`'s values alone, NaN where a plunger cannot measure: what a watch polling
        at 1 kHz reads, without a `Reading` each."""
        return self._read(noise_rng)[2]

    def _read(self, noise_rng) -> tuple[np.ndarray, list, np.ndarray]:
        """(true travel, each plunger's fault or None, its reading or NaN)."""
        travel = self.data.sensordata[self.sensor_adr].copy()
        status = self.faults()
        noise = (noise_rng or self._noise).normal(0.0, self.config.noise_um * 1e-6, len(self.names))
        if self._lagged is None:
            self._lagged = travel - self._half_band
        self.follow()
        q = self.config.resolution_um * 1e-6
        values = np.round((self._lagged + noise) / q) * q
        values[[bool(f) for f in status]] = np.nan
        return travel, status, values
