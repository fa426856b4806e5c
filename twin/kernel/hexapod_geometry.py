"""Stewart–Gough platform geometry: anchors, inverse and forward kinematics, workspace.

A 6-UPS hexapod: leg k runs from base anchor ``b_k`` (universal joint, in the `base`
frame) to platform anchor ``a_k`` (ball joint, in the `platform` frame). With the platform
at ``T_base_platform = (R, p)`` the leg length is ``L_k = |p + R a_k − b_k|``. The slide
encoder reads ``q_k = L_k − L0_k``: ``L0_k`` (`encoder_zero`) is the leg length at the home
pose plus the leg's zero offset — on the drawing the offset is 0, on the built machine it
is the error of the homing reference, a dominant hexapod error.

These are plain functions of a `HexapodGeometry`; the same code serves the nominal
geometry (the drawing), the true one (the built machine, with anchor errors) and a
calibrated one, which is exactly how a geometric error shows up on a real machine.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.kernel.errors import KinematicsError, WorkspaceError
from twin.kernel.transforms import make_T, rotvec_to_matrix


@dataclasses.dataclass(frozen=True)
class HexapodGeometry:
    """Anchor points and limits of one hexapod (nominal, true or calibrated).

    base_anchors: (6, 3) [m] universal-joint centres in the `base` frame.
    platform_anchors: (6, 3) [m] ball-joint centres in the `platform` frame.
    T_base_home: pose of the platform in the base frame at the home pose (mid-stroke).
    stroke: total leg stroke [m]; home sits at mid-stroke.
    max_joint_angle: largest tilt of a leg from its home direction [rad] that the
        universal and ball joints allow.
    """

    base_anchors: np.ndarray
    platform_anchors: np.ndarray
    T_base_home: np.ndarray
    stroke: float
    max_joint_angle: float
    zero_offsets: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(6))

    @property
    def encoder_zero(self) -> np.ndarray:
        """(6,) [m] leg lengths at which the encoders read 0."""
        return leg_lengths(self, self.T_base_home) + self.zero_offsets

    def with_errors(self, base_error: np.ndarray, platform_error: np.ndarray,
                    zero_offsets: np.ndarray):
        """The same machine as built: anchor errors (each (6, 3) [m]) and leg zero
        offsets (6,) [m]."""
        return dataclasses.replace(
            self,
            base_anchors=self.base_anchors + base_error,
            platform_anchors=self.platform_anchors + platform_error,
            zero_offsets=self.zero_offsets + zero_offsets,
        )


def paired_anchors(radius: float, half_angle: float, phase: float) -> np.ndarray:
    """Six anchors on a circle in three pairs, the usual 6-6 Stewart layout.

    Pair j is centred at azimuth ``phase + j·120°``; its two anchors sit at ±half_angle.
    Returned in leg order (pair 0 −, pair 0 +, pair 1 −, ...), z = 0.
    """
    out = np.zeros((6, 3))
    for j in range(3):
        for s, sign in enumerate((-1.0, 1.0)):
            t = phase + j * 2.0 * np.pi / 3.0 + sign * half_angle
            out[2 * j + s] = radius * np.cos(t), radius * np.sin(t), 0.0
    return out


def nominal_geometry(
    *,
    base_radius: float,
    platform_radius: float,
    base_half_angle: float,
    platform_half_angle: float,
    home_height: float,
    stroke: float,
    max_joint_angle: float,
) -> HexapodGeometry:
    """The drawing's geometry. Platform pairs are rotated 60° from the base pairs and
    rolled by one index so that each leg joins a base anchor to the nearer platform
    anchor of the neighbouring pair (the crossing that gives a stiff, well-conditioned
    platform)."""
    base = paired_anchors(base_radius, base_half_angle, 0.0)
    platform = np.roll(paired_anchors(platform_radius, platform_half_angle, np.pi / 3.0), 1, axis=0)
    return HexapodGeometry(
        base_anchors=base,
        platform_anchors=platform,
        T_base_home=make_T(p=[0.0, 0.0, home_height]),
        stroke=stroke,
        max_joint_angle=max_joint_angle,
    )


def leg_vectors(geometry: HexapodGeometry, T_base_platform: np.ndarray) -> np.ndarray:
    """(6, 3) [m] vectors from each base anchor to its platform anchor, in `base`."""
    R, p = T_base_platform[:3, :3], T_base_platform[:3, 3]
    return geometry.platform_anchors @ R.T + p - geometry.base_anchors


def leg_vectors_along(geometry: HexapodGeometry, R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """(N, 6, 3) leg vectors for N platform poses given as rotations (N, 3, 3) and
    positions (N, 3): inverse kinematics for a whole sampled path at once."""
    return np.einsum("nij,kj->nki", R, geometry.platform_anchors) + p[:, None, :] - geometry.base_anchors


def leg_lengths(geometry: HexapodGeometry, T_base_platform: np.ndarray) -> np.ndarray:
    """Inverse kinematics: (6,) [m] leg lengths for a platform pose."""
    return np.linalg.norm(leg_vectors(geometry, T_base_platform), axis=1)


def leg_jacobian(geometry: HexapodGeometry, T_base_platform: np.ndarray) -> np.ndarray:
    """(6, 6) d L / d [δp, δω], δω a small rotation applied in the base frame
    (T ← [exp(δω) R, p + δp])."""
    v = leg_vectors(geometry, T_base_platform)
    n = v / np.linalg.norm(v, axis=1, keepdims=True)
    Ra = geometry.platform_anchors @ T_base_platform[:3, :3].T
    return np.hstack([n, np.cross(Ra, n)])


def forward_kinematics(
    geometry: HexapodGeometry,
    lengths: np.ndarray,
    *,
    T_guess: np.ndarray | None = None,
    tol: float = 1e-13,
    max_iter: int = 50,
) -> np.ndarray:
    """Forward kinematics by Newton's method: leg lengths (6,) [m] → T_base_platform.

    Starts from `T_guess` (default: home) and converges quadratically near the
    solution; raises `KinematicsError` if it does not reach `tol` [m] or the Jacobian
    is singular (a degenerate geometry).
    """
    lengths = np.asarray(lengths, dtype=float)
    T = np.array(geometry.T_base_home if T_guess is None else T_guess, dtype=float)
    for _ in range(max_iter):
        r = leg_lengths(geometry, T) - lengths
        if np.max(np.abs(r)) < tol:
            return T
        J = leg_jacobian(geometry, T)
        if np.linalg.cond(J) > 1e12:
            raise KinematicsError("forward kinematics: the hexapod is at a singular pose")
        dx = np.linalg.solve(J, -r)
        T = make_T(rotvec_to_matrix(dx[3:]) @ T[:3, :3], T[:3, 3] + dx[:3])
    raise KinematicsError(
        f"forward kinematics did not converge in {max_iter} iterations "
        f"(residual {np.max(np.abs(r)):.3g} m)"
    )


def leg_rates_along(geometry: HexapodGeometry, R: np.ndarray, v: np.ndarray,
                    twist: np.ndarray) -> np.ndarray:
    """(N, 6) [m/s] leg rates along a sampled path: rotations (N, 3, 3), leg vectors
    (N, 6, 3) from `leg_vectors_along`, platform twists (N, 6) [v, ω] in `base`.
    Equal to ``leg_jacobian(T) @ twist`` per sample, without forming J."""
    Ra = np.einsum("nij,kj->nki", R, geometry.platform_anchors)
    point_velocity = twist[:, None, :3] + np.cross(twist[:, None, 3:], Ra)
    return np.einsum("nki,nki->nk", v, point_velocity) / np.linalg.norm(v, axis=2)


def workspace_violations(geometry: HexapodGeometry, T_base_platform: np.ndarray) -> list[str]:
    """Why a pose is unreachable: leg stroke and joint-angle limits, one line per breach.

    An empty list means the pose is inside the workspace.
    """
    v = leg_vectors(geometry, T_base_platform)
    lengths = np.linalg.norm(v, axis=1)
    q = lengths - geometry.encoder_zero
    half = geometry.stroke / 2.0
    problems = []
    for k in np.flatnonzero(np.abs(q) > half):
        problems.append(
            f"leg {k + 1} needs {q[k] * 1e3:+.2f} mm from its zero, stroke is ±{half * 1e3:.1f} mm"
        )
    home_dirs = leg_vectors(geometry, geometry.T_base_home)
    home_dirs /= np.linalg.norm(home_dirs, axis=1, keepdims=True)
    cos = np.einsum("ij,ij->i", v / lengths[:, None], home_dirs)
    # Base universal joint: tilt of the leg against its home direction in `base`.
    tilt = np.arccos(np.clip(cos, -1.0, 1.0))
    # Platform ball joint: the same leg direction seen from the platform.
    R = T_base_platform[:3, :3]
    cos_p = np.einsum("ij,ij->i", (v / lengths[:, None]) @ R, home_dirs)
    tilt_p = np.arccos(np.clip(cos_p, -1.0, 1.0))
    limit = geometry.max_joint_angle
    for k in np.flatnonzero(np.maximum(tilt, tilt_p) > limit):
        problems.append(
            f"leg {k + 1} joint tilts {np.degrees(max(tilt[k], tilt_p[k])):.2f}°, "
            f"limit {np.degrees(limit):.1f}°"
        )
    return problems


def check_workspace(geometry: HexapodGeometry, T_base_platform: np.ndarray, what: str) -> None:
    """Raise `WorkspaceError` naming `what` if the pose is outside the workspace."""
    problems = workspace_violations(geometry, T_base_platform)
    if problems:
        raise WorkspaceError(f"{what} is outside the hexapod workspace: " + "; ".join(problems))
