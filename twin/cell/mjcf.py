"""Loading the parts' MJCF and writing into their specs: what every part's builder shares."""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import numpy as np

from twin.kernel.errors import ModelError
from twin.kernel.transforms import quat_wxyz_from_matrix


def models_dir() -> Path:
    """models/mjcf: `TWIN_MODELS` if set, else beside the package in the source tree."""
    env = os.environ.get("TWIN_MODELS")
    path = Path(env) if env else Path(__file__).resolve().parents[2] / "models" / "mjcf"
    if not (path / "cell" / "cell.xml").is_file():
        raise ModelError(f"MJCF models not found at {path} (install with `pip install -e .` "
                         "from the repository, or set TWIN_MODELS)")
    return path


def load(relative: str) -> mujoco.MjSpec:
    return mujoco.MjSpec.from_file(str(models_dir() / relative))


def set_pose(element, T: np.ndarray) -> None:
    element.pos = T[:3, 3]
    element.quat = quat_wxyz_from_matrix(T[:3, :3])


def replace_mesh(spec: mujoco.MjSpec, name: str, vertices: np.ndarray, faces: np.ndarray) -> None:
    mesh = spec.mesh(name)
    mesh.file = ""
    mesh.uservert = vertices.ravel().tolist()
    mesh.userface = faces.ravel().tolist()


def place_as_built(body, design_pos: np.ndarray, T_dev: np.ndarray) -> None:
    """A body at its design position moved by its as-built deviation (in its own frame)."""
    body.pos = design_pos + T_dev[:3, 3]
    if not np.array_equal(T_dev[:3, :3], np.eye(3)):
        body.quat = quat_wxyz_from_matrix(T_dev[:3, :3])


#: Compliant joints (the wing's hinges, the legs' series springs) ring at this angular frequency
#: [rad/s] (50 Hz) or below: an armature slows their real 200–600 Hz modes until the 1 ms step
#: integrates them (the leg slides need the same, FINDINGS). Statics — a sag, a leg's
#: deflection under load — do not depend on it; only the ringing does.
MODE_LIMIT = 2.0 * np.pi * 50.0
