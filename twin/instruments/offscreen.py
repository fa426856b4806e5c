"""Off-screen render targets that outlive a model: one per window size and set of render
assets, kept for the process.

Every trial compiles its own as-built model, but the models of one scenario share their
render assets (meshes, textures, height fields: the as-built deviations move bodies and
sites, not vertices). A GL context and its `MjrContext` cost 0.2–0.3 s to create on these
machines (FINDINGS: 65–270 ms, spikes near 1 s), once per trial before; they are now made once
per worker and reused by every model whose assets match, byte for byte. The scene is
rebuilt from the model and data it is given at every frame (`mjv_updateScene`), so nothing
of an earlier model is drawn.
"""

from __future__ import annotations

import atexit
import hashlib

import mujoco
import numpy as np
from mujoco.rendering.classic import gl_context

#: maxgeom of the scene, as `mujoco.Renderer` sizes it
MAX_GEOM = 10000


def assets_key(model: mujoco.MjModel) -> str:
    """What an `MjrContext` holds of a model: its meshes, textures, height fields, skins,
    flexes and the off-screen buffer size. Two models with one key render alike."""
    h = hashlib.sha1()
    for a in (model.mesh_vert, model.mesh_face, model.mesh_normal, model.mesh_texcoord, model.tex_data,
              model.hfield_data, np.array([model.nskin, model.nflex, model.ntex, model.nmesh,
                                           model.vis.global_.offwidth, model.vis.global_.offheight,
                                           model.vis.quality.shadowsize, model.vis.quality.offsamples])):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


class Target:
    """A GL context, its MuJoCo render context and a scene, for images of one size."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int):
        self.width, self.height = width, height
        self.gl = gl_context.GLContext(width, height) if gl_context.GLContext is not None else None
        if self.gl is not None:
            self.gl.make_current()
        self.context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150.value)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self.context)
        self.scene = mujoco.MjvScene(model, maxgeom=MAX_GEOM)
        self.option = mujoco.MjvOption()
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self.rect = mujoco.MjrRect(0, 0, width, height)

    def update(self, model: mujoco.MjModel, data: mujoco.MjData, camera: int) -> mujoco.MjvScene:
        """The scene of `data` seen by fixed camera `camera`; its frustum may be edited before `read`."""
        self.camera.fixedcamid = camera
        mujoco.mjv_updateScene(model, data, self.option, None, self.camera, mujoco.mjtCatBit.mjCAT_ALL.value,
                               self.scene)
        return self.scene

    def read(self) -> np.ndarray:
        """Render the scene and read it back: (height, width, 3) uint8, top row first."""
        if self.gl is not None:
            self.gl.make_current()
        rgb = np.empty((self.height, self.width, 3), np.uint8)
        mujoco.mjr_render(self.rect, self.scene, self.context)
        mujoco.mjr_readPixels(rgb, None, self.rect, self.context)
        return np.flipud(rgb)

    def free(self) -> None:
        if self.context is not None:
            self.context.free()
            self.context = None
        if self.gl is not None:
            self.gl.free()
            self.gl = None


_TARGETS: dict[tuple, Target] = {}
_MADE = [0]   # targets made in this process, ever (a GL context once made leaves state behind)


def has_rendered() -> bool:
    """Whether this process has made a GL context: from then on a forked child would inherit
    the GL and EGL state (its locks, its display) and may hang on it."""
    return _MADE[0] > 0


def target(model: mujoco.MjModel, width: int, height: int) -> Target:
    """The process's render target for this model's assets at width × height."""
    if width > model.vis.global_.offwidth or height > model.vis.global_.offheight:
        raise ValueError(f"a {width}×{height} image exceeds the model's off-screen buffer")
    key = (assets_key(model), width, height)
    if key not in _TARGETS:
        if len(_TARGETS) >= 4:   # another scenario's assets: the old ones are not coming back
            free_all()
        _TARGETS[key] = Target(model, width, height)
        _MADE[0] += 1
    return _TARGETS[key]


@atexit.register
def free_all() -> None:
    """Free every target (contexts first, then their GL): also at exit, in that order."""
    while _TARGETS:
        _TARGETS.popitem()[1].free()
