"""Element counts of a compiled model: what the model-count test pins."""

from __future__ import annotations

import mujoco


def model_counts(model: mujoco.MjModel) -> dict[str, int]:
    return {
        "bodies": model.nbody,
        "joints": model.njnt,
        "dofs": model.nv,
        "actuators": model.nactuator,
        "controls": model.nu,
        "equalities": model.neq,
        "cameras": model.ncam,
        "sensors": model.nsensor,
        "sites": model.nsite,
        "geoms": model.ngeom,
        "meshes": model.nmesh,
    }
