"""What every scenario shares: its name, job and seed, and the simulation, site, tracker and
obstacle tables."""

from __future__ import annotations

import dataclasses

from twin.scenario.schema import Section
from twin.scenario.schema import field as _f


@dataclasses.dataclass(frozen=True)
class SimConfig(Section):
    timestep_s: float = _f(lo=1e-5, hi=0.01, doc="physics step")
    settle_s: float = _f(lo=0.0, hi=60.0, doc="time allowed to settle after a move")


@dataclasses.dataclass(frozen=True)
class SiteConfig(Section):
    size_m: tuple[float, ...] = _f(length=2, lo=1.0, hi=200.0, doc="floor extent x, y")


@dataclasses.dataclass(frozen=True)
class TrackerConfig(Section):
    position_m: tuple[float, ...] = _f(length=3, lo=-100.0, hi=100.0)
    # AT901-class MPE (vendor data sheet, ISO 10360-10).
    transverse_mpe_um: float = _f(lo=0.0, hi=1e4, doc="MPE of the angle measurement, constant part")
    transverse_mpe_um_per_m: float = _f(lo=0.0, hi=1e4, doc="MPE of the angle measurement per metre")
    radial_mpe_um: float = _f(lo=0.0, hi=1e4, doc="MPE of the distance (ADM), constant part")
    radial_mpe_um_per_m: float = _f(lo=0.0, hi=1e4, doc="MPE of the distance per metre")
    mpe_coverage_k: float = _f(lo=1.0, hi=3.0, doc="coverage factor of the MPE: σ = MPE / k")
    max_range_m: float = _f(lo=0.1, hi=1000.0)
    still_speed_um_s: float = _f(lo=0.0, hi=1e6, lo_open=True,
                                 doc="SMR speed below which the tracker accepts a reading")


@dataclasses.dataclass(frozen=True)
class ObstacleConfig(Section):
    """A box in the cell (shop-floor clutter, a tool left on a fixture): it blocks lines of
    sight and camera views; it collides with nothing."""

    name: str = _f(doc="a name for messages and recordings")
    position_m: tuple[float, ...] = _f(length=3, lo=-100.0, hi=100.0)
    half_size_m: tuple[float, ...] = _f(length=3, lo=1e-4, hi=50.0)


@dataclasses.dataclass(frozen=True, kw_only=True)
class ScenarioBase(Section):
    """The keys of every scenario file; each job's schema adds its own tables. `path` is
    where the file came from (for messages)."""

    name: str
    job: str = _f(choices=(), doc="which job's schema the file follows")
    seed: int = _f(lo=0, hi=2**63 - 1)
    sim: SimConfig = _f()
    site: SiteConfig = _f()
    tracker: TrackerConfig = _f()
    obstacles: tuple[ObstacleConfig, ...] = _f(default=(), doc="array of tables [[obstacles]]")
    path: str = dataclasses.field(default="<memory>", compare=False)
