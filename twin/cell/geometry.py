"""What a recording needs to draw the model, read once from MuJoCo (issue 16): the body tree,
every visible geom (groups 0–2, MuJoCo's viewer's default; 3–5 are collision proxies and
helpers) with its local pose, shape and colour, and every camera with its intrinsics. Plain
arrays: `twin.record.scene` formats them without knowing MuJoCo."""

from __future__ import annotations

import dataclasses
import re

import mujoco
import numpy as np

from twin.kernel.transforms import quat_xyzw_from_matrix

VISIBLE_GROUPS = (0, 1, 2)
_KINDS = {int(mujoco.mjtGeom.mjGEOM_BOX): "box", int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere",
          int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): "ellipsoid", int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule",
          int(mujoco.mjtGeom.mjGEOM_CYLINDER): "cylinder", int(mujoco.mjtGeom.mjGEOM_MESH): "mesh"}


@dataclasses.dataclass(frozen=True)
class Geom:
    body: int
    name: str
    kind: str                  # box, sphere, ellipsoid, capsule, cylinder, mesh
    size: np.ndarray           # MuJoCo's geom_size (half sizes; radius, half length)
    pos: np.ndarray            # in its body
    quat_xyzw: np.ndarray
    rgba: tuple[int, int, int, int]
    vertices: np.ndarray | None = None
    faces: np.ndarray | None = None


@dataclasses.dataclass(frozen=True)
class Camera:
    body: int
    name: str
    pos: np.ndarray
    quat_xyzw: np.ndarray      # MuJoCo's camera frame: looking along −z, y up
    fovy_deg: float
    resolution: tuple[int, int]


@dataclasses.dataclass(frozen=True)
class ModelGeometry:
    bodies: list[str]          # entity-safe names, world first
    parents: np.ndarray        # each body's parent
    moving: np.ndarray         # the bodies that can move (a joint or a mocap up their chain)
    geoms: list[Geom]
    cameras: list[Camera]


def _safe(name: str | None, fallback: str) -> str:
    return re.sub(r"[^A-Za-z0-9_\-]", "_", name or fallback)


def _quat(q_wxyz) -> np.ndarray:
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, np.asarray(q_wxyz, float))
    return quat_xyzw_from_matrix(R.reshape(3, 3))


def describe(model: mujoco.MjModel) -> ModelGeometry:
    m = model
    name = lambda kind, i, fb: _safe(mujoco.mj_id2name(m, kind, i), f"{fb}{i}")  # noqa: E731
    bodies = ["world"] + [name(mujoco.mjtObj.mjOBJ_BODY, b, "body") for b in range(1, m.nbody)]
    moving = np.zeros(m.nbody, bool)
    for b in range(1, m.nbody):  # parents come before their children
        moving[b] = moving[m.body_parentid[b]] or m.body_jntnum[b] > 0 or m.body_mocapid[b] >= 0
    geoms = []
    for g in range(m.ngeom):
        kind = _KINDS.get(int(m.geom_type[g]))
        if m.geom_group[g] not in VISIBLE_GROUPS or kind is None:  # planes: the viewer's grid
            continue
        rgba = m.geom_rgba[g]
        if m.geom_matid[g] >= 0 and np.allclose(rgba, [0.5, 0.5, 0.5, 1.0]):
            rgba = m.mat_rgba[m.geom_matid[g]]
        verts = faces = None
        if kind == "mesh":
            i = m.geom_dataid[g]
            verts = m.mesh_vert[m.mesh_vertadr[i]:m.mesh_vertadr[i] + m.mesh_vertnum[i]].copy()
            faces = m.mesh_face[m.mesh_faceadr[i]:m.mesh_faceadr[i] + m.mesh_facenum[i]].copy()
        geoms.append(Geom(int(m.geom_bodyid[g]), name(mujoco.mjtObj.mjOBJ_GEOM, g, "geom"), kind,
                          m.geom_size[g].copy(), m.geom_pos[g].copy(), _quat(m.geom_quat[g]),
                          tuple(int(round(255 * c)) for c in rgba), verts, faces))
    cameras = []
    for c in range(m.ncam):
        res = tuple(int(v) for v in m.cam_resolution[c]) if m.cam_resolution[c].min() > 0 else (640, 480)
        cameras.append(Camera(int(m.cam_bodyid[c]), mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_CAMERA, c) or f"camera{c}",
                              m.cam_pos[c].copy(), _quat(m.cam_quat[c]), float(m.cam_fovy[c]), res))
    return ModelGeometry(bodies, m.body_parentid.copy(), np.flatnonzero(moving), geoms, cameras)
