"""Where a lug sits in its fork, from its fork's 4 plungers and measurement camera (docking
paper §3.2, SPEC §4.4–4.6), and the predicted uncertainty of that estimate (issue 14).

`estimate`: the plunger contacts give the lug's near-face plane (α, γ and its offset along the
hole axis), the camera's hole centre is back-projected onto that plane and moved to the lug's
mid-plane: the hole centre's offset (Δa, Δb, Δc) from the fork's, in the fork's axes.
`covariance`: first order, by finite differences of `estimate` itself, from each input's 1σ —
the plungers' readings, the hole centre in the image, the camera's calibrated pose and
principal point."""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.solvers import monocular, plane_angles
from twin.kernel.transforms import make_T, rotvec_to_matrix

#: The estimate's components: α, γ [rad], Δa, Δb, Δc [m].
KEYS = ("alpha", "gamma", "da", "db", "dc")


@dataclasses.dataclass(frozen=True)
class ForkGeometry:
    """What the design says about one fork (fork axes R_world_fork, hole centre in world)."""

    mounts: np.ndarray        # (4, 3) plunger mounts, fork frame
    axis: np.ndarray          # (3,) the plungers' measuring axis, fork frame
    zero_reach: float         # tip front from the mount at reading 0 [m]
    half_thickness: float     # the lug's [m]
    R_world_fork: np.ndarray
    origin: np.ndarray        # the fork's hole centre, world


@dataclasses.dataclass(frozen=True)
class LugInFork:
    alpha: float
    gamma: float
    delta: np.ndarray         # (Δa, Δb, Δc) in the fork's axes [m]
    centre_world: np.ndarray  # the lug's mid-plane hole centre, world

    def vector(self) -> np.ndarray:
        return np.r_[self.alpha, self.gamma, self.delta]


def estimate(travel: np.ndarray, centre_px: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray,
             g: ForkGeometry) -> LugInFork:
    contacts = plane_angles.contact_points(g.mounts, g.axis, g.zero_reach, travel)
    face = plane_angles.face_angles(contacts, nominal_offset=-g.half_thickness)
    # the lug's near face, as the plungers see it: through (0, offset + t/2, 0), normal n2
    n2_world = g.R_world_fork @ face.normal
    plane_pt = g.origin + g.R_world_fork @ np.array([0.0, face.offset + g.half_thickness, 0.0])
    near = monocular.back_project_plane(K, np.asarray(centre_px, float)[None], T_world_cam, plane_pt, n2_world)[0]
    centre = near - g.half_thickness * n2_world  # mid-plane hole centre
    return LugInFork(face.alpha, face.gamma, g.R_world_fork.T @ (centre - g.origin), centre)


@dataclasses.dataclass(frozen=True)
class Sources:
    """1σ of each input (SI; pixels for the image)."""

    travel: float             # each plunger reading, averaged [m]
    centre_px: float          # the hole centre in the image, per axis [px]
    cam_position: float       # the camera's calibrated position, per axis [m]
    cam_angle: float          # its calibrated orientation, per axis [rad]
    principal_px: float       # its calibrated principal point, per axis [px]


def covariance(travel: np.ndarray, centre_px: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray,
               g: ForkGeometry, s: Sources) -> np.ndarray:
    """(5, 5) covariance of (α, γ, Δa, Δb, Δc) from the inputs' 1σ."""
    x0 = estimate(travel, centre_px, K, T_world_cam, g).vector()
    cols, sig = [], []

    def add(x, h, sigma):
        cols.append((x - x0) / h)
        sig.append(sigma)

    h = 1e-7
    for j in range(len(travel)):
        t = np.array(travel, float)
        t[j] += h
        add(estimate(t, centre_px, K, T_world_cam, g).vector(), h, s.travel)
    for j in range(2):
        c = np.array(centre_px, float)
        c[j] += 1e-3
        add(estimate(travel, c, K, T_world_cam, g).vector(), 1e-3, s.centre_px)
        Kp = K.copy()
        Kp[j, 2] += 1e-3
        add(estimate(travel, centre_px, Kp, T_world_cam, g).vector(), 1e-3, s.principal_px)
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        T = T_world_cam @ make_T(rotvec_to_matrix(e[:3]), e[3:])
        add(estimate(travel, centre_px, K, T, g).vector(), h, s.cam_angle if j < 3 else s.cam_position)
    J = np.array(cols).T
    return (J * np.square(sig)) @ J.T
