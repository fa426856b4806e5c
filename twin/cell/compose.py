"""Compose the whole cell with `mujoco.MjSpec` from a scenario and its layout.

Each part's MJCF under models/mjcf/ describes the part alone with the default numbers.
Here every number that the scenario sets is written into the part's spec, and the parts
are attached into the cell with a prefix per part (``hexapod/``, ``part/``, ``fixture/``,
``igps<k>/``): the hexapod at its as-built parked base pose, the wing part rigidly on the
platform's `part_mount` site, the fork fixture at the docked target pose.

Nothing here moves anything once a run starts; the returned spec compiles into the
model whose initial state (qpos0) is the hexapod at home with the part at its parked pose.
"""

from __future__ import annotations


import mujoco
import numpy as np

from twin.cell import meshes
from twin.cell.layout import CellLayout
from twin.cell.mjcf import MODE_LIMIT, load, place_as_built, replace_mesh, set_pose
from twin.cell.wing_part import wing_part_spec
from twin.kernel.hexapod_geometry import leg_vectors
from twin.kernel.transforms import make_T, quat_wxyz_from_matrix, rotation_aligning_z, rotvec_to_matrix


# --------------------------------------------------------------------------- parts


#: Damping ratio of a leg's series spring: a bolted steel strut with preloaded bearings rings
#: little; 0.2 lets the 50 Hz mode settle in a few cycles.
LEG_DAMPING_RATIO = 0.2


def hexapod_spec(s, layout: CellLayout) -> mujoco.MjSpec:
    """The as-built hexapod: legs placed on the *true* anchors (geometric errors included)."""
    hx = s.hexapod
    spec = load("hexapod/hexapod.xml")
    true = layout.hexapod_true
    # Built in the state where every encoder reads 0 (`T_base_platform_initial`).
    T0 = layout.T_base_platform_initial
    v = leg_vectors(true, T0)
    lengths = np.linalg.norm(v, axis=1)
    half = hx.stroke_mm / 2e3
    for k in range(6):
        n = k + 1
        leg = spec.body(f"leg{n}")
        leg.pos = true.base_anchors[k]
        # Leg +z along the leg, so that the slide reads 0 at the encoder-zero length.
        leg.quat = quat_wxyz_from_matrix(rotation_aligning_z(v[k]))
        spec.site(f"leg{n}_top").pos = [0.0, 0.0, lengths[k]]
        spec.geom(f"leg{n}_rod").pos = [0.0, 0.0, lengths[k] - 0.3]
        spec.site(f"platform_anchor{n}").pos = true.platform_anchors[k]
        spec.joint(f"leg{n}_slide").range = [-half, half]
        spec.joint(f"leg{n}_slide").armature = hx.leg_armature_kg
        act = spec.actuator(f"leg{n}")
        act.set_to_pid(kp=hx.servo_stiffness_n_per_m, kv=hx.servo_damping_n_s_per_m,
                       ki=hx.servo_integral_n_per_m_s, imax=hx.leg_force_limit_n)
        act.forcelimited = True
        act.forcerange = [-hx.leg_force_limit_n, hx.leg_force_limit_n]
        spec.geom(f"leg{n}_housing").mass = 0.6 * hx.leg_mass_kg
        spec.geom(f"leg{n}_rod").mass = 0.4 * hx.leg_mass_kg
        if hx.leg_stiffness:
            # The leg's screw, nut, bearings and joints in series with the servo: a second slide
            # on the rod, which the encoder (on the servo's slide) does not see.
            k = hx.leg_stiffness
            arm = k / MODE_LIMIT**2
            spring = spec.body(f"leg{n}_rod").add_joint(name=f"leg{n}_compliance", type=mujoco.mjtJoint.mjJNT_SLIDE,
                                                        axis=[0, 0, 1], armature=arm)
            spring.stiffness = [k, 0.0, 0.0]  # MuJoCo 4: polynomial coefficients
            spring.damping = [2.0 * LEG_DAMPING_RATIO * np.sqrt(k * arm), 0.0, 0.0]
    set_pose(spec.body("platform"), T0)
    spec.geom("platform_plate").mass = hx.platform_mass_kg
    spec.site("part_mount").pos = layout.T_platform_part[:3, 3]
    # The carrier AGV fills the space from the floor to the base plane.
    deck = layout.T_world_base_true[2, 3]
    carrier = spec.geom("carrier")
    carrier.size = [carrier.size[0], carrier.size[1], deck / 2.0]
    carrier.pos = [0.0, 0.0, -deck / 2.0]
    return spec


#: Plunger tip sphere radius [m] (a ruby ball tip of Ø3 mm) and where its centre sits on the
#: rod, measured from the mounting face on the far ear's outside [m].
PLUNGER_TIP_RADIUS = 0.0015


def plunger_geometry(forks, plungers) -> dict:
    """Where a plunger's numbers come from (models/mjcf/fork_fixture/README.md).

    The plunger body sits on the far ear's outer face, z towards the lug. Reading q = tip
    travel from the retracted stop; retracted, the tip's front is `retract_clearance_mm`
    behind the ear's inner face; the nominal lug face is `clearance/2` beyond that face."""
    f, pl = forks, plungers
    t = f.ear_thickness_mm * 1e-3
    clearance = pl.retract_clearance_mm * 1e-3
    tip_centre = t - clearance - PLUNGER_TIP_RADIUS
    q_contact = clearance + f.clearance_mm * 1e-3 / 2.0
    k = pl.spring_rate_n_per_mm * 1e3
    return {"tip_centre": tip_centre, "q_contact": q_contact, "stroke": pl.stroke_mm * 1e-3,
            "stiffness": k, "springref": q_contact + pl.contact_force_n / k}


def plunger_mounts(part, forks) -> np.ndarray:
    """(4, 3) design positions of a fork's plunger mounts in the fork frame: on the far ear's
    outer face, at `forks.plunger_radius_mm` about the hole, 45° off the fork axes; each
    plunger measures along +y (the hole axis)."""
    gap = (part.lug_thickness_mm + forks.clearance_mm) * 1e-3
    y_out = gap / 2.0 + forks.ear_thickness_mm * 1e-3
    r = forks.plunger_radius_mm * 1e-3
    angles = [np.pi / 4.0 + j * np.pi / 2.0 for j in range(4)]
    return np.array([[r * np.cos(a), -y_out, r * np.sin(a)] for a in angles])


def fork_fixture_spec(s, layout: CellLayout) -> mujoco.MjSpec:
    """The fork fixture, forks at the lug positions; plungers, sleeves, cameras and the fixed
    side's iGPS receivers placed — the forks, plungers and receivers as built."""
    p, f, cam = s.part, s.forks, s.camera
    pg = plunger_geometry(s.forks, s.plungers)
    spec = load("fork_fixture/fork_fixture.xml")
    replace_mesh(spec, "ear", *meshes.ear_plate(p, f))
    gap = (p.lug_thickness_mm + f.clearance_mm) * 1e-3
    t = f.ear_thickness_mm * 1e-3
    hw = p.lug_width_mm / 2e3
    y_ear = gap / 2.0 + t / 2.0
    y_out = gap / 2.0 + t
    back = meshes.EAR_BACK
    mounts = plunger_mounts(s.part, s.forks)
    sensor = (cam.width_px * cam.pixel_um * 1e-6, cam.height_px * cam.pixel_um * 1e-6)
    as_built = layout.as_built
    fixture = spec.body("fixture")
    # thermal growth about the forks' centroid, where the fixture's wall is anchored
    anchor = layout.features.lug_holes.mean(axis=0)
    grown = lambda p: anchor + layout.thermal.fixture_scale * (p - anchor)  # noqa: E731
    for i, (point, dev) in enumerate(zip(layout.features.fixture_receivers, as_built.fixture_receivers), start=1):
        fixture.add_site(name=f"P_F{i}", pos=grown(point) + dev, group=4, size=[0.012, 0, 0], rgba=[0.1, 0.8, 0.2, 1])
    for k, centre in enumerate(layout.features.lug_holes, start=1):
        place_as_built(spec.body(f"fork{k}"), grown(centre), as_built.T_fork_dev[k - 1])
        for side, sign in (("near", 1.0), ("far", -1.0)):
            spec.geom(f"fork{k}_ear_{side}_visual").pos = [0.0, sign * y_ear, 0.0]
            ear = spec.geom(f"fork{k}_ear_{side}")
            ear.size = [(back + hw) / 2.0, t / 2.0, hw]
            ear.pos = [(hw - back) / 2.0, sign * y_ear, 0.0]
        bottom = spec.geom(f"fork{k}_bottom")
        bottom.size = [0.015, gap / 2.0, hw]
        bottom.pos = [-back + 0.015, 0.0, 0.0]
        clevis = spec.geom(f"fork{k}_clevis")
        clevis.size = [0.05, y_out, hw]
        for j in range(4):
            pos = mounts[j] + as_built.plungers[k - 1, j]
            spec.site(f"fork{k}_plunger{j + 1}").pos = pos
            spec.geom(f"fork{k}_sleeve{j + 1}").pos = pos
            name = f"fork{k}_plunger{j + 1}"
            spec.body(name).pos = pos
            tilt = as_built.plunger_tilts[k - 1, j]
            if tilt.any():  # the sleeve's bore off the ear's normal: the plunger reads along it
                spec.body(name).alt.zaxis = rotvec_to_matrix(np.array([tilt[0], 0.0, tilt[1]])) @ [0.0, 1.0, 0.0]
            joint = spec.joint(f"{name}_slide")
            joint.range = [0.0, pg["stroke"]]
            joint.stiffness = [pg["stiffness"], 0.0, 0.0]  # MuJoCo 4: polynomial coefficients
            joint.springref = pg["springref"]
            spec.geom(f"{name}_tip").pos = [0.0, 0.0, pg["tip_centre"]]
            spec.geom(f"{name}_rod").fromto = [0.0, 0.0, -0.03, 0.0, 0.0, pg["tip_centre"]]
            spec.actuator(f"{name}_air").gainprm[0] = -s.plungers.retract_force_n
        measure = spec.camera(f"fork{k}_measure")
        measure.pos = [0.0, f.camera_distance_mm * 1e-3, 0.0]
        measure.resolution = [cam.width_px, cam.height_px]
        measure.sensor_size = sensor
        measure.focal_length = [cam.focal_mm * 1e-3, cam.focal_mm * 1e-3]
        spec.geom(f"fork{k}_camera_housing").pos = [0.0, f.camera_distance_mm * 1e-3 + 0.025, 0.0]
    return spec


#: Where the docking AGV's 4 wheels stand, in the base frame [m] (inside the 1.9 × 1.6 m carrier).
WHEELS = np.array([[x, y] for x in (-0.75, 0.75) for y in (-0.6, 0.6)])
#: Damping ratio of the AGV on its wheels: polyurethane treads damp well.
WHEEL_DAMPING_RATIO = 0.2


def _add_wheel_suspension(base, agv) -> None:
    """The AGV on its wheels instead of welded: three slides and three hinges at the base's
    origin with the stiffness of 4 wheels, k_z = 4 k, roll and pitch Σ k·y², Σ k·x², lateral
    4 k_lat, yaw Σ k_lat·(x² + y²). The part's load then tilts it as the hexapod carries the
    part around, unseen by the encoders."""
    k, k_lat = agv.wheel_stiffness, agv.wheel_lateral_stiffness
    x2, y2 = (WHEELS[:, 0] ** 2).sum(), (WHEELS[:, 1] ** 2).sum()
    for name, kind, axis, stiff in (("agv_x", "slide", 0, 4 * k_lat), ("agv_y", "slide", 1, 4 * k_lat),
                                    ("agv_z", "slide", 2, 4 * k), ("agv_roll", "hinge", 0, k * y2),
                                    ("agv_pitch", "hinge", 1, k * x2), ("agv_yaw", "hinge", 2, k_lat * (x2 + y2))):
        vec = np.zeros(3)
        vec[axis] = 1.0
        arm = stiff / MODE_LIMIT**2
        j = base.add_joint(name=name, axis=vec, armature=arm,
                           type=mujoco.mjtJoint.mjJNT_SLIDE if kind == "slide" else mujoco.mjtJoint.mjJNT_HINGE)
        j.stiffness = [stiff, 0.0, 0.0]  # MuJoCo 4: polynomial coefficients
        j.damping = [2.0 * WHEEL_DAMPING_RATIO * np.sqrt(stiff * arm), 0.0, 0.0]


def transmitter_spec(height: float) -> mujoco.MjSpec:
    """One iGPS transmitter whose mast reaches the floor from `height` [m]."""
    spec = load("cell/transmitter.xml")
    mast = spec.geom("mast")
    length = max(height - 0.12, 0.05)
    mast.size = [mast.size[0], length / 2.0, 0.0]
    mast.pos = [0.0, 0.0, -0.12 - length / 2.0]
    return spec


# --------------------------------------------------------------------------- the cell


def shop_floor(s) -> mujoco.MjSpec:
    """`cell/cell.xml` sized for scenario `s`: timestep, floor, the tracker on its tripod.
    Both cells (docking and inspection) start from it."""
    spec = load("cell/cell.xml")
    spec.option.timestep = s.sim.timestep_s
    floor = spec.geom("floor")
    floor.size = [s.site.size_m[0] / 2.0, s.site.size_m[1] / 2.0, 0.05]
    spec.body("tracker").pos = s.tracker.position_m
    tripod = spec.geom("tracker_tripod")
    tz = s.tracker.position_m[2]
    tripod.size = [tripod.size[0], max(tz - 0.15, 0.05) / 2.0, 0.0]
    tripod.pos = [0.0, 0.0, -0.15 - max(tz - 0.15, 0.05) / 2.0]
    return spec


def add_obstacles(spec: mujoco.MjSpec, obstacles) -> None:
    """Obstacles block sight and views (rendered geometry, group 0) but collide with nothing."""
    for ob in obstacles:
        spec.worldbody.add_geom(name=f"obstacle/{ob.name}", type=mujoco.mjtGeom.mjGEOM_BOX,
                                size=list(ob.half_size_m), pos=list(ob.position_m), group=0,
                                contype=0, conaffinity=0, rgba=[0.55, 0.35, 0.2, 1.0])


def compose_cell(s, layout: CellLayout) -> mujoco.MjSpec:
    """The docking cell for scenario `s`, as an MjSpec (compile with `.compile()`)."""
    spec = shop_floor(s)
    # The off-screen buffer must hold a full measurement frame.
    spec.visual.global_.offwidth = max(s.camera.width_px, 640)
    spec.visual.global_.offheight = max(s.camera.height_px, 480)

    for k, tx in enumerate(s.igps.transmitters, start=1):
        T = make_T(p=np.asarray(tx.position_m) + [0.0, 0.0, layout.thermal.mast_rise_at_start(tx.position_m[2])])
        c, sn = np.cos(np.radians(tx.yaw_deg)), np.sin(np.radians(tx.yaw_deg))
        T[:3, :3] = [[c, -sn, 0.0], [sn, c, 0.0], [0.0, 0.0, 1.0]]
        frame = spec.worldbody.add_frame()
        set_pose(frame, T)
        spec.attach(transmitter_spec(tx.position_m[2]), frame=frame, prefix=f"igps{k}/")

    base_frame = spec.worldbody.add_frame()
    set_pose(base_frame, layout.T_world_base_true)
    spec.attach(hexapod_spec(s, layout), frame=base_frame, prefix="hexapod/")
    if s.agv.wheel_stiffness:
        _add_wheel_suspension(spec.body("hexapod/base"), s.agv)
    spec.attach(wing_part_spec(s, layout.features, layout.as_built, layout.thermal.part_scale), site=spec.site("hexapod/part_mount"), prefix="part/")

    fixture_frame = spec.worldbody.add_frame()
    set_pose(fixture_frame, layout.T_world_fixture_true)
    spec.attach(fork_fixture_spec(s, layout), frame=fixture_frame, prefix="fixture/")
    add_obstacles(spec, s.obstacles)
    return spec
