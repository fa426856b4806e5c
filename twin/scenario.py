"""Scenario files: TOML → frozen dataclasses, validated strictly.

A scenario is data. Every table of the file maps onto one dataclass below and every key
onto one field; the field's type and `metadata` (unit bounds, lengths, choices) are the
schema. Anything unexpected — an unknown key, a wrong type, a missing key, a number out
of range, a pose the hexapod cannot reach — is a `ScenarioError` whose one-line message
names the file, the key and what is valid. There are no silent defaults for physical
quantities: a field has a default only where the paper or the vendor fixes the number.

Units are SI unless the key says otherwise (`clearance_mm`, `angles_deg`); conversion to
SI happens in the properties and builders that read these objects, never in the file.
"""

from __future__ import annotations

import dataclasses
import tomllib
import typing
from pathlib import Path

from twin.errors import ScenarioError


def _f(*, lo=None, hi=None, lo_open=False, length=None, choices=None, default=dataclasses.MISSING,
       doc=""):
    """A schema field: bounds, fixed length for vectors, or allowed choices."""
    meta = {"lo": lo, "hi": hi, "lo_open": lo_open, "length": length, "choices": choices, "doc": doc}
    if default is dataclasses.MISSING:
        return dataclasses.field(metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


# --------------------------------------------------------------------------- sections


@dataclasses.dataclass(frozen=True)
class SimConfig:
    timestep_s: float = _f(lo=1e-5, hi=0.01, doc="physics step")
    settle_s: float = _f(lo=0.0, hi=60.0, doc="time allowed to settle after a move")


@dataclasses.dataclass(frozen=True)
class SiteConfig:
    size_m: tuple[float, ...] = _f(length=2, lo=1.0, hi=200.0, doc="floor extent x, y")


@dataclasses.dataclass(frozen=True)
class PartConfig:
    mass_kg: float = _f(lo=1.0, hi=50000.0, doc="wing part with its fixture")
    wing_mass_fraction: float = _f(lo=0.05, hi=0.95, doc="share of the mass in the wing box")
    span_m: float = _f(lo=0.5, hi=20.0)
    chord_m: float = _f(lo=0.2, hi=10.0)
    height_m: float = _f(lo=0.2, hi=5.0, doc="platform top to wing top, fixture included")
    wing_thickness_m: float = _f(lo=0.05, hi=2.0)
    lug_thickness_mm: float = _f(lo=2.0, hi=200.0)
    lug_width_mm: float = _f(lo=10.0, hi=500.0)
    lug_reach_mm: float = _f(lo=10.0, hi=1000.0, doc="root face to hole centre")
    hole_diameter_mm: float = _f(lo=2.0, hi=300.0)
    lug_yz_m: tuple[tuple[float, ...], ...] = _f(length=3, doc="(y, z) of the 3 lug hole centres")


@dataclasses.dataclass(frozen=True)
class ForkConfig:
    clearance_mm: float = _f(lo=0.0, hi=20.0, lo_open=True, doc="fork gap minus lug thickness")
    ear_thickness_mm: float = _f(lo=2.0, hi=200.0)
    hole_diameter_mm: float = _f(lo=2.0, hi=300.0)
    stand_off_mm: float = _f(lo=0.0, hi=1000.0, doc="pre-insertion distance along the fork axis")
    plunger_radius_mm: float = _f(lo=1.0, hi=500.0, doc="radius of the 4 plunger tips about the hole")
    camera_distance_mm: float = _f(lo=20.0, hi=2000.0, doc="measurement camera to fork hole")


@dataclasses.dataclass(frozen=True)
class HexapodConfig:
    base_radius_m: float = _f(lo=0.05, hi=10.0)
    platform_radius_m: float = _f(lo=0.05, hi=10.0)
    base_half_angle_deg: float = _f(lo=0.5, hi=59.0, doc="half the angle between a base pair")
    platform_half_angle_deg: float = _f(lo=0.5, hi=59.0)
    home_height_m: float = _f(lo=0.1, hi=10.0)
    stroke_mm: float = _f(lo=1.0, hi=5000.0, lo_open=True, doc="total leg stroke")
    max_joint_angle_deg: float = _f(lo=1.0, hi=89.0)
    platform_mass_kg: float = _f(lo=1.0, hi=10000.0)
    leg_mass_kg: float = _f(lo=0.1, hi=1000.0)
    leg_armature_kg: float = _f(lo=0.0, hi=1e5, doc="reflected inertia of the ball screw")
    leg_force_limit_n: float = _f(lo=1.0, hi=1e7, lo_open=True)
    servo_stiffness_n_per_m: float = _f(lo=1.0, hi=1e12, lo_open=True)
    servo_damping_n_s_per_m: float = _f(lo=0.0, hi=1e10)
    servo_integral_n_per_m_s: float = _f(lo=0.0, hi=1e14)
    anchor_error_mm: float = _f(lo=0.0, hi=10.0, doc="1σ per coordinate of the as-built anchors")
    leg_zero_error_mm: float = _f(lo=0.0, hi=10.0, doc="1σ of each leg's homing (encoder zero) error")
    controller_geometry: str = _f(choices=("nominal", "true"),
                                  doc="geometry the leg controller's IK uses")
    max_velocity_mm_s: float = _f(lo=0.0, hi=1e4, lo_open=True)
    max_acceleration_mm_s2: float = _f(lo=0.0, hi=1e5, lo_open=True)
    max_jerk_mm_s3: float = _f(lo=0.0, hi=1e7, lo_open=True)
    encoder_resolution_um: float = _f(lo=0.0, hi=1000.0, lo_open=True,
                                      doc="quantisation step of the leg-length encoders")


@dataclasses.dataclass(frozen=True)
class AgvConfig:
    parking_error_mm: tuple[float, ...] = _f(length=3, lo=-100.0, hi=100.0)
    parking_error_deg: tuple[float, ...] = _f(length=3, lo=-5.0, hi=5.0, doc="extrinsic X-Y-Z")
    parking_scatter_mm: float = _f(lo=0.0, hi=50.0, doc="1σ per axis of each run's parking around parking_error_mm")
    parking_scatter_deg: float = _f(lo=0.0, hi=2.0, doc="1σ per axis of each run's parking attitude")


@dataclasses.dataclass(frozen=True)
class TargetConfig:
    position_m: tuple[float, ...] = _f(length=3, lo=-100.0, hi=100.0,
                                       doc="docked pose of the part frame in world")
    angles_deg: tuple[float, ...] = _f(length=3, lo=-180.0, hi=180.0, doc="extrinsic X-Y-Z")


@dataclasses.dataclass(frozen=True)
class TransmitterConfig:
    position_m: tuple[float, ...] = _f(length=3, lo=-100.0, hi=100.0)
    yaw_deg: float = _f(lo=-360.0, hi=360.0)


@dataclasses.dataclass(frozen=True)
class IgpsConfig:
    transmitters: tuple[TransmitterConfig, ...] = _f(doc="array of tables [[igps.transmitters]]")
    angle_noise_arcsec: float = _f(lo=0.0, hi=3600.0, doc="1σ of each azimuth and elevation")
    range_m: tuple[float, ...] = _f(length=2, lo=0.0, hi=1000.0,
                                    doc="min and max transmitter-to-receiver distance")
    elevation_limit_deg: float = _f(lo=1.0, hi=90.0, doc="half-angle of the fan beams' vertical field")
    calibration_position_error_mm: float = _f(lo=0.0, hi=100.0,
                                              doc="1σ per axis of each transmitter's calibrated position")
    calibration_angle_error_arcsec: float = _f(lo=0.0, hi=36000.0,
                                               doc="1σ per axis of each transmitter's calibrated orientation")


@dataclasses.dataclass(frozen=True)
class TrackerConfig:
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
class CameraConfig:
    width_px: int = _f(lo=16, hi=20000)
    height_px: int = _f(lo=16, hi=20000)
    pixel_um: float = _f(lo=0.1, hi=100.0, lo_open=True)
    focal_mm: float = _f(lo=0.1, hi=1000.0, lo_open=True)
    pixel_noise: float = _f(lo=0.0, hi=100.0, doc="1σ of the pixel noise, grey levels of 255")
    downscale: float = _f(lo=0.01, hi=1.0, doc="render at this fraction of the resolution (1 = full)")
    calibration_position_error_mm: float = _f(lo=0.0, hi=100.0,
                                              doc="1σ per axis of each camera's calibrated position")
    calibration_angle_error_deg: float = _f(lo=0.0, hi=10.0,
                                            doc="1σ per axis of each camera's calibrated orientation")


@dataclasses.dataclass(frozen=True)
class PlungerConfig:
    stroke_mm: float = _f(lo=0.1, hi=100.0, doc="travel of each plunger tip")
    noise_um: float = _f(lo=0.0, hi=100.0, doc="1σ of a reading")
    resolution_um: float = _f(lo=0.0, hi=100.0, lo_open=True, doc="quantisation step of a reading")
    spring_rate_n_per_mm: float = _f(lo=0.0, hi=100.0, lo_open=True)
    contact_force_n: float = _f(lo=0.0, hi=100.0, lo_open=True,
                                doc="spring force at the nominal contact (measuring force)")
    retract_force_n: float = _f(lo=0.0, hi=1000.0, lo_open=True, doc="air-retract pull")
    retract_clearance_mm: float = _f(lo=0.0, hi=50.0, lo_open=True,
                                     doc="tip behind the ear's inner face when retracted")


@dataclasses.dataclass(frozen=True)
class ObstacleConfig:
    """A box in the cell (shop-floor clutter, a tool left on a fixture): it blocks lines of
    sight and camera views; it collides with nothing."""

    name: str = _f(doc="a name for messages and recordings")
    position_m: tuple[float, ...] = _f(length=3, lo=-100.0, hi=100.0)
    half_size_m: tuple[float, ...] = _f(length=3, lo=1e-4, hi=50.0)


@dataclasses.dataclass(frozen=True)
class DockConfig:
    trajectory: str = _f(choices=("ruckig", "quintic"),
                         doc="global-stage time law: jerk-limited ruckig or the paper's quintic")
    igps_sweeps: int = _f(lo=1, hi=1000, doc="iGPS sweeps averaged per measurement")
    global_iterations: int = _f(lo=1, hi=10, doc="measure–move cycles at the stand-off pose")
    angle_weights: tuple[float, ...] = _f(length=3, lo=0.0, hi=1.0, doc="ω1..ω3 of the plunger angles")
    position_weights: tuple[float, ...] = _f(length=3, lo=0.0, hi=1.0, doc="ω4..ω6 of the hole centres")
    tolerance_mm: float = _f(lo=0.0, hi=10.0, lo_open=True, doc="local stage: hole-centre error")
    tolerance_deg: float = _f(lo=0.0, hi=10.0, lo_open=True, doc="local stage: α and γ")
    max_iterations: int = _f(lo=1, hi=50, doc="local compensation cycles at most")
    compensation_steps: int = _f(lo=1, hi=100, doc="B: steps a compensation is executed in")
    hole_radius_tolerance: float = _f(lo=0.005, hi=0.5, doc="circle search window, fraction of the expected radius")
    pitch_source: str = _f(choices=("igps", "centres", "none"),
                           doc="what compensates β (about the hole axes): averaged iGPS, the 3 hole centres, nothing")
    local_igps_sweeps: int = _f(lo=1, hi=10000, doc="iGPS sweeps averaged for β in the local stage")
    aim_offset_mm: tuple[float, ...] = _f(length=3, lo=-100.0, hi=100.0,
                                          doc="error in the planned target (fault scenarios), target frame")


@dataclasses.dataclass(frozen=True)
class Scenario:
    """One scenario file, parsed. `path` is where it came from (for messages)."""

    name: str
    job: str = _f(choices=("dock",))
    seed: int = _f(lo=0, hi=2**63 - 1)
    sim: SimConfig = _f()
    site: SiteConfig = _f()
    part: PartConfig = _f()
    forks: ForkConfig = _f()
    hexapod: HexapodConfig = _f()
    agv: AgvConfig = _f()
    target: TargetConfig = _f()
    igps: IgpsConfig = _f()
    tracker: TrackerConfig = _f()
    camera: CameraConfig = _f()
    plungers: PlungerConfig = _f()
    dock: DockConfig = _f()
    obstacles: tuple[ObstacleConfig, ...] = _f(default=(), doc="array of tables [[obstacles]]")
    path: str = dataclasses.field(default="<memory>", compare=False)


# --------------------------------------------------------------------------- inspection


@dataclasses.dataclass(frozen=True)
class AileronConfig:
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
class DeviationConfig:
    """The true surface = nominal + a smooth deviation field along the normal + local defects."""

    amplitude_mm: float = _f(lo=0.0, hi=50.0, doc="1σ of the smooth deviation field")
    wavelength_m: float = _f(lo=0.01, hi=10.0, lo_open=True, doc="typical wavelength of the smooth field")
    defects: tuple[tuple[float, ...], ...] = _f(default=(), doc="[[x_m, y_m, amplitude_mm, radius_mm], …] in the product frame")
    band_shares: tuple[float, ...] = _f(default=(), doc="if given (5 shares of |u| in the 0.2 mm bands of Table 2), the smooth field is quantile-mapped onto them")
    max_mm: float = _f(lo=0.0, hi=50.0, default=2.5, doc="largest |u| of the last band when band_shares is given")


@dataclasses.dataclass(frozen=True)
class InspectAgvConfig:
    speed_mm_s: float = _f(lo=1.0, hi=5000.0)
    feedback_period_s: float = _f(lo=0.01, hi=10.0, doc="tracker fixes of the parked SMR while driving")
    stopping_error_mm: float = _f(lo=0.0, hi=100.0, doc="1σ of where the AGV stops, per axis")
    stopping_error_deg: float = _f(lo=0.0, hi=10.0, doc="1σ of its heading when stopped")
    start_m: tuple[float, ...] = _f(length=3, lo=-100.0, hi=100.0, doc="start x, y [m] and yaw [deg]")


@dataclasses.dataclass(frozen=True)
class GantryConfig:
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
class PlanConfig:
    feature_lines: int = _f(lo=1, hi=200, doc="chordwise section curves along the span")
    points_per_line: int = _f(lo=2, hi=500)
    edge_margin_mm: float = _f(lo=0.0, hi=500.0, doc="points stay this far inside the product's edges")
    tour_method: str = _f(choices=("ga-aco+ls", "ga-aco", "nn+ls", "nn"))
    noise_threshold_mm: float = _f(lo=0.0, hi=100.0, lo_open=True, doc="δ: |u| above this marks a noise point")
    retries: int = _f(lo=0, hi=20, doc="re-tries of a point whose tracker beam is broken")


@dataclasses.dataclass(frozen=True)
class InspectionScenario:
    """An inspection scenario (job = "inspect"), parsed."""

    name: str
    job: str = _f(choices=("inspect",))
    seed: int = _f(lo=0, hi=2**63 - 1)
    sim: SimConfig = _f()
    site: SiteConfig = _f()
    part: AileronConfig = _f()
    deviation: DeviationConfig = _f()
    agv: InspectAgvConfig = _f()
    gantry: GantryConfig = _f()
    tracker: TrackerConfig = _f()
    plan: PlanConfig = _f()
    obstacles: tuple[ObstacleConfig, ...] = _f(default=(), doc="array of tables [[obstacles]]")
    path: str = dataclasses.field(default="<memory>", compare=False)


JOBS = {"dock": Scenario, "inspect": InspectionScenario}


# --------------------------------------------------------------------------- parsing


def _describe(tp) -> str:
    if dataclasses.is_dataclass(tp):
        return "table"
    origin = typing.get_origin(tp)
    if origin is tuple:
        inner = typing.get_args(tp)[0]
        return f"array of {_describe(inner)}"
    return {float: "number", int: "integer", str: "string", bool: "boolean"}.get(tp, str(tp))


def _check_number(value, tp, meta, where: str, src: str):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(f"{src}: {where} must be a {_describe(tp)}, got {value!r}")
    if tp is int and not isinstance(value, int):
        raise ScenarioError(f"{src}: {where} must be an integer, got {value!r}")
    lo, hi = meta.get("lo"), meta.get("hi")
    if lo is not None and (value < lo or (meta.get("lo_open") and value == lo)):
        op = ">" if meta.get("lo_open") else "≥"
        raise ScenarioError(f"{src}: {where} = {value!r} is out of range (valid: {op} {lo}"
                            + (f" and ≤ {hi})" if hi is not None else ")"))
    if hi is not None and value > hi:
        raise ScenarioError(f"{src}: {where} = {value!r} is out of range (valid: ≤ {hi})")
    return float(value) if tp is float else int(value)


def _parse_value(value, tp, meta, where: str, src: str):
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, dict):
            raise ScenarioError(f"{src}: {where} must be a table, got {value!r}")
        return _parse_table(value, tp, where, src)
    origin = typing.get_origin(tp)
    if origin is tuple:
        inner = typing.get_args(tp)[0]
        if not isinstance(value, list):
            raise ScenarioError(f"{src}: {where} must be an {_describe(tp)}, got {value!r}")
        n = meta.get("length")
        if n is not None and len(value) != n:
            raise ScenarioError(f"{src}: {where} must have {n} entries, got {len(value)}")
        if typing.get_origin(inner) is tuple:
            return tuple(_parse_value(v, inner, {}, f"{where}[{i}]", src) for i, v in enumerate(value))
        inner_meta = {k: v for k, v in meta.items() if k != "length"}
        return tuple(_parse_value(v, inner, inner_meta, f"{where}[{i}]", src)
                     for i, v in enumerate(value))
    if tp in (float, int):
        return _check_number(value, tp, meta, where, src)
    if tp is str:
        if not isinstance(value, str):
            raise ScenarioError(f"{src}: {where} must be a string, got {value!r}")
        choices = meta.get("choices")
        if choices and value not in choices:
            raise ScenarioError(f"{src}: {where} = {value!r} is not valid (valid: {', '.join(choices)})")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ScenarioError(f"{src}: {where} must be true or false, got {value!r}")
        return value
    raise TypeError(f"unsupported schema type {tp!r}")  # a bug in this module, not user error


def _parse_table(table: dict, cls, prefix: str, src: str):
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.name != "path"}
    for key in table:
        if key not in fields:
            where = f"{prefix}.{key}" if prefix else key
            raise ScenarioError(f"{src}: unknown key '{where}' (valid: {', '.join(fields)})")
    kwargs = {}
    for name, f in fields.items():
        where = f"{prefix}.{name}" if prefix else name
        if name not in table:
            if f.default is not dataclasses.MISSING:
                continue
            raise ScenarioError(f"{src}: missing required key '{where}' ({_describe(hints[name])})")
        kwargs[name] = _parse_value(table[name], hints[name], dict(f.metadata), where, src)
    return cls(**kwargs)


def _merge(base: dict, over: dict) -> dict:
    """Tables merge key by key; any other value (arrays of tables included) replaces."""
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _read_table(text: str, source: str, depth: int = 0) -> dict:
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{source}: not valid TOML: {exc}") from None
    base = table.pop("base", None)
    if base is None:
        return table
    if not isinstance(base, str):
        raise ScenarioError(f"{source}: base must be a path to another scenario, got {base!r}")
    if depth > 4:
        raise ScenarioError(f"{source}: base scenarios nest too deep (a cycle?)")
    path = (Path(source).parent / base) if source != "<memory>" else Path(base)
    try:
        base_text = path.read_text(encoding="utf-8")
    except OSError:
        raise ScenarioError(f"{source}: base scenario {base!r} not found (looked at {path})") from None
    return _merge(_read_table(base_text, str(path), depth + 1), table)


def _apply_overrides(table: dict, overrides: dict, source: str) -> dict:
    """Set dotted keys (`igps.angle_noise_arcsec`) in a raw scenario table."""
    for key, value in (overrides or {}).items():
        parts = key.split(".")
        node = table
        for p in parts[:-1]:
            if not isinstance(node.get(p), dict):
                raise ScenarioError(f"{source}: cannot set '{key}': '{p}' is not a table of this scenario")
            node = node[p]
        if parts[-1] not in node:
            raise ScenarioError(f"{source}: cannot set '{key}': no such key in the scenario")
        node[parts[-1]] = value
    return table


def parse_scenario(text: str, *, source: str = "<memory>", overrides: dict | None = None) -> Scenario:
    """Parse scenario TOML text; `source` names the file in error messages. A top-level
    `base = "other.toml"` (relative to this file) starts from that scenario: tables merge
    key by key, other values replace."""
    table = _apply_overrides(_read_table(text, source), overrides, source)
    job = table.get("job")
    if job not in JOBS:
        raise ScenarioError(f"{source}: job = {job!r} is not valid (valid: {', '.join(JOBS)})")
    scenario = _parse_table(table, JOBS[job], "", source)
    scenario = dataclasses.replace(scenario, path=source)
    if job == "dock":
        _check_consistency(scenario)
    else:
        _check_inspection(scenario)
    return scenario


def load_scenario(path: str | Path, overrides: dict | None = None) -> Scenario:
    """Read and validate a scenario file; `overrides` sets dotted keys before validation
    (a Monte Carlo sweep point)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such scenario file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{path}: cannot read scenario file ({exc})") from None
    return parse_scenario(text, source=str(path), overrides=overrides)


def _check_inspection(s: InspectionScenario) -> None:
    src = s.path
    for i, d in enumerate(s.deviation.defects):
        if len(d) != 4:
            raise ScenarioError(f"{src}: deviation.defects[{i}] must be [x_m, y_m, amplitude_mm, radius_mm]")
    if s.deviation.band_shares and (len(s.deviation.band_shares) != 5
                                    or abs(sum(s.deviation.band_shares) - 1.0) > 1e-3):
        raise ScenarioError(f"{src}: deviation.band_shares must be 5 shares summing to 1")
    if s.part.tip_chord_m > s.part.root_chord_m:
        raise ScenarioError(f"{src}: part.tip_chord_m must not exceed part.root_chord_m (a tapered part)")


def _check_consistency(s: Scenario) -> None:
    """Cross-field checks that no single key's range can express."""
    src = s.path
    if len(s.igps.transmitters) < 2:
        raise ScenarioError(f"{src}: igps.transmitters needs at least 2 entries, got "
                            f"{len(s.igps.transmitters)}")
    for i, yz in enumerate(s.part.lug_yz_m):
        if len(yz) != 2:
            raise ScenarioError(f"{src}: part.lug_yz_m[{i}] must be [y, z], got {list(yz)}")
    if s.forks.hole_diameter_mm < s.part.hole_diameter_mm:
        raise ScenarioError(f"{src}: forks.hole_diameter_mm ({s.forks.hole_diameter_mm}) is smaller "
                            f"than part.hole_diameter_mm ({s.part.hole_diameter_mm}); the camera "
                            "must see the lug hole through the ear hole")
    if s.part.hole_diameter_mm >= s.part.lug_width_mm:
        raise ScenarioError(f"{src}: part.hole_diameter_mm must be smaller than part.lug_width_mm")
    if s.forks.plunger_radius_mm * 2 <= s.forks.hole_diameter_mm:
        raise ScenarioError(f"{src}: forks.plunger_radius_mm must put the tips outside the ear hole "
                            f"(> {s.forks.hole_diameter_mm / 2} mm)")
    if s.hexapod.platform_radius_m >= s.hexapod.base_radius_m * 1.5:
        raise ScenarioError(f"{src}: hexapod.platform_radius_m must be < 1.5 × base_radius_m")
    # Reachability: the stand-off (home) and the docked target, under the stated parking
    # error, must be inside the nominal workspace. Imported here to keep parsing light.
    from twin.cell.layout import check_reachable

    check_reachable(s)
