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

from twin.errors import ScenarioError, WorkspaceError
from twin.hexapod.geometry import (HexapodGeometry, check_workspace, forward_kinematics,
                                   nominal_geometry)
from twin.transforms import T_from_pose_vector, inv_T, make_T

#: Ball-joint plane to the part's mounting face [m] (platform plate 40 mm, joint housings
#: 20 mm): see models/mjcf/hexapod/README.md.
PLATFORM_TO_PART = 0.06
#: iGPS receivers stand on 50 mm posts above the wing's top surface.
RECEIVER_POST = 0.05
#: Feature points sit this far in from the wing's edges [m].
EDGE_INSET = 0.2


@dataclasses.dataclass(frozen=True)
class FeaturePoints:
    """Design coordinates in `part` [m]: P_A1..6, P_E1..8, P_R1..3, each (N, 3)."""

    attitude: np.ndarray
    evaluation: np.ndarray
    lug_holes: np.ndarray

    def named(self) -> dict[str, np.ndarray]:
        out = {}
        for prefix, pts in (("P_A", self.attitude), ("P_E", self.evaluation), ("P_R", self.lug_holes)):
            for i, p in enumerate(pts, start=1):
                out[f"{prefix}{i}"] = p
        return out


def feature_points(part) -> FeaturePoints:
    """The paper's feature points on the wing part (layout in models/mjcf/wing_part/README.md).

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


def build_layout(s, rng: np.random.Generator, parking_rng: np.random.Generator | None = None) -> CellLayout:
    """All frames of the cell; `rng` is the run's `hexapod_geometry` stream, `parking_rng`
    its "agv" stream (the parking scatter)."""
    nominal = hexapod_nominal(s.hexapod)
    true = hexapod_as_built(s.hexapod, rng)
    return CellLayout(
        features=feature_points(s.part),
        hexapod_nominal=nominal,
        hexapod_true=true,
        **dataclasses.asdict(_frames(s, nominal, parking_rng)),
        # With every encoder at 0 the true machine sits at FK_true(L0_true): the state
        # the model is built in (qpos0), not the nominal home.
        T_base_platform_initial=forward_kinematics(true, true.encoder_zero),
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
