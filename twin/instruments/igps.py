"""iGPS transmitters (SPEC §3, docking paper §1).

Each transmitter measures, for every receiver it sees, the azimuth A and elevation E of
the receiver in its own frame (x = azimuth zero, z up): u = (cos E cos A, cos E sin A,
sin E). A receiver is seen when it is inside the transmitter's range and fan-beam
elevation field and the beam path is clear of the real geometry (`sight.clear`); otherwise
the reading is a fault, not a number. The estimation code gets the angles and the
transmitters' *calibrated* poses.

Errors of a reading, per angle:
- white noise, 1σ `angle_noise_arcsec`, new every sweep (the "igps" stream): it averages;
- a systematic field `field_arcsec`, fixed per transmitter for the run (the "igps_field"
  stream): a smooth function of the beam direction (A, E) — azimuth harmonics of orders 1–3
  (rotor and fan-beam errors repeat with the rotation) and a term linear in elevation
  (fan-beam tilt) — whose RMS over directions is `field_arcsec`. Receivers close together
  share most of it, and no number of sweeps averages it away (the NPL study's static
  figure);
- the calibration residual of the transmitter's pose (`calibrated_pose`), and the network's
  thermal growth since its calibration (`thermal_shift`).
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from twin.kernel import igps_field
from twin.instruments import sight
from twin.instruments.calibration import calibrated_pose
from twin.instruments.reading import Reading, invalid
from twin.kernel.transforms import ARCSEC, T_from_mujoco, inv_T, transform_points

QUANTITIES = ("azimuth_rad", "elevation_rad")
#: The transmitters sweep at 40 Hz: consecutive sweeps are this far apart [s].
SWEEP_PERIOD = 0.025




@dataclasses.dataclass
class Transmitter:
    name: str
    body: int
    T_world_true: np.ndarray
    T_world_calibrated: np.ndarray
    #: (2, igps_field.SIZE) field coefficients [rad] for azimuth and elevation (`twin.kernel.igps_field`)
    field: np.ndarray

    def systematic(self, az: np.ndarray, el: np.ndarray, el_max: float) -> np.ndarray:
        """(n, 2) systematic error of azimuth and elevation at beam directions (az, el)."""
        return igps_field.basis(az, el, el_max) @ self.field.T


class IgpsNetwork:
    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, config, rng: np.random.Generator,
                 receivers: dict[str, int], field_rng: np.random.Generator | None = None,
                 thermal_shift: dict[str, np.ndarray] | None = None, noise_rng: np.random.Generator | None = None):
        """`receivers`: receiver name → site id. Calibration errors and the systematic field
        are drawn here, once. `thermal_shift`: transmitter name → how far [m] its rotor has
        moved since the network was calibrated (the calibration knows the old place).
        `noise_rng`: the sweeps' noise from it, the calibration still `rng`'s (a type-1 study)."""
        self.model, self.data, self.config = model, data, config
        calib_rng, self._noise = rng.spawn(2)
        if noise_rng is not None:
            self._noise = noise_rng
        self.receivers = dict(receivers)
        self.sigma = config.angle_noise_arcsec * ARCSEC
        field_sigma = igps_field.coefficient_sigma(config.field_arcsec * ARCSEC)
        if field_rng is None and field_sigma:
            raise ValueError("an iGPS network with a systematic field needs its own stream (Streams.igps_field)")
        shifts = thermal_shift or {}
        self.transmitters = []
        k = 1
        while True:
            name = f"igps{k}"
            try:
                body = model.body(f"{name}/transmitter").id
            except KeyError:
                break
            T = T_from_mujoco(data.xpos[body], data.xmat[body])  # transmitters stand still
            T_at_calibration = T.copy()
            T_at_calibration[:3, 3] -= shifts.get(name, 0.0)
            T_cal = calibrated_pose(T_at_calibration, calib_rng, config.calibration_position_error_mm * 1e-3,
                                    config.calibration_angle_error_arcsec * ARCSEC)
            # drawn for every transmitter even when off, so the stream stays aligned
            shape = (2, igps_field.SIZE)
            field = field_rng.normal(0.0, 1.0, shape) * field_sigma if field_rng is not None else np.zeros(shape)
            self.transmitters.append(Transmitter(name, body, T, T_cal, field))
            k += 1

    def calibrated_poses(self) -> dict[str, np.ndarray]:
        """What the estimation code may know about the network."""
        return {t.name: t.T_world_calibrated.copy() for t in self.transmitters}

    def measure(self, receivers: list[str] | None = None, noise_rng: np.random.Generator | None = None) -> list[Reading]:
        """One sweep: a reading per transmitter and receiver (valid or a fault). `noise_rng`:
        the white noise from it instead (a watch's sweeps)."""
        m, d = self.model, self.data
        names = list(self.receivers) if receivers is None else receivers
        sites = np.array([self.receivers[n] for n in names])
        P = d.site_xpos[sites].copy()
        r_lo, r_hi = self.config.range_m
        el_max = np.radians(self.config.elevation_limit_deg)
        out = []
        for tx in self.transmitters:
            origin = tx.T_world_true[:3, 3]
            local = transform_points(inv_T(tx.T_world_true), P)
            dist = np.linalg.norm(local, axis=1)
            az = np.arctan2(local[:, 1], local[:, 0])
            el = np.arctan2(local[:, 2], np.hypot(local[:, 0], local[:, 1]))
            seen = sight.clear(m, d, origin, P, exclude_body=tx.body)
            systematic = tx.systematic(az, el, el_max) if self.config.field_arcsec else 0.0
            noise = systematic + (noise_rng or self._noise).normal(0.0, self.sigma, (len(names), 2))  # drawn for every
            for i, name in enumerate(names):                               # pair: streams stay aligned
                true = np.array([az[i], el[i]])
                fault = None
                if not r_lo <= dist[i] <= r_hi:
                    fault = f"out of range ({dist[i]:.2f} m, valid {r_lo:g}–{r_hi:g} m)"
                elif abs(el[i]) > el_max:
                    fault = f"outside the fan beams' elevation field ({np.degrees(el[i]):.1f}°)"
                elif not seen[i]:
                    fault = "not in line of sight"
                if fault:
                    out.append(invalid(d.time, tx.name, name, QUANTITIES, true, fault))
                else:
                    out.append(Reading(d.time, tx.name, name, QUANTITIES, true + noise[i], true, True))
        return out
