"""Measurement planning of the gantry paper from the CAD: points on feature lines, the SMR
offset and the AGV stations (eq. 1–3, SPEC §5.2–5.3)."""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.kernel.errors import SolverError


def feature_line_points(cad, lines: int, per_line: int, margin: float) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Measurement points on `lines` chordwise feature lines (section curves) of the nominal
    CAD surface `cad` (span, chord(x), z_nominal, normal_nominal, in its product frame), each
    `margin` [m] inside the edges: points (n, 3), outward normals (n, 3) and names."""
    xs = np.linspace(margin, cad.span - margin, lines)
    pts, names = [], []
    for i, x in enumerate(xs):
        c = float(cad.chord(x))
        for j, s in enumerate(np.linspace(margin / c, 1 - margin / c, per_line)):
            y = s * c
            pts.append([x, y, float(cad.z_nominal(x, y))])
            names.append(f"L{i + 1:02d}P{j + 1:02d}")
    pts = np.array(pts)
    return pts, cad.normal_nominal(pts[:, 0], pts[:, 1]), names


def smr_offset(points: np.ndarray, normals: np.ndarray, radius: float) -> np.ndarray:
    """Eq. 1: the SMR-centre target p + r n/|n| for surface points (n, 3) with outward normals."""
    p = np.asarray(points, float)
    n = np.asarray(normals, float)
    norms = np.linalg.norm(n, axis=1)
    bad = np.flatnonzero(~(norms > 1e-12))
    if len(bad):
        raise SolverError(f"point {int(bad[0])} has a zero or invalid normal")
    return p + radius * n / norms[:, None]


@dataclasses.dataclass(frozen=True)
class Stations:
    positions: np.ndarray   # (K, 3) S_k = S_0 + (k − 1) d x̂, k = 1..K
    of_point: np.ndarray    # (n,) station number k (1-based) of each point


def partition_stations(points: np.ndarray, first_station: np.ndarray, stroke: float) -> Stations:
    """Eq. 2–3: station k's work area is x_{k−1} < x ≤ x_k with x_k = x_0 + (k − 1) d.

    Points are given in the frame in which the AGV moves along +x; points with x ≤ x_0 − d
    would need a station before the first and are an error."""
    if not stroke > 0:
        raise SolverError(f"the gantry X stroke must be positive, got {stroke}")
    p = np.asarray(points, float)
    s0 = np.asarray(first_station, float)
    k = np.ceil((p[:, 0] - s0[0]) / stroke).astype(int) + 1
    if np.any(k < 1):
        i = int(np.flatnonzero(k < 1)[0])
        raise SolverError(f"point {i} at x = {p[i, 0]:.4f} m lies before the first station's work area")
    K = int(k.max())
    positions = s0[None, :] + (np.arange(K)[:, None] * stroke) * np.array([1.0, 0.0, 0.0])
    return Stations(positions=positions, of_point=k)
