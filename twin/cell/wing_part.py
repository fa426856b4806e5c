"""The moving part's spec: the wing part on its fixture, its lugs and feature points placed
(as built, and grown with the shop's temperature), its halves hinged when it is a beam, and its
shape from the parametric boxes or from a CAD mesh."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from twin.cell import meshes
from twin.cell.mjcf import MODE_LIMIT, load, place_as_built, replace_mesh
from twin.kernel.errors import ModelError


#: Half-width of the part's fixture [m]: the wing's root and tip halves hinge at its edges.
FIXTURE_HALF_WIDTH = 0.45


def _wing_halves(p) -> dict[str, tuple[np.ndarray, float]]:
    """Each hinged half of the wing box: its hinge (body origin) in the part frame and its
    length [m]."""
    z_mid = p.height_m - p.wing_thickness_m / 2.0
    length = p.span_m / 2.0 - FIXTURE_HALF_WIDTH
    return {"root_half": (np.array([-FIXTURE_HALF_WIDTH, 0.0, z_mid]), length),
            "tip_half": (np.array([FIXTURE_HALF_WIDTH, 0.0, z_mid]), length)}


def _carrier(point: np.ndarray) -> str:
    """Which body of the part carries a feature at `point` (part frame)."""
    if point[0] < -FIXTURE_HALF_WIDTH:
        return "root_half"
    return "tip_half" if point[0] > FIXTURE_HALF_WIDTH else "part"


def _add_beam_hinges(spec: mujoco.MjSpec, p) -> None:
    """Root and tip halves hinged to the centre: bending about the chord (y), in-plane about z,
    torsion about the span (x). A half of length L on a hinge of stiffness k = 4 EI / L sags at
    its end as a uniformly loaded cantilever, wL⁴ / 8EI; torsion k = GJ / L."""
    wing_mass = p.wing_mass_fraction * p.mass_kg
    for name, (_, L) in _wing_halves(p).items():
        body = spec.body(name)
        m = wing_mass * L / p.span_m
        inertia = {"y": m * L**2 / 3.0, "z": m * L**2 / 3.0, "x": m * (p.chord_m**2 + p.wing_thickness_m**2) / 12.0}
        k = {"y": 4.0 * p.bending_stiffness_n_m2 / L, "z": 4.0 * p.in_plane_stiffness_n_m2 / L,
             "x": p.torsional_stiffness_n_m2 / L}
        for axis, vec in (("y", [0, 1, 0]), ("z", [0, 0, 1]), ("x", [1, 0, 0])):
            j = body.add_joint(name=f"{name}_{axis}", type=mujoco.mjtJoint.mjJNT_HINGE, axis=vec)
            armature = max(0.0, k[axis] / MODE_LIMIT**2 - inertia[axis])
            j.armature = armature
            j.stiffness = [k[axis], 0.0, 0.0]  # MuJoCo 4: polynomial coefficients
            j.damping = [2.0 * p.damping_ratio * np.sqrt(k[axis] * (inertia[axis] + armature)), 0.0, 0.0]


def wing_part_spec(s, features, as_built, scale: float = 1.0) -> mujoco.MjSpec:
    """The wing part with the scenario's sizes, masses, lugs and feature points, the lugs and
    receivers as built, every feature's place scaled about the mounting face by the part's
    thermal growth `scale` (the plates' own µm-scale growth is left out); its halves hinged
    when `part.structure` is "beam". `features`: the layout's feature points (part frame)."""
    p = s.part
    spec = load("wing_part/wing_part.xml")
    fixture_h = p.height_m - p.wing_thickness_m
    fixture = spec.geom("fixture")
    fixture.size = [FIXTURE_HALF_WIDTH, FIXTURE_HALF_WIDTH, fixture_h / 2.0]
    fixture.pos = [0.0, 0.0, fixture_h / 2.0]
    fixture.mass = (1.0 - p.wing_mass_fraction) * p.mass_kg
    wing_mass = p.wing_mass_fraction * p.mass_kg
    half_t, half_c = p.wing_thickness_m / 2.0, p.chord_m / 2.0
    centre = spec.geom("wing_centre")
    centre.size = [FIXTURE_HALF_WIDTH, half_c, half_t]
    centre.pos = [0.0, 0.0, p.height_m - half_t]
    centre.mass = wing_mass * 2.0 * FIXTURE_HALF_WIDTH / p.span_m
    origins = {"part": np.zeros(3)}
    for name, (hinge, L) in _wing_halves(p).items():
        origins[name] = hinge
        spec.body(name).pos = hinge
        geom = spec.geom("wing_root" if name == "root_half" else "wing_tip")
        geom.size = [L / 2.0, half_c, half_t]
        geom.pos = [np.sign(hinge[0]) * L / 2.0, 0.0, 0.0]
        geom.mass = wing_mass * L / p.span_m
    if p.structure == "beam":
        _add_beam_hinges(spec, p)
    replace_mesh(spec, "lug", *meshes.lug_plate(p))
    hw, reach, t = p.lug_width_mm / 2e3, p.lug_reach_mm * 1e-3, p.lug_thickness_mm * 1e-3
    steel = 7850.0  # kg/m³
    for k, centre in enumerate(features.lug_holes, start=1):
        if _carrier(centre) != "root_half":
            raise ModelError(f"part.*: lug {k} at x = {centre[0]:.3f} m is not on the wing's root half "
                             f"(x < {-FIXTURE_HALF_WIDTH} m), where wing_part.xml carries the lugs")
        local = scale * centre - origins["root_half"]
        place_as_built(spec.body(f"lug{k}"), local, as_built.T_lug_dev[k - 1])
        box = spec.geom(f"lug{k}_collision")
        box.size = [(reach + hw) / 2.0, t / 2.0, hw]
        box.pos = [(reach - hw) / 2.0, 0.0, 0.0]
        box.mass = steel * (reach + hw) * t * 2.0 * hw
    mounts = {f"P_A{i}": d for i, d in enumerate(as_built.receivers, start=1)}
    for name, point in features.named().items():
        if not name.startswith("P_R"):  # P_R sites sit at their lug body's origin
            site, body = spec.site(name), _carrier(point)
            if site.parent.name != body:   # a point from a file: onto the body that carries it
                size, rgba, group = site.size.copy(), site.rgba.copy(), site.group
                spec.delete(site)
                site = spec.body(body).add_site(name=name, size=size, rgba=rgba, group=group)
            site.pos = scale * point + mounts.get(name, 0.0) - origins[body]
    if p.shape_file:
        _shape_from_mesh(spec, p)
    return spec


#: The parametric part's visual boxes, which a shape from CAD replaces.
PARAMETRIC_SHAPE = ("fixture", "wing_centre", "wing_root", "wing_tip")


def _shape_from_mesh(spec: mujoco.MjSpec, p) -> None:
    """The part's shape from its CAD mesh (mm, CAD frame): a visual geom that the iGPS beams,
    the tracker and the cameras see. The parametric boxes keep the part's mass and inertia
    (and the beam's halves) but leave the view: they move to a group nothing renders or
    ray-casts."""
    spec.add_mesh(name="part_shape", file=str(Path(p.shape_file).resolve()), scale=[1e-3] * 3,
                  inertia=mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL)
    spec.body("part").add_geom(name="part_shape", type=mujoco.mjtGeom.mjGEOM_MESH, meshname="part_shape",
                               pos=-np.asarray(p.mount_mm, float) * 1e-3, contype=0, conaffinity=0, group=2,
                               density=0.0, material="skin")
    for name in PARAMETRIC_SHAPE:
        spec.geom(name).group = 5
