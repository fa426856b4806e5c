"""Off-screen rendering of the composed cell (`twin snapshot`).

EGL works headless on these machines (Mesa llvmpipe); it is chosen here, before MuJoCo
creates a GL context, unless the user already set MUJOCO_GL.
"""

from __future__ import annotations

import mujoco
import numpy as np

from twin.kernel.errors import TwinError

#: A free camera framing the whole docking cell, for when no named camera is asked for.
OVERVIEW = "overview"


def camera_names(model: mujoco.MjModel) -> list[str]:
    return [OVERVIEW] + [model.camera(i).name for i in range(model.ncam)]


def render(model: mujoco.MjModel, data: mujoco.MjData, camera: str, *,
           width: int | None = None, height: int | None = None) -> np.ndarray:
    """RGB image (H, W, 3) uint8 from a named camera, or the `overview` free camera.

    A named camera renders at its own resolution unless width/height are given.
    """
    names = camera_names(model)
    if camera not in names:
        raise TwinError(f"unknown camera '{camera}' (valid: {', '.join(names)})")
    if camera == OVERVIEW:
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.lookat[:] = [0.5, 0.0, 1.5]
        cam.distance, cam.azimuth, cam.elevation = 9.0, -120.0, -25.0
        w, h = width or 1280, height or 960
    else:
        cam = camera
        res = model.cam_resolution[model.camera(camera).id]
        w, h = width or int(res[0]), height or int(res[1])
    w = min(w, model.vis.global_.offwidth)
    h = min(h, model.vis.global_.offheight)
    with mujoco.Renderer(model, height=h, width=w) as renderer:
        renderer.update_scene(data, camera=cam)
        return renderer.render().copy()
