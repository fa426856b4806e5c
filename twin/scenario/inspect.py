"""The inspection scenario (`job = "inspect"`): the aileron and its deviation field, the
AGV, the gantry and the measurement plan (gantry paper, SPEC §5)."""

from __future__ import annotations

import dataclasses

from twin.kernel.errors import ScenarioError
from twin.scenario.common import ScenarioBase
from twin.scenario.schema import Section
from twin.scenario.schema import field as _f


@dataclasses.dataclass(frozen=True)
class AileronConfig(Section):
    """The inspected product (gantry paper: an inboard aileron on a tooling fixture)."""

    position_m: tuple[float, ...] = _f(length=3, lo=-100.0, hi=100.0,
                                       doc="root leading-edge corner of the product frame in world")
    span_m: float = _f(lo=0.1, hi=10.0)
    root_chord_m: float = _f(lo=0.05, hi=5.0)
    tip_chord_m: float = _f(lo=0.05, hi=5.0)
    camber_height_m: float = _f(lo=0.0, hi=1.0, doc="height of the surface's crown above its edges at the root")
    fixture_height_m: float = _f(lo=0.05, hi=3.0, doc="fixture top (the surface's edges) above the floor")
    surface_grid_mm: float = _f(lo=0.2, hi=20.0, doc="height-field spacing of the true surface")
    cad_grid_mm: float = _f(lo=1.0, hi=100.0, doc="triangle spacing of the nominal CAD mesh")


@dataclasses.dataclass(frozen=True)
class DeviationConfig(Section):
    """The true surface = nominal + a smooth deviation field along the normal + local defects."""

    amplitude_mm: float = _f(lo=0.0, hi=50.0, doc="1σ of the smooth deviation field")
    wavelength_m: float = _f(lo=0.01, hi=10.0, lo_open=True, doc="typical wavelength of the smooth field")
    defects: tuple[tuple[float, ...], ...] = _f(default=(), doc="[[x_m, y_m, amplitude_mm, radius_mm], …] in the product frame")
    band_shares: tuple[float, ...] = _f(default=(), doc="if given (5 shares of |u| in the 0.2 mm bands of Table 2), the smooth field is quantile-mapped onto them")
    max_mm: float = _f(lo=0.0, hi=50.0, default=2.5, doc="largest |u| of the last band when band_shares is given")


@dataclasses.dataclass(frozen=True)
class InspectAgvConfig(Section):
    speed_mm_s: float = _f(lo=1.0, hi=5000.0)
    feedback_period_s: float = _f(lo=0.01, hi=10.0, doc="tracker fixes of the parked SMR while driving")
    stopping_error_mm: float = _f(lo=0.0, hi=100.0, doc="1σ of where the AGV stops, per axis")
    stopping_error_deg: float = _f(lo=0.0, hi=10.0, doc="1σ of its heading when stopped")
    start_m: tuple[float, ...] = _f(length=3, lo=-100.0, hi=100.0, doc="start x, y [m] and yaw [deg]")


@dataclasses.dataclass(frozen=True)
class GantryConfig(Section):
    fast_speed_mm_s: float = _f(lo=1.0, hi=5000.0)
    fast_acceleration_mm_s2: float = _f(lo=1.0, hi=1e5)
    feed_speed_mm_s: float = _f(lo=0.01, hi=500.0, doc="work feed along the normal until contact")
    stand_off_mm: float = _f(lo=0.1, hi=100.0, doc="u0: stand-off point above the offset target")
    feed_stroke_mm: float = _f(lo=0.1, hi=200.0, doc="work feed without contact before the point is a fault")
    loop_tolerance_um: float = _f(lo=0.1, hi=1000.0, doc="closed tracker loop: accepted SMR position error")
    loop_iterations: int = _f(lo=1, hi=20)
    encoder_resolution_um: float = _f(lo=0.001, hi=100.0)
    smr_radius_mm: float = _f(lo=1.0, hi=100.0)
    reference_points: int = _f(lo=4, hi=50, doc="gantry positions measured per station for Bursa–Wolf")


@dataclasses.dataclass(frozen=True)
class PlanConfig(Section):
    feature_lines: int = _f(lo=1, hi=200, doc="chordwise section curves along the span")
    points_per_line: int = _f(lo=2, hi=500)
    edge_margin_mm: float = _f(lo=0.0, hi=500.0, doc="points stay this far inside the product's edges")
    tour_method: str = _f(choices=("ga-aco+ls", "ga-aco", "nn+ls", "nn"))
    noise_threshold_mm: float = _f(lo=0.0, hi=100.0, lo_open=True, doc="δ: |u| above this marks a noise point")
    retries: int = _f(lo=0, hi=20, doc="re-tries of a point whose tracker beam is broken")
    registration: str = _f(choices=("measured", "design"),
                           doc="the product's pose in the tracker frame: registered from its tooling points "
                               "(SPEC §5.5), or taken as designed")


@dataclasses.dataclass(frozen=True)
class InspectionAsBuiltConfig(Section):
    """How far the inspection cell as built is from its design, 1σ values drawn per run
    (models/mjcf/aileron/README.md says where each comes from); 0 switches a source off."""

    product_position_mm: float = _f(lo=0.0, hi=100.0,
                                    doc="the product on its fixture against its design pose in the tracker frame")
    product_angle_deg: float = _f(lo=0.0, hi=5.0)
    tooling_point_um: float = _f(lo=0.0, hi=1000.0, doc="each tooling reference nest against its CAD point")
    gantry_squareness_deg: float = _f(lo=0.0, hi=1.0, doc="each pair of gantry axes off square")
    gantry_scale_ppm: float = _f(lo=0.0, hi=1e4, doc="each gantry axis's encoder scale")


@dataclasses.dataclass(frozen=True)
class DentsConfig(Section):
    """Dents drawn into the as-built skin (issue 45's POD): `count` of them a run, each at a place
    drawn uniformly over the skin (the run's "dents" stream), its footprint radius log-uniform in
    `radius_mm`, all `depth_mm` deep (into the skin). Apart from the smooth field and from
    `deviation.defects`; none by default. The truth knows them; nothing the cell does reads them."""

    count: int = _f(lo=0, hi=50, default=0, doc="dents a run (0: none)")
    depth_mm: float = _f(lo=0.0, hi=10.0, lo_open=True, default=0.5, doc="each dent's depth along the inward normal")
    radius_mm: tuple[float, ...] = _f(length=2, lo=0.5, hi=500.0, default=(5.0, 80.0),
                                      doc="[lo, hi] of the footprint radius, drawn log-uniform")
    shape: str = _f(choices=("gaussian", "cap"), default="gaussian",
                    doc="gaussian: depth·exp(−2ρ²/r²) (the footprint radius r is 2σ); cap: a paraboloid, "
                        "depth·(1 − ρ²/r²) inside r")
    edge_margin_mm: float = _f(lo=0.0, hi=500.0, default=20.0, doc="dent centres stay this far inside the edges")


@dataclasses.dataclass(frozen=True, kw_only=True)
class InspectionScenario(ScenarioBase):
    """An inspection scenario (job = "inspect"), parsed."""

    job: str = _f(choices=("inspect",))
    part: AileronConfig = _f()
    deviation: DeviationConfig = _f()
    agv: InspectAgvConfig = _f()
    gantry: GantryConfig = _f()
    plan: PlanConfig = _f()
    as_built: InspectionAsBuiltConfig = _f()
    dents: DentsConfig = _f(default=DentsConfig())


def check(s: InspectionScenario) -> None:
    src = s.path
    for i, d in enumerate(s.deviation.defects):
        if len(d) != 4:
            raise ScenarioError(f"{src}: deviation.defects[{i}] must be [x_m, y_m, amplitude_mm, radius_mm]")
    if s.deviation.band_shares and (len(s.deviation.band_shares) != 5
                                    or abs(sum(s.deviation.band_shares) - 1.0) > 1e-3):
        raise ScenarioError(f"{src}: deviation.band_shares must be 5 shares summing to 1")
    if s.dents.radius_mm[0] > s.dents.radius_mm[1]:
        raise ScenarioError(f"{src}: dents.radius_mm must be [lo, hi] with lo ≤ hi")
    if 2 * s.dents.edge_margin_mm * 1e-3 >= s.part.tip_chord_m:
        raise ScenarioError(f"{src}: dents.edge_margin_mm leaves no room for a dent on the {s.part.tip_chord_m * 1e3:g} mm tip chord")
    if s.part.tip_chord_m > s.part.root_chord_m:
        raise ScenarioError(f"{src}: part.tip_chord_m must not exceed part.root_chord_m (a tapered part)")


