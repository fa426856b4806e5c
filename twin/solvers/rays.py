"""Least-squares intersection of iGPS rays (SPEC §4.1).

A transmitter at M_i sees a receiver along the unit ray u_i. The receiver position
minimises Σ_i |(I − u_i u_iᵀ)(P − M_i)|², whose normal equations give the closed form
P = (Σ_i A_i)⁻¹ Σ_i A_i M_i with A_i = I − u_i u_iᵀ. (The paper's eq. 2 is garbled.)
"""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.kernel.errors import SolverError

#: Above this condition number of Σ A_i the rays are treated as parallel.
MAX_CONDITION = 1e8


@dataclasses.dataclass(frozen=True)
class RayFix:
    point: np.ndarray          # (3,) least-squares position [m]
    distances: np.ndarray      # (n,) distance of the point from each ray [m]
    condition: float           # condition number of Σ(I − u uᵀ): geometry quality
    rays: int


def ray_direction(azimuth: np.ndarray, elevation: np.ndarray) -> np.ndarray:
    """Unit rays (…, 3) in the transmitter frame from azimuth A and elevation E [rad]:
    u = (cos E cos A, cos E sin A, sin E)."""
    azimuth, elevation = np.asarray(azimuth, float), np.asarray(elevation, float)
    ce = np.cos(elevation)
    return np.stack([ce * np.cos(azimuth), ce * np.sin(azimuth), np.sin(elevation)], axis=-1)


def azimuth_elevation(directions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of `ray_direction` for vectors (…, 3) of any length."""
    d = np.asarray(directions, float)
    return np.arctan2(d[..., 1], d[..., 0]), np.arctan2(d[..., 2], np.hypot(d[..., 0], d[..., 1]))


def intersect_rays(origins: np.ndarray, directions: np.ndarray) -> RayFix:
    """The point nearest (in least squares) to rays from `origins` (n, 3) along
    `directions` (n, 3, any length). Needs ≥ 2 non-parallel rays: `SolverError` otherwise."""
    M = np.asarray(origins, float).reshape(-1, 3)
    u = np.asarray(directions, float).reshape(-1, 3)
    if len(M) != len(u):
        raise SolverError(f"{len(M)} ray origins but {len(u)} directions")
    if len(M) < 2:
        raise SolverError(f"a point needs at least 2 rays, got {len(M)}")
    norms = np.linalg.norm(u, axis=1)
    if np.any(norms < 1e-300) or not np.all(np.isfinite(u)) or not np.all(np.isfinite(M)):
        raise SolverError("a ray has a zero or non-finite direction or origin")
    u = u / norms[:, None]
    A = np.eye(3)[None] - u[:, :, None] * u[:, None, :]        # (n, 3, 3) projectors
    S = A.sum(axis=0)
    cond = float(np.linalg.cond(S))
    if not np.isfinite(cond) or cond > MAX_CONDITION:
        raise SolverError(f"the {len(M)} rays are (nearly) parallel: condition {cond:.3g}")
    P = np.linalg.solve(S, np.einsum("nij,nj->i", A, M))
    d = np.linalg.norm(np.einsum("nij,nj->ni", A, P - M), axis=1)
    return RayFix(point=P, distances=d, condition=cond, rays=len(M))


def intersect_batch(origins: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """`intersect_rays`'s point for B ray sets at once, origins and directions (B, n, 3), without
    its checks: for many small variations of one checked set (finite differences)."""
    u = directions / np.linalg.norm(directions, axis=-1, keepdims=True)
    A = np.eye(3) - u[..., :, None] * u[..., None, :]           # (B, n, 3, 3)
    return np.linalg.solve(A.sum(axis=1), np.einsum("bnij,bnj->bi", A, origins)[..., None])[..., 0]


def averaged_angles(sweeps: list) -> dict[str, dict[str, np.ndarray]]:
    """receiver → {transmitter: mean (azimuth, elevation)} over one or more iGPS sweeps (lists
    of readings: `target` the receiver, `instrument` the transmitter, `measured`, `valid`):
    only the pairs seen in *every* sweep, in the order they were first read."""
    by_pair: dict[tuple[str, str], list[np.ndarray]] = {}
    for sweep in sweeps:
        for r in sweep:
            if r.valid:
                by_pair.setdefault((r.target, r.instrument), []).append(r.measured)
    out: dict[str, dict[str, np.ndarray]] = {}
    for (target, tx), v in by_pair.items():
        if len(v) == len(sweeps):
            out.setdefault(target, {})[tx] = np.mean(v, axis=0)
    return out


def fix_from_angles(seen: dict[str, np.ndarray], T_world_tx: dict[str, np.ndarray]) -> tuple[RayFix, np.ndarray]:
    """A receiver's position from the (azimuth, elevation) of each transmitter that saw it, with
    the transmitter poses the caller may know; and the transmitters' origins (n, 3)."""
    M = np.array([T_world_tx[tx][:3, 3] for tx in seen])
    u = np.array([T_world_tx[tx][:3, :3] @ ray_direction(*ae) for tx, ae in seen.items()])
    return intersect_rays(M, u), M


def locate_receivers(sweeps: list, T_world_tx: dict[str, np.ndarray]) -> dict:
    """Receiver positions from one or more iGPS sweeps (`averaged_angles`), with the transmitter
    poses the caller may know (the calibrated ones, for estimation): per receiver, the angles of
    every transmitter that saw it in every sweep are averaged, and the rays intersected.
    Returns {receiver: (RayFix, transmitter origins (n, 3))}; receivers with < 2 usable rays
    (or parallel ones) are left out — unmeasured, not guessed."""
    return locate_averaged(averaged_angles(sweeps), T_world_tx)


def locate_averaged(angles: dict[str, dict[str, np.ndarray]], T_world_tx: dict[str, np.ndarray],
                    memo: dict | None = None) -> dict:
    """`locate_receivers` from angles already averaged (`averaged_angles`). `memo`: earlier
    intersections by receiver and angles, kept across calls with the same `T_world_tx` (a
    finite difference moves one receiver's angles: the others are not intersected again)."""
    out = {}
    for name, usable in angles.items():
        if len(usable) < 2:
            continue
        key = (name, tuple((t, np.asarray(a, float).tobytes()) for t, a in usable.items()))
        if memo is not None and key in memo:
            if memo[key] is not None:
                out[name] = memo[key]
            continue
        try:
            out[name] = fix_from_angles(usable, T_world_tx)
        except SolverError:
            out[name] = None
        if memo is not None:
            memo[key] = out[name]
        if out[name] is None:
            del out[name]
    return out
