"""Back-projection of an image point to 3-D with a calibrated camera (SPEC §4.5, eq. 12).

OpenCV conventions throughout: the camera looks along +Z, +Y down, and pixel (0, 0) is the
centre of the top-left pixel. `K` is the 3×3 intrinsic matrix. A single camera gives a ray;
the depth comes from what is known: the working distance, or the plane the hole lies in.
"""

from __future__ import annotations

import numpy as np

from twin.kernel.errors import SolverError
from twin.kernel.transforms import transform_points


def intrinsics(width_px: int, height_px: int, pixel_m: float, focal_m: float) -> np.ndarray:
    """Pinhole K of an ideal camera: square pixels, principal point at the image centre
    ((w − 1)/2, (h − 1)/2 in the pixel-centre convention)."""
    f = focal_m / pixel_m
    return np.array([[f, 0.0, (width_px - 1) / 2.0], [0.0, f, (height_px - 1) / 2.0], [0.0, 0.0, 1.0]])


def scaled_intrinsics(K: np.ndarray, factor: float) -> np.ndarray:
    """K of the same camera rendered with every pixel dimension multiplied by `factor`."""
    S = np.diag([factor, factor, 1.0])
    K2 = S @ K
    # pixel-centre convention: u' + 0.5 = factor (u + 0.5)
    K2[0, 2] = factor * (K[0, 2] + 0.5) - 0.5
    K2[1, 2] = factor * (K[1, 2] + 0.5) - 0.5
    return K2


def project(K: np.ndarray, points_cam: np.ndarray) -> np.ndarray:
    """Pixels (n, 2) of points (n, 3) in the OpenCV camera frame."""
    p = np.asarray(points_cam, float).reshape(-1, 3)
    if np.any(p[:, 2] <= 0):
        raise SolverError("a point is behind the camera")
    uvw = p @ K.T
    return uvw[:, :2] / uvw[:, 2:3]


def pixel_rays(K: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Ray directions (n, 3) with z = 1 in the camera frame through pixels (n, 2)."""
    uv = np.asarray(uv, float).reshape(-1, 2)
    return np.column_stack([uv, np.ones(len(uv))]) @ np.linalg.inv(K).T


def back_project_depth(K: np.ndarray, uv: np.ndarray, depth: float) -> np.ndarray:
    """Points (n, 3) in the camera frame at z = `depth` [m] (the paper's known working distance)."""
    return pixel_rays(K, uv) * depth


def back_project_plane(K: np.ndarray, uv: np.ndarray, T_frame_cam: np.ndarray,
                       plane_point: np.ndarray, plane_normal: np.ndarray) -> np.ndarray:
    """Points (n, 3) in `frame` where the pixel rays meet a plane given in `frame`: exact for
    a hole centre lying in a known face plane, whatever the camera's tilt."""
    rays = pixel_rays(K, uv) @ T_frame_cam[:3, :3].T
    origin = T_frame_cam[:3, 3]
    n = np.asarray(plane_normal, float)
    denom = rays @ n
    if np.any(np.abs(denom) < 1e-12):
        raise SolverError("a camera ray is parallel to the hole plane")
    s = ((np.asarray(plane_point, float) - origin) @ n) / denom
    if np.any(s <= 0):
        raise SolverError("the hole plane is behind the camera")
    return origin + s[:, None] * rays


def to_frame(T_frame_cam: np.ndarray, points_cam: np.ndarray) -> np.ndarray:
    """Eq. 12: ^G P = ^G R ^C P + ^G T, with the calibrated (never the true) camera pose."""
    return transform_points(T_frame_cam, points_cam)


def undistort_points(points: np.ndarray, K: np.ndarray, dist: np.ndarray) -> np.ndarray:
    """Pixel points (n, 2) of a distorted image → where the pinhole camera (K) would have seen
    them, through the Brown–Conrady coefficients `dist` (k1, k2, p1, p2; OpenCV's model)."""
    import cv2

    p = np.asarray(points, float).reshape(-1, 1, 2)
    out = cv2.undistortImagePoints(p, np.asarray(K, float), np.asarray(dist, float),
                                   (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 20, 1e-9))
    return out.reshape(-1, 2)
