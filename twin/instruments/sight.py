"""Line of sight through the real geometry, by MuJoCo's ray casting (one place for all).

A target is seen from a point when the first surface hit along the ray lies no nearer
than the target itself, less `tolerance` (the target's own housing: a receiver or an SMR is
itself geometry). Collision proxies (geom group 3) and site/debug groups are not
obstacles; what is rendered (groups 0–2) is.
"""

from __future__ import annotations

import mujoco
import numpy as np

#: Geom groups that block a beam: 0–2 (rendered geometry); 3 = collision proxies, 4–5 = debug.
OBSTACLE_GROUPS = np.array([1, 1, 1, 0, 0, 0], dtype=np.uint8)


def clear(model: mujoco.MjModel, data: mujoco.MjData, origin: np.ndarray, targets: np.ndarray,
          *, exclude_body: int = -1, tolerance: float = 1e-3) -> np.ndarray:
    """(n,) bool: whether each target (n, 3) is in line of sight from `origin`."""
    targets = np.atleast_2d(np.asarray(targets, float))
    vec = targets - origin
    dist = np.linalg.norm(vec, axis=1)
    n = len(targets)
    hit = np.empty(n)
    geomid = np.empty(n, np.int32)
    mujoco.mj_multiRay(model, data, np.asarray(origin, float), (vec / dist[:, None]).ravel(),
                       OBSTACLE_GROUPS, True, exclude_body, geomid, hit, None, n, float(dist.max() + 1.0))
    return (hit < 0) | (hit >= dist - tolerance)
