"""Laser tracker (AT901 class, SPEC §3) measuring the centre of an SMR.

Spherical measurement in the tracker head's frame: range ρ, azimuth θ, elevation φ. Noise
from the MPE read with coverage factor k (σ = MPE / k): radial σ_ρ = (a_r + b_r ρ)/k,
transverse σ_t = (a_t + b_t ρ)/k applied as angle noise σ_φ = σ_t/ρ and σ_θ = σ_t/(ρ cos φ)
so that the beam's lateral error has σ_t in both directions. A reading needs line of sight
from the head to the SMR (`sight.clear`), the range limit, and a still SMR: a real tracker
averages over its measuring time, and a moving target is refused, not smeared.

Each valid reading's noise is keyed by what is read and how many valid readings of it came
before (`_noise_of`), not by how many times the tracker was asked: a "target moving" refusal
draws nothing, so a solver release that settles an SMR one poll later (MuJoCo 4.1 → 4.2,
issue 40) moves no later reading's noise.
"""

from __future__ import annotations

import zlib

import mujoco
import numpy as np

from twin.instruments import sight
from twin.instruments.reading import Reading, invalid
from twin.kernel.transforms import T_from_mujoco, inv_T, transform_points

QUANTITIES = ("range_m", "azimuth_rad", "elevation_rad")


def spherical(p: np.ndarray) -> np.ndarray:
    """(ρ, θ, φ) of a point in the head frame."""
    rho = float(np.linalg.norm(p))
    return np.array([rho, np.arctan2(p[1], p[0]), np.arcsin(p[2] / rho)])


def cartesian(rtp: np.ndarray) -> np.ndarray:
    rho, th, ph = rtp
    return rho * np.array([np.cos(ph) * np.cos(th), np.cos(ph) * np.sin(th), np.sin(ph)])


def mpe_sigmas(config, rho):
    """The tracker's standard uncertainties at range `rho` [m] (radial along the beam, transverse
    across it) from its stated MPE (A + B·ρ, at coverage k): the noise it reads with, and what a
    procedure may state of it."""
    k = config.mpe_coverage_k
    return ((config.radial_mpe_um + config.radial_mpe_um_per_m * rho) * 1e-6 / k,
            (config.transverse_mpe_um + config.transverse_mpe_um_per_m * rho) * 1e-6 / k)


class LaserTracker:
    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, config, rng: np.random.Generator,
                 head_site: str = "tracker_head", body: str = "tracker"):
        self.model, self.data, self.config = model, data, config
        self._seed = rng.bit_generator.seed_seq   # the tracker's stream: each reading's noise is spawned from it
        self._valid: dict[str, int] = {}           # valid readings so far, per name
        self.site = model.site(head_site).id
        self.body = model.body(body).id
        mujoco.mj_kinematics(model, data)
        # The head frame: at the gimbal centre, axes of the tracker body (levelled on its tripod).
        self.T_world_head = T_from_mujoco(data.site_xpos[self.site], data.site_xmat[self.site])

    def sigmas(self, rho: float, elevation: float) -> np.ndarray:
        s_r, s_t = mpe_sigmas(self.config, rho)
        return np.array([s_r, s_t / (rho * np.cos(elevation)), s_t / rho])

    def measure(self, smr_body: int, smr_radius: float, name: str = "smr", *,
                require_still: bool = True) -> Reading:
        """One reading of the centre of the SMR body `smr_body` (sphere of `smr_radius`).
        `require_still=False` is the tracker's tracking mode (it follows a moving SMR, as for
        navigation feedback); the default is the averaging mode of a precise point reading."""
        m, d = self.model, self.data
        vel = np.zeros(6)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, smr_body, vel, 0)
        return self._read(d.xpos[smr_body].copy(), float(np.linalg.norm(vel[3:])), smr_radius, name, require_still)

    def measure_point(self, centre: np.ndarray, smr_radius: float, name: str) -> Reading:
        """One reading of an SMR resting still in a fixed nest whose centre is `centre`
        (world): a tooling reference point."""
        return self._read(np.asarray(centre, float).copy(), 0.0, smr_radius, name, True)

    def _read(self, centre: np.ndarray, speed: float, smr_radius: float, name: str, require_still: bool) -> Reading:
        m, d = self.model, self.data
        local = transform_points(inv_T(self.T_world_head), centre[None])[0]
        true = spherical(local)
        if true[0] > self.config.max_range_m:
            return invalid(d.time, "tracker", name, QUANTITIES, true,
                           f"out of range ({true[0]:.2f} m > {self.config.max_range_m:g} m)")
        # the beam ends on the SMR's surface: obstacles nearer than that break it
        if not sight.clear(m, d, self.T_world_head[:3, 3], centre[None], exclude_body=self.body,
                           tolerance=smr_radius + 1e-3)[0]:
            return invalid(d.time, "tracker", name, QUANTITIES, true, "beam broken: not in line of sight")
        if require_still and speed > self.config.still_speed_um_s * 1e-6:
            return invalid(d.time, "tracker", name, QUANTITIES, true,
                           f"target moving ({speed * 1e6:.1f} µm/s > {self.config.still_speed_um_s:g} µm/s)")
        return Reading(d.time, "tracker", name, QUANTITIES, true + self._noise_of(name) * self.sigmas(true[0], true[2]),
                       true, True)

    def _noise_of(self, name: str) -> np.ndarray:
        """The standard normal noise of `name`'s next valid reading: its own stream, spawned from
        the tracker's by (the name, the count of its valid readings before), so that one more or
        one fewer reading of anything else leaves it as it is."""
        n = self._valid.get(name, 0)
        self._valid[name] = n + 1
        key = (*self._seed.spawn_key, zlib.crc32(name.encode()), n)
        return np.random.default_rng(np.random.SeedSequence(self._seed.entropy, spawn_key=key)).standard_normal(3)

    def to_world(self, rtp: np.ndarray) -> np.ndarray:
        """A measured (ρ, θ, φ) as a point in world (the head pose is the tracker's calibration)."""
        return transform_points(self.T_world_head, cartesian(rtp)[None])[0]
