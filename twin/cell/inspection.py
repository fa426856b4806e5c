"""The inspection cell (gantry paper): the aileron on its fixture, the portal AGV with its
3-axis gantry carrying the SMR, the laser tracker — composed with MjSpec from the scenario.

Frames: `world` is the tracker's measurement frame (the shop floor, z up); `product` is the
aileron frame (`twin.cell.aileron`), placed at `part.position_m` with its origin on the
fixture top. The AGV's planar joints start at zero at `agv.start_m`.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from twin.cell.aileron import Aileron, build_aileron, draw_dents
from twin.cell.base import CellBase, compiled
from twin.cell.compose import add_obstacles, shop_floor
from twin.cell.mjcf import load, set_pose
from twin.cell.layout import deviation
from twin.kernel.seeding import resolve_seed, streams
from twin.kernel.transforms import T_from_mujoco, make_T

#: Position-hold gain of a parked AGV [1/s] (velocity command per metre of drift).
PARK_GAIN = 50.0
#: Margin of the height field around the planform [m].
HFIELD_MARGIN = 0.02


def true_surface_grid(a: Aileron, grid: float):
    """x (ncol), y (nrow) sample positions and heights (nrow, ncol) of the true surface over
    the planform plus a margin; outside the planform, the fixture top (z = 0)."""
    xs = np.arange(-HFIELD_MARGIN, a.span + HFIELD_MARGIN + grid / 2, grid)
    ys = np.arange(-HFIELD_MARGIN, a.root_chord + HFIELD_MARGIN + grid / 2, grid)
    X, Y = np.meshgrid(xs, ys)
    Z = np.where(a.inside(X, Y), a.z_true(X, Y), 0.0)
    return xs, ys, Z


def tooling_points(s) -> np.ndarray:
    """(6, 3) design centres of the SMRs in the product's tooling reference nests, product
    frame: at the fixture top's corners and mid-edges just outside the planform, an SMR radius
    up (the registration of SPEC §5.5 measures these)."""
    p, r = s.part, s.gantry.smr_radius
    m = HFIELD_MARGIN / 2.0
    xs, ys = (-m, p.span_m / 2.0, p.span_m + m), (-m, p.root_chord_m + m)
    return np.array([[x, y, r] for y in ys for x in xs])


@dataclasses.dataclass(frozen=True)
class InspectionAsBuilt:
    """The inspection cell as built (drawn from the run's "inspection_as_built" stream, in
    this order): ground truth, for the model builder and reports only."""

    T_design_product: np.ndarray   # the product's true pose in its design frame
    tooling: np.ndarray            # (6, 3) each tooling SMR centre minus its CAD point (product)
    squareness: np.ndarray         # (3,) x–y, x–z, y–z axis pairs off square [rad]
    scale: np.ndarray              # (3,) each axis encoder's scale error (reads (1 + ε) × travel)


def draw_as_built(cfg, rng: np.random.Generator) -> InspectionAsBuilt:
    return InspectionAsBuilt(deviation(rng, cfg.product_position, cfg.product_angle_rad),
                             rng.normal(0.0, cfg.tooling_point, (6, 3)),
                             rng.normal(0.0, cfg.gantry_squareness_rad, 3), rng.normal(0.0, cfg.gantry_scale, 3))


def _square_axes(spec: mujoco.MjSpec, squareness: np.ndarray) -> None:
    """The y axis turned by the x–y error about z, the z axis by the x–z and y–z errors."""
    if not squareness.any():
        return
    xy, xz, yz = squareness
    y = np.array([-np.sin(xy), np.cos(xy), 0.0])
    z = np.array([np.sin(xz), np.sin(yz), 1.0])
    spec.joint("gantry_y").axis = y
    spec.joint("gantry_z").axis = z / np.linalg.norm(z)


def compose_inspection(s, aileron: Aileron, as_built: InspectionAsBuilt | None = None) -> mujoco.MjSpec:
    spec = shop_floor(s)
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 1280, 960

    # the product: true surface as a height field
    prod = load("aileron/aileron.xml")
    p = s.part
    xs, ys, Z = true_surface_grid(aileron, p.surface_grid_mm * 1e-3)
    # MuJoCo normalises height-field data to [0, 1]: give it exactly that range, so the
    # elevations are size_z · data + z_lo without a hidden rescale
    z_lo, z_hi = float(Z.min()), float(Z.max())
    hf = prod.hfield("true_surface")
    hf.nrow, hf.ncol = len(ys), len(xs)
    hf.size = [(xs[-1] - xs[0]) / 2.0, (ys[-1] - ys[0]) / 2.0, z_hi - z_lo, 0.01]
    hf.userdata = ((Z - z_lo) / (z_hi - z_lo)).ravel().tolist()
    surf = prod.geom("surface")
    surf.pos = [(xs[0] + xs[-1]) / 2.0, (ys[0] + ys[-1]) / 2.0, z_lo]
    block = prod.geom("fixture_block")
    block.size = [p.span_m / 2.0, p.root_chord_m / 2.0, p.fixture_height_m / 2.0 - 0.005]
    block.pos = [p.span_m / 2.0, p.root_chord_m / 2.0, -p.fixture_height_m / 2.0 - 0.005]
    for i, (c, d) in enumerate(zip(tooling_points(s), as_built.tooling), start=1):
        prod.worldbody.add_site(name=f"tooling{i}", pos=c + d, group=4, size=[0.008, 0, 0], rgba=[0.9, 0.6, 0.1, 1])
    frame = spec.worldbody.add_frame()
    set_pose(frame, T_world_product(s) @ as_built.T_design_product)
    spec.attach(prod, frame=frame, prefix="product/")

    # the AGV at its start pose
    x0, y0, yaw0 = s.agv.start_m
    frame = spec.worldbody.add_frame()
    c, sn = np.cos(np.radians(yaw0)), np.sin(np.radians(yaw0))
    set_pose(frame, make_T(np.array([[c, -sn, 0], [sn, c, 0], [0, 0, 1.0]]), [x0, y0, 0.0]))
    gantry = load("agv_gantry/agv_gantry.xml")
    _square_axes(gantry, as_built.squareness)
    spec.attach(gantry, frame=frame, prefix="agv/")
    add_obstacles(spec, s.obstacles)
    return spec


def T_world_product(s) -> np.ndarray:
    x, y, _ = s.part.position_m
    return make_T(p=[x, y, s.part.fixture_height_m])


@dataclasses.dataclass
class InspectionCell(CellBase):
    aileron: Aileron
    T_world_product: np.ndarray        # the design pose (what planning may assume)
    as_built: InspectionAsBuilt

    @property
    def T_world_product_true(self) -> np.ndarray:
        return self.T_world_product @ self.as_built.T_design_product

    def __post_init__(self):
        super().__post_init__()
        m = self.model
        self.smr_body = m.body("agv/smr").id
        self.smr_geom = m.geom("agv/smr_ball").id
        self.surface_geom = m.geom("product/surface").id
        self.agv_body = m.body("agv/agv").id
        self.axis_ctrl = np.array([m.actuator_ctrladr[m.actuator(f"agv/gantry_{a}").id] for a in "xyz"])
        self.drive_ctrl = np.array([m.actuator_ctrladr[m.actuator(f"agv/agv_{a}").id] for a in ("x", "y", "yaw")])
        self.axis_range = np.array([m.jnt_range[m.joint(f"agv/gantry_{a}").id] for a in "xyz"])
        self.odometry = np.array([m.sensor_adr[m.sensor(f"agv/agv_{a}_odometry").id] for a in ("x", "y", "yaw")])
        self.parked_at: np.ndarray | None = None
        self.tooling_sites = np.array([m.site(f"product/tooling{i}").id for i in range(1, 7)])

    def park(self, parked: bool = True) -> None:
        """A parked AGV holds its position on its odometry (its drives as a position loop);
        driving, the job commands the drive velocities itself."""
        self.parked_at = self.data.sensordata[self.odometry].copy() if parked else None

    def step(self, n: int = 1) -> None:
        """Advance n steps; a parked AGV's position loop runs at every step."""
        for _ in range(n):
            if self.parked_at is not None:
                q = self.data.sensordata[self.odometry]
                self.data.ctrl[self.drive_ctrl] = -PARK_GAIN * (q - self.parked_at)
            mujoco.mj_step(self.model, self.data)
        self.raise_on_warning()

    def smr_touching(self) -> bool:
        d = self.data
        for i in range(d.ncon):
            c = d.contact[i]
            if self.smr_geom in (c.geom1, c.geom2) and c.dist < 0:
                return True
        return False

    def T_world_agv_true(self) -> np.ndarray:
        d = self.data
        return T_from_mujoco(d.xpos[self.agv_body], d.xmat[self.agv_body])


def build_inspection_cell(scenario, *, seed: int | None = None, redraw: dict | None = None) -> InspectionCell:
    seed = resolve_seed(scenario.seed, seed)
    rng = streams(seed, redraw)
    aileron = build_aileron(scenario.part, scenario.deviation, rng.surface)
    if scenario.dents.count:
        aileron = dataclasses.replace(aileron, dents=draw_dents(aileron, scenario.dents, rng.dents),
                                      dent_shape=scenario.dents.shape)
    as_built = draw_as_built(scenario.as_built, rng.inspection_as_built)
    spec = compose_inspection(scenario, aileron, as_built)
    model, data = compiled(spec, scenario.path)
    return InspectionCell(scenario, seed, spec, model, data, rng, aileron, T_world_product(scenario), as_built)
