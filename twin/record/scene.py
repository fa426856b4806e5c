"""The whole model in a recording, as MuJoCo's own viewer would show it (issue 16).

Every visible geom (`twin.cell.geometry`) is logged once, static, under its body's entity path;
the paths follow the body tree (`cell/world/<body>/<child>/…`), so each body carries its pose
relative to its parent, and each camera is a pinhole frustum with its intrinsics (its images go
to the same entity). The bodies that can move have their poses buffered at every `record` and
sent as columns at the end: one `log` per pose and body would cost far more (FINDINGS)."""

from __future__ import annotations

import re

import numpy as np
import rerun as rr
from scipy.spatial.transform import Rotation

from twin.kernel.transforms import inv_T, make_T, quat_xyzw_from_matrix

#: Where the cell's tree starts (the model's world body).
ROOT = "cell/world"


class Scene:
    """Entity paths of a model's bodies (a `twin.cell.geometry.ModelGeometry`); static geometry
    once, poses over time."""

    def __init__(self, geometry):
        self.g = geometry
        self.paths = [ROOT]
        for b in range(1, len(geometry.bodies)):
            self.paths.append(f"{self.paths[geometry.parents[b]]}/{geometry.bodies[b]}")
        self._cams = {c.name: c for c in geometry.cameras}
        self._times: list[float] = []
        self._poses: list[np.ndarray] = []   # (moving, 7): translation, quaternion xyzw

    def camera_path(self, name: str) -> str:
        """The entity of a camera (its pinhole; its images go there too)."""
        c = self._cams[name]
        return f"{self.paths[c.body]}/{re.sub(r'[^A-Za-z0-9_-]', '_', c.name)}"

    def log_static(self, rec: rr.RecordingStream, xpos: np.ndarray, xmat: np.ndarray) -> None:
        """Every body's pose relative to its parent now (static for the fixed ones; at the
        current time for the moving ones, since static data would hide their later poses),
        every visible geom under its body, every camera's frustum."""
        rec.log(ROOT, rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        moving = set(self.g.moving.tolist())
        for b in range(1, len(self.paths)):
            T = self._relative(xpos, xmat, b)
            rec.log(self.paths[b], rr.Transform3D(translation=T[:3, 3], quaternion=quat_xyzw_from_matrix(T[:3, :3])),
                    static=b not in moving)
        for geom in self.g.geoms:
            path = f"{self.paths[geom.body]}/{geom.name}"
            rec.log(path, rr.Transform3D(translation=geom.pos, quaternion=geom.quat_xyzw), static=True)
            rec.log(path, _shape(geom), static=True)
        for c in self.g.cameras:  # MuJoCo looks along −z with y up: right-up-back
            w, h = c.resolution
            path = self.camera_path(c.name)
            rec.log(path, rr.Transform3D(translation=c.pos, quaternion=c.quat_xyzw), static=True)
            rec.log(path, rr.Pinhole(focal_length=float(0.5 * h / np.tan(np.radians(c.fovy_deg) / 2.0)), width=w, height=h,
                                     camera_xyz=rr.ViewCoordinates.RUB, image_plane_distance=0.1), static=True)

    def _relative(self, xpos: np.ndarray, xmat: np.ndarray, b: int) -> np.ndarray:
        p = self.g.parents[b]
        return inv_T(make_T(xmat[p].reshape(3, 3), xpos[p])) @ make_T(xmat[b].reshape(3, 3), xpos[b])

    def record(self, t: float, xpos: np.ndarray, xmat: np.ndarray) -> None:
        """Buffer the bodies' world poses at simulated time t (turned into poses relative to
        their parents, all frames at once, when flushed)."""
        self._times.append(t)
        self._poses.append((xpos.copy(), xmat.copy()))

    def flush(self, rec: rr.RecordingStream) -> None:
        if not self._times:
            return
        moving = np.asarray(self.g.moving, int)
        parents = np.asarray([self.g.parents[b] for b in self.g.moving], int)
        X = np.array([p for p, _ in self._poses])                        # (frames, bodies, 3)
        M = np.array([m for _, m in self._poses]).reshape(len(X), -1, 3, 3)
        Rp, Rb = M[:, parents], M[:, moving]
        # T_parent⁻¹ T_body: Rpᵀ Rb, Rpᵀ (xb − xp); every frame's quaternions in one call
        R = np.einsum("fnji,fnjk->fnik", Rp, Rb)
        t_rel = np.einsum("fnji,fnj->fni", Rp, X[:, moving] - X[:, parents])
        q = Rotation.from_matrix(R.reshape(-1, 3, 3)).as_quat().reshape(len(X), len(moving), 4)
        for i, b in enumerate(self.g.moving):
            rec.send_columns(self.paths[b], indexes=[rr.TimeColumn("sim_time", duration=self._times)],
                             columns=rr.Transform3D.columns(translation=t_rel[:, i], quaternion=q[:, i]))
        self._times.clear()
        self._poses.clear()


def _shape(g):
    colour, s = [g.rgba], g.size
    if g.kind == "box":
        return rr.Boxes3D(half_sizes=[s], colors=colour, fill_mode="solid")
    if g.kind == "sphere":
        return rr.Ellipsoids3D(half_sizes=[[s[0]] * 3], colors=colour, fill_mode="solid")
    if g.kind == "ellipsoid":
        return rr.Ellipsoids3D(half_sizes=[s], colors=colour, fill_mode="solid")
    if g.kind == "capsule":  # MuJoCo's is centred on its z axis; rerun's starts at the origin
        return rr.Capsules3D(lengths=[2 * s[1]], radii=[s[0]], translations=[[0, 0, -s[1]]], colors=colour)
    if g.kind == "cylinder":
        return rr.Cylinders3D(lengths=[2 * s[1]], radii=[s[0]], colors=colour, fill_mode="solid")
    return rr.Mesh3D(vertex_positions=g.vertices, triangle_indices=g.faces, albedo_factor=colour[0])
