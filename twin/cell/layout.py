"""The cell's geometry derived from a scenario: frames, feature points, hexapod geometry.

Everything the model builder and (later) the solvers need to know about where things
are is computed here, once, from the scenario numbers. Frames (SPEC §2, §8):

- `world`: the iGPS network frame, origin at the site centre on the floor, z up.
- `part`: the moving part, origin at the centre of its mounting face on the hexapod
  platform; x along the span (root at −x), y along the chord, z up. The lugs stick out
  of the root face along −x; their hole axes are ±y.
- `fork<k>` (k = 1..3): the fork's pin-hole centre, mid-gap; axes parallel to `part` at
  the docked (target) pose, so the docked lug frame coincides with its fork frame.
- `base`: the hexapod base, in the plane of the universal-joint centres; `platform`: in
  the plane of the ball-joint centres.

The part is docked by moving it along −x of `part`: the AGV parks the hexapod so that its
home pose holds the part `forks.stand_off_mm` back from the target along +x.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.spatial.transform import Rotation

from twin.kernel.errors import ScenarioError, WorkspaceError
from twin.kernel.hexapod_geometry import (HexapodGeometry, check_workspace, forward_kinematics,
                                   nominal_geometry)
from twin.kernel.pointsio import read_named
from twin.scenario.dock import FIXTURE_POINTS, PART_POINTS
from twin.kernel.transforms import T_from_pose_vector, inv_T, make_T

#: Ball-joint plane to the part's mounting face [m] (platform plate 40 mm, joint housings
#: 20 mm): see models/mjcf/hexapod/README.md.
PLATFORM_TO_PART = 0.06
#: iGPS receivers stand on 50 mm posts above the wing's top surface.
RECEIVER_POST = 0.05
#: Feature points sit this far in from the wing's edges [m].
EDGE_INSET = 0.2
#: Where the fixed side's iGPS receivers can stand, fixture (= target) frame [m]: on 50 mm posts
#: on the fixture's frame wall (models/mjcf/fork_fixture: x −2.32…−2.22, y ±1.2, z 0.75…1.65)
#: and on its foot (top at z −1.46, x −3.0…−2.2), a post's base 50 mm in from every edge:
#: (name, the axis the post stands along, its tip there, the ranges of the other two axes).
FIXTURE_SURFACES = (
    ("the wall's top", 2, 1.70, {0: (-2.27, -2.27), 1: (-1.15, 1.15)}),
    ("the wall's front face", 0, -2.17, {1: (-1.15, 1.15), 2: (0.80, 1.60)}),
    ("the foot's top", 2, -1.41, {0: (-2.95, -2.37), 1: (-1.15, 1.15)}),
)


def fixture_surface(p: np.ndarray) -> str | None:
    """The surface a fixed-side receiver at `p` stands on (`FIXTURE_SURFACES`), or None."""
    for name, axis, tip, ranges in FIXTURE_SURFACES:
        if abs(p[axis] - tip) <= 1e-6 and all(lo - 1e-6 <= p[a] <= hi + 1e-6 for a, (lo, hi) in ranges.items()):
            return name
    return None


@dataclasses.dataclass(frozen=True)
class FeaturePoints:
    """Design coordinates in `part` [m]: P_A1..6, P_E1..8, P_R1..3, each (N, 3); and the
    fixed side's receivers P_F1..4 in the fixture (target) frame."""

    attitude: np.ndarray
    evaluation: np.ndarray
    lug_holes: np.ndarray
    fixture_receivers: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 3)))

    def fixture_named(self) -> dict[str, np.ndarray]:
        return {f"P_F{i}": p for i, p in enumerate(self.fixture_receivers, start=1)}

    def named(self) -> dict[str, np.ndarray]:
        out = {}
        for prefix, pts in (("P_A", self.attitude), ("P_E", self.evaluation), ("P_R", self.lug_holes)):
            for i, p in enumerate(pts, start=1):
                out[f"{prefix}{i}"] = p
        return out


def feature_points(s) -> FeaturePoints:
    """The cell's feature points in the part frame (and the fixed side's in the fixture frame):
    from the scenario's CAD files where it names them (`part.points_file`, `forks.receivers_file`,
    shifted from the CAD frame by `part.mount_mm`), otherwise derived from the part's dimensions."""
    part = s.part
    pts = dataclasses.replace(parametric_points(part), fixture_receivers=np.array(s.forks.receivers_m, float))
    mount = np.asarray(part.mount_mm, float) * 1e-3
    if part.points_file:
        named = read_named(part.points_file, PART_POINTS, "the part's points") - mount
        pts = FeaturePoints(named[:6], named[6:14], named[14:17])
    if s.forks.receivers_file:
        fixture = read_named(s.forks.receivers_file, FIXTURE_POINTS, "the fixed side's receivers") - mount
        pts = dataclasses.replace(pts, fixture_receivers=fixture)
    return pts


def parametric_points(part) -> FeaturePoints:
    """The paper's feature points on the parametric wing part (layout in models/mjcf/wing_part/README.md).

    P_E pairs are chosen for the angle metrics of SPEC §4.7: P_E1/P_E3 span the chord at
    mid-span (installation angle λ), P_E2–P_E5 and P_E4–P_E7 run along the span (dihedral
    η, from z7 − z4 + z5 − z2 over x7 − x4 + x5 − x2), P_E6–P_E8 along the leading edge
    (sweep χ).
    """
    hx, hy = part.span_m / 2.0 - EDGE_INSET, part.chord_m / 2.0 - EDGE_INSET
    top = part.height_m
    mid = part.height_m - part.wing_thickness_m / 2.0
    attitude = np.array(
        [[x, y, top + RECEIVER_POST] for x in (-hx, 0.0, hx) for y in (-hy, hy)]
    )
    evaluation = np.array([
        [0.0, part.chord_m / 2.0, mid],      # P_E1 leading edge, mid-span
        [-hx, hy / 2.0, top],                # P_E2
        [0.0, -part.chord_m / 2.0, mid],     # P_E3 trailing edge, mid-span
        [-hx, -hy / 2.0, top],               # P_E4
        [hx, hy / 2.0, top],                 # P_E5
        [-hx, part.chord_m / 2.0, mid],      # P_E6 leading edge, root side
        [hx, -hy / 2.0, top],                # P_E7
        [hx, part.chord_m / 2.0, mid],       # P_E8 leading edge, tip side
    ])
    root_x = -part.span_m / 2.0 - part.lug_reach_mm * 1e-3
    lug_holes = np.array([[root_x, y, z] for y, z in part.lug_yz_m])
    return FeaturePoints(attitude, evaluation, lug_holes)


def hexapod_nominal(cfg) -> HexapodGeometry:
    """The hexapod as drawn, from the scenario's `[hexapod]` table."""
    return nominal_geometry(
        base_radius=cfg.base_radius_m,
        platform_radius=cfg.platform_radius_m,
        base_half_angle=np.radians(cfg.base_half_angle_deg),
        platform_half_angle=np.radians(cfg.platform_half_angle_deg),
        home_height=cfg.home_height_m,
        stroke=cfg.stroke_mm * 1e-3,
        max_joint_angle=np.radians(cfg.max_joint_angle_deg),
    )


def hexapod_as_built(cfg, rng: np.random.Generator) -> HexapodGeometry:
    """The hexapod as built: every anchor coordinate off by N(0, anchor_error_mm²) and
    every leg's encoder zero off by N(0, leg_zero_error_mm²).

    Drawn from the run's `hexapod_geometry` stream so the machine is fixed by the seed.
    """
    nominal = hexapod_nominal(cfg)
    sigma = cfg.anchor_error_mm * 1e-3
    base, platform = rng.normal(0.0, sigma, (6, 3)), rng.normal(0.0, sigma, (6, 3))
    return nominal.with_errors(base, platform, rng.normal(0.0, cfg.leg_zero_error_mm * 1e-3, 6))


def deviation(rng: np.random.Generator, position_sigma: float, angle_sigma: float) -> np.ndarray:
    """A rigid deviation from CAD: N(0, σ²) per axis in position and in small rotation (a
    rotation vector). Exactly the identity when both σ are 0, so the perfect world is built
    bit for bit as before."""
    p = rng.normal(0.0, position_sigma, 3)
    w = rng.normal(0.0, angle_sigma, 3)
    R = np.eye(3) if not w.any() else Rotation.from_rotvec(w).as_matrix()
    return make_T(R, p)


@dataclasses.dataclass(frozen=True)
class AsBuilt:
    """The docking cell as built, against its CAD (each drawn from the run's "as_built" stream,
    in this order): ground truth, for the model builder and reports only."""

    T_target_fixture: np.ndarray   # the fork fixture's pose in its design (target) frame
    T_fork_dev: np.ndarray         # (3, 4, 4) each fork as machined, in its design fork frame
    T_lug_dev: np.ndarray          # (3, 4, 4) each lug as machined, in its design lug frame
    receivers: np.ndarray          # (6, 3) P_A1..6 optical centres minus their CAD points (part)
    fixture_receivers: np.ndarray  # (4, 3) the same for P_F1..4 (fixture)
    plungers: np.ndarray           # (3, 4, 3) each plunger mount minus its CAD position (fork)
    plunger_tilts: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((3, 4, 2)))
    """(3, 4, 2) each plunger's axis tilt [rad] about the fork's x and z (its sleeve bore's
    perpendicularity): the cosine error"""

    @classmethod
    def as_designed(cls) -> "AsBuilt":
        """No deviation anywhere: the cell exactly as its CAD."""
        eye = np.eye(4)
        return cls(eye, np.array([eye] * 3), np.array([eye] * 3), np.zeros((6, 3)), np.zeros((4, 3)),
                   np.zeros((3, 4, 3)))

    @property
    def ideal(self) -> bool:
        eye = np.eye(4)
        return (np.array_equal(self.T_target_fixture, eye) and all(np.array_equal(T, eye) for T in self.T_fork_dev)
                and all(np.array_equal(T, eye) for T in self.T_lug_dev) and not self.receivers.any()
                and not self.fixture_receivers.any() and not self.plungers.any() and not self.plunger_tilts.any())


def draw_as_built(cfg, rng: np.random.Generator) -> AsBuilt:
    """The run's as-built deviations from the scenario's `[as_built]` 1σ values."""
    fixture = deviation(rng, cfg.fixture_position, cfg.fixture_angle_rad)
    forks = np.array([deviation(rng, cfg.feature_position, cfg.feature_angle_rad) for _ in range(3)])
    lugs = np.array([deviation(rng, cfg.feature_position, cfg.feature_angle_rad) for _ in range(3)])
    receivers = rng.normal(0.0, cfg.receiver_mount, (6, 3))
    fixture_receivers = rng.normal(0.0, cfg.receiver_mount, (4, 3))
    plungers = np.concatenate([rng.normal(0.0, cfg.plunger_mount, (3, 4, 1)),
                               rng.normal(0.0, cfg.plunger_zero, (3, 4, 1)),
                               rng.normal(0.0, cfg.plunger_mount, (3, 4, 1))], axis=2)
    tilts = rng.normal(0.0, cfg.plunger_tilt_rad, (3, 4, 2))  # drawn last: the earlier draws stay
    return AsBuilt(fixture, forks, lugs, receivers, fixture_receivers, plungers, tilts)


@dataclasses.dataclass(frozen=True)
class Thermal:
    """The shop's temperature and what it does to the bodies: each scales about its reference
    (the part about its mounting face, the fixture about its forks' centroid, where its wall is
    anchored) by 1 + CTE·ΔT, ΔT = `offset` against the CAD's 20 °C. The iGPS masts grow with
    the drift since the network was calibrated. Ground truth, for the model builder only."""

    offset: float = 0.0          # [K] at the run's start
    drift: float = 0.0           # [K/s]
    since_calibration: float = 0.0  # [s] from the iGPS calibration to the run's start
    part_cte: float = 0.0        # [1/K]
    fixture_cte: float = 0.0
    hexapod_cte: float = 0.0
    mast_cte: float = 0.0

    @classmethod
    def from_config(cls, cfg, rng: np.random.Generator | None = None) -> "Thermal":
        """The run's shop: `offset_k` and `drift_k_per_h`, or, with a band and the run's
        "thermal" stream, a draw within it (a cold day and a warm one; both numbers are drawn
        whenever a band is set, so a study's trials draw in step)."""
        offset, drift = cfg.offset_k, cfg.drift_k_per_s
        if rng is not None and (cfg.band_k or cfg.drift_band_k_per_h):
            u = rng.uniform(-1.0, 1.0, 2)
            offset, drift = offset + cfg.band_k * u[0], drift + cfg.drift_band_k_per_h / 3600.0 * u[1]
        return cls(float(offset), float(drift), cfg.igps_calibration_age_h * 3600.0, cfg.part_cte_per_k,
                   cfg.fixture_cte_per_k, cfg.hexapod_cte_per_k, cfg.mast_cte_per_k)

    @property
    def part_scale(self) -> float:
        return 1.0 + self.part_cte * self.offset

    @property
    def fixture_scale(self) -> float:
        return 1.0 + self.fixture_cte * self.offset

    def mast_rise_rate(self, height: float) -> float:
        """[m/s] how fast a transmitter on a mast `height` m tall rises with the drift."""
        return self.mast_cte * height * self.drift

    def mast_rise_at_start(self, height: float) -> float:
        """[m] how far it has risen since the network was calibrated, at the run's start."""
        return self.mast_rise_rate(height) * self.since_calibration

    def leg_growth(self, lengths: np.ndarray) -> np.ndarray:
        return self.hexapod_cte * self.offset * lengths


@dataclasses.dataclass(frozen=True)
class CellLayout:
    """Frames of the cell for one scenario and seed. Ground truth lives here too
    (`hexapod_true`, `T_world_base_true`); the estimation code must not be given it."""

    features: FeaturePoints
    hexapod_nominal: HexapodGeometry
    hexapod_true: HexapodGeometry
    T_platform_part: np.ndarray
    T_world_part_target: np.ndarray
    T_world_part_standoff: np.ndarray
    T_world_base_nominal: np.ndarray
    T_world_base_true: np.ndarray
    T_base_platform_initial: np.ndarray
    as_built: AsBuilt
    thermal: Thermal = Thermal()

    @property
    def T_world_fixture_true(self) -> np.ndarray:
        """Where the fork fixture really is: its design pose (the target) moved as built."""
        return self.T_world_part_target @ self.as_built.T_target_fixture


def _target(s) -> np.ndarray:
    return T_from_pose_vector(np.r_[s.target.position_m, np.radians(s.target.angles_deg)])


def _parking(s, rng: np.random.Generator | None = None) -> np.ndarray:
    """Where the AGV parked the hexapod's base: the scenario's parking error, plus a seeded
    scatter (`agv.parking_scatter_*`, 1σ per axis) when a stream is given."""
    v = np.r_[np.asarray(s.agv.parking_error_mm) * 1e-3, np.radians(s.agv.parking_error_deg)]
    if rng is not None:
        v = v + np.r_[rng.normal(0.0, s.agv.parking_scatter_mm * 1e-3, 3),
                      rng.normal(0.0, np.radians(s.agv.parking_scatter_deg), 3)]
    return T_from_pose_vector(v)


@dataclasses.dataclass(frozen=True)
class _Frames:
    T_platform_part: np.ndarray
    T_world_part_target: np.ndarray
    T_world_part_standoff: np.ndarray
    T_world_base_nominal: np.ndarray
    T_world_base_true: np.ndarray


def _frames(s, nominal: HexapodGeometry, parking_rng: np.random.Generator | None = None) -> _Frames:
    """Target, stand-off and base frames: the nominal park holds the part at home
    `stand_off_mm` back along +x; the true base is off by the parking error."""
    T_platform_part = make_T(p=[0.0, 0.0, PLATFORM_TO_PART])
    T_target = _target(s)
    standoff = T_target @ make_T(p=[s.forks.stand_off_mm * 1e-3, 0.0, 0.0])
    base_nominal = standoff @ inv_T(nominal.T_base_home @ T_platform_part)
    return _Frames(T_platform_part, T_target, standoff, base_nominal, base_nominal @ _parking(s, parking_rng))


def build_layout(s, rng: np.random.Generator, parking_rng: np.random.Generator | None = None,
                 as_built_rng: np.random.Generator | None = None,
                 thermal_rng: np.random.Generator | None = None) -> CellLayout:
    """All frames of the cell; `rng` is the run's `hexapod_geometry` stream, `parking_rng`
    its "agv_stop" stream (the parking scatter), `as_built_rng` its "as_built" stream (none:
    the cell as designed), `thermal_rng` its "thermal" stream (the shop's temperature within
    its band)."""
    nominal = hexapod_nominal(s.hexapod)
    thermal = Thermal.from_config(s.thermal, thermal_rng)
    true = hexapod_as_built(s.hexapod, rng)
    if thermal.hexapod_cte and thermal.offset:
        # a warmer steel leg is longer at the same encoder reading
        zero = true.encoder_zero
        true = true.with_errors(np.zeros((6, 3)), np.zeros((6, 3)), thermal.leg_growth(zero))
    return CellLayout(
        features=feature_points(s),
        hexapod_nominal=nominal,
        hexapod_true=true,
        **dataclasses.asdict(_frames(s, nominal, parking_rng)),
        # With every encoder at 0 the true machine sits at FK_true(L0_true): the state
        # the model is built in (qpos0), not the nominal home.
        T_base_platform_initial=forward_kinematics(true, true.encoder_zero),
        as_built=draw_as_built(s.as_built, as_built_rng) if as_built_rng is not None else AsBuilt.as_designed(),
        thermal=thermal,
    )


def check_reachable(s) -> None:
    """Scenario check: the parked hexapod must reach the stand-off and the target pose.

    Uses the nominal geometry (what the scenario author knows) and raises a
    `ScenarioError` naming the keys that put the pose out of reach.
    """
    nominal = hexapod_nominal(s.hexapod)
    f = _frames(s, nominal)
    base_true = f.T_world_base_true
    if base_true[2, 3] < 0.1:
        raise ScenarioError(
            f"{s.path}: target.position_m puts the hexapod base {base_true[2, 3]:.3f} m above the "
            "floor; the AGV deck needs at least 0.1 m (raise target.position_m[2] or lower "
            "hexapod.home_height_m)"
        )
    checks = (
        (f.T_world_part_standoff, "the stand-off pose (forks.stand_off_mm with agv.parking_error_*)"),
        (f.T_world_part_target, "the target pose (target.* with agv.parking_error_*)"),
    )
    for T_world_part, what in checks:
        T_base_platform = inv_T(base_true) @ T_world_part @ inv_T(f.T_platform_part)
        try:
            check_workspace(nominal, T_base_platform, what)
        except WorkspaceError as exc:
            raise ScenarioError(f"{s.path}: {exc}") from None

