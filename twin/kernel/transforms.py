"""Poses and the one place where conventions are converted.

Pinned once, here (SPEC §8):

- `T_a_b` is a 4×4 float64 homogeneous transform, the pose of frame b in frame a:
  ``p_a = T_a_b @ p_b``. Compose by cancelling names: ``T_w_c = T_w_b @ T_b_c``.
- Rotations are active (they rotate vectors, the position-vector convention).
- The paper's pose vector ``[x, y, z, εx, εy, εz]`` uses extrinsic X-Y-Z angles,
  ``R = Rz(εz) @ Ry(εy) @ Rx(εx)`` (scipy's lower-case ``"xyz"``).
- Quaternion variables carry their order: ``quat_wxyz`` (MuJoCo), ``quat_xyzw`` (scipy,
  rerun).
- Cameras: MuJoCo looks along −Z with +Y up; OpenCV looks along +Z with +Y down. The
  two camera frames differ by a rotation of π about X (`T_MJCAM_CVCAM`).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

#: Pose of the OpenCV camera frame in the MuJoCo camera frame (rotation of π about X).
T_MJCAM_CVCAM = np.diag([1.0, -1.0, -1.0, 1.0])


def make_T(R: np.ndarray | None = None, p: np.ndarray | None = None) -> np.ndarray:
    """4×4 transform from a 3×3 rotation and a translation (either may be omitted)."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = p
    return T


def inv_T(T: np.ndarray) -> np.ndarray:
    """Inverse of a rigid transform without a general matrix inverse."""
    R = T[:3, :3]
    out = np.eye(4)
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ T[:3, 3]
    return out


def transform_points(T_a_b: np.ndarray, points_b: np.ndarray) -> np.ndarray:
    """Points (N, 3) in frame b → (N, 3) in frame a."""
    points_b = np.asarray(points_b, dtype=float)
    return points_b @ T_a_b[:3, :3].T + T_a_b[:3, 3]


def T_from_pose_vector(pose: np.ndarray) -> np.ndarray:
    """Paper's pose vector [x, y, z, εx, εy, εz] (m, rad; extrinsic X-Y-Z) → T."""
    pose = np.asarray(pose, dtype=float)
    return make_T(Rotation.from_euler("xyz", pose[3:]).as_matrix(), pose[:3])


def pose_vector_from_T(T: np.ndarray) -> np.ndarray:
    """T → paper's pose vector [x, y, z, εx, εy, εz] (m, rad; extrinsic X-Y-Z)."""
    return np.concatenate([T[:3, 3], Rotation.from_matrix(T[:3, :3]).as_euler("xyz")])


def rotvec_to_matrix(w: np.ndarray) -> np.ndarray:
    """Rotation vector → 3×3 matrix (Rodrigues). A plain-numpy twin of scipy's
    `Rotation.from_rotvec(w).as_matrix()`, ~20× cheaper per call, for control loops."""
    theta = float(np.sqrt(w @ w))
    if theta < 1e-300:
        return np.eye(3)
    k = w / theta
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(theta) * K + (1.0 - np.cos(theta)) * (K @ K)


def rotvec_from_matrix(R: np.ndarray) -> np.ndarray:
    """3×3 rotation → rotation vector [rad]."""
    return Rotation.from_matrix(R).as_rotvec()


def rotation_angle(R: np.ndarray) -> float:
    """The magnitude [rad] of a rotation: the angle of its rotation vector."""
    return float(Rotation.from_matrix(R).magnitude())


def quat_wxyz_from_matrix(R: np.ndarray) -> np.ndarray:
    """3×3 rotation → MuJoCo quaternion (w, x, y, z)."""
    x, y, z, w = Rotation.from_matrix(R).as_quat()
    return np.array([w, x, y, z])


def matrix_from_quat_wxyz(quat_wxyz: np.ndarray) -> np.ndarray:
    """MuJoCo quaternion (w, x, y, z) → 3×3 rotation."""
    w, x, y, z = quat_wxyz
    return Rotation.from_quat([x, y, z, w]).as_matrix()


def quat_xyzw_from_matrix(R: np.ndarray) -> np.ndarray:
    """3×3 rotation → scipy / rerun quaternion (x, y, z, w)."""
    return Rotation.from_matrix(R).as_quat()


def T_from_mujoco(xpos: np.ndarray, xmat: np.ndarray) -> np.ndarray:
    """MuJoCo's world position and row-major 9-vector orientation → T_world_frame."""
    return make_T(np.asarray(xmat, dtype=float).reshape(3, 3), xpos)


def rotation_aligning_z(direction: np.ndarray) -> np.ndarray:
    """A rotation whose +Z axis is `direction`, with the smallest turn from identity.

    Used to orient each hexapod leg so its slide axis (+Z) points from base to platform.
    """
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, d)
    s = np.linalg.norm(axis)
    if s < 1e-15:
        return np.eye(3) if d[2] > 0 else Rotation.from_rotvec([np.pi, 0, 0]).as_matrix()
    return Rotation.from_rotvec(axis / s * np.arctan2(s, d @ z)).as_matrix()


def pose_error(T_ref: np.ndarray, T: np.ndarray) -> tuple[float, float]:
    """Distance (m) and rotation angle (rad) between two poses."""
    dp = float(np.linalg.norm(T[:3, 3] - T_ref[:3, 3]))
    dR = T_ref[:3, :3].T @ T[:3, :3]
    return dp, float(np.linalg.norm(Rotation.from_matrix(dR).as_rotvec()))


def interpolate_T(T0: np.ndarray, T1: np.ndarray, s: float) -> np.ndarray:
    """The pose a fraction `s` of the way from T0 to T1: position linearly, rotation about
    the single axis that takes R0 to R1 (both in the frame T0 and T1 are given in)."""
    w = Rotation.from_matrix(T1[:3, :3] @ T0[:3, :3].T).as_rotvec()
    return make_T(Rotation.from_rotvec(s * w).as_matrix() @ T0[:3, :3], T0[:3, 3] + s * (T1[:3, 3] - T0[:3, 3]))


# --------------------------------------------------------------------------- units
# Scenario keys carry their unit in the name (`clearance_mm`); everything inside is SI.
# `SI_UNITS` is how a key's unit suffix becomes SI: (key suffix, SI-name suffix, scale).
# The scenario's SI accessors (`forks.clearance` [m] for `forks.clearance_mm`,
# `agv.stopping_error_rad` for `agv.stopping_error_deg`) use it.

#: One second of arc [rad].
ARCSEC = np.pi / (180.0 * 3600.0)

SI_UNITS = (
    ("_ppm_per_k", "_per_k", 1e-6),
    ("_k_per_h", "_k_per_s", 1.0 / 3600.0),
    ("_um_per_m", "_per_m", 1e-6),
    ("_n_per_mm", "", 1e3),
    ("_n_per_um", "", 1e6),
    ("_mm_s3", "", 1e-3),
    ("_mm_s2", "", 1e-3),
    ("_mm_s", "", 1e-3),
    ("_um_s", "", 1e-6),
    ("_ppm", "", 1e-6),
    ("_mm", "", 1e-3),
    ("_um", "", 1e-6),
    ("_deg", "_rad", "radians"),
    ("_arcsec", "_rad", ARCSEC),
)


def to_si(value, scale):
    """A scenario value (number or tuple) in SI: `scale` from `SI_UNITS`."""
    if scale == "radians":
        return np.radians(value) if isinstance(value, (int, float)) else np.radians(np.asarray(value, float))
    return value * scale if isinstance(value, (int, float)) else np.asarray(value, float) * scale
