"""Triangle meshes and the exact closest point on them.

`TriangleMesh.project` finds the exact closest point on the mesh: candidate triangles come
from a `cKDTree` of triangle centroids, widened to every triangle that could be closer than
the best found (centroid distance ≤ best + the largest centroid-to-vertex radius), then the
closest point on each candidate is computed exactly (Ericson's region test, vectorised).
The cell builds its CAD surfaces as meshes; the solvers project measurements onto them.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.spatial import cKDTree

from twin.kernel.errors import SolverError


@dataclasses.dataclass(frozen=True)
class Projection:
    points: np.ndarray     # (n, 3) closest points P' on the mesh
    distance: np.ndarray   # (n,) signed distance along the face normal (+ outside) [m]
    normals: np.ndarray    # (n, 3) outward unit normals of the closest faces
    faces: np.ndarray      # (n,) index of the closest face


class TriangleMesh:
    def __init__(self, vertices: np.ndarray, faces: np.ndarray):
        self.vertices = np.asarray(vertices, float)
        self.faces = np.asarray(faces, int)
        if self.vertices.ndim != 2 or self.vertices.shape[1] != 3 or self.faces.ndim != 2 \
                or self.faces.shape[1] != 3 or len(self.faces) == 0:
            raise SolverError("a mesh needs vertices (n, 3) and triangles (m, 3)")
        if self.faces.min() < 0 or self.faces.max() >= len(self.vertices):
            raise SolverError("a mesh triangle refers to a vertex that does not exist")
        tri = self.vertices[self.faces]
        self._a, self._b, self._c = tri[:, 0], tri[:, 1], tri[:, 2]
        n = np.cross(self._b - self._a, self._c - self._a)
        area2 = np.linalg.norm(n, axis=1)
        if np.any(area2 < 1e-18):
            raise SolverError(f"mesh triangle {int(np.argmin(area2))} is degenerate (zero area)")
        self.face_normals = n / area2[:, None]
        centroids = tri.mean(axis=1)
        self._radius = float(np.max(np.linalg.norm(tri - centroids[:, None, :], axis=2)))
        self._tree = cKDTree(centroids)

    def project(self, points: np.ndarray) -> Projection:
        p = np.asarray(points, float).reshape(-1, 3)
        k = min(8, len(self.faces))
        _, cand = self._tree.query(p, k=k)
        cand = np.asarray(cand).reshape(len(p), k)
        best_q, best_d, best_f = self._closest(p, cand)
        # exactness: any triangle closer than best_d has its centroid within best_d + radius
        out_q, out_f = best_q.copy(), best_f.copy()
        for i, lst in enumerate(self._tree.query_ball_point(p, best_d + self._radius + 1e-12)):
            if len(lst) > k:
                q, d, f = self._closest(p[i:i + 1], np.array([lst]))
                out_q[i], out_f[i] = q[0], f[0]
        n = self.face_normals[out_f]
        signed = np.einsum("ij,ij->i", p - out_q, n)
        dist = np.linalg.norm(p - out_q, axis=1)
        return Projection(points=out_q, distance=np.where(signed >= 0, dist, -dist), normals=n,
                          faces=out_f)

    def _closest(self, p, cand):
        """Closest points of p (n, 3) on candidate triangles cand (n, k)."""
        a, b, c = self._a[cand], self._b[cand], self._c[cand]
        q = closest_point_on_triangles(p[:, None, :], a, b, c)
        d = np.linalg.norm(q - p[:, None, :], axis=2)
        j = np.argmin(d, axis=1)
        rows = np.arange(len(p))
        return q[rows, j], d[rows, j], cand[rows, j]


def closest_point_on_triangles(p, a, b, c):
    """Closest point to p on triangles (a, b, c), all broadcastable (..., 3) (Ericson 5.1.5)."""
    p, a, b, c = np.broadcast_arrays(p, a, b, c)
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = _dot(ab, ap), _dot(ac, ap)
    bp = p - b
    d3, d4 = _dot(ab, bp), _dot(ac, bp)
    cp = p - c
    d5, d6 = _dot(ab, cp), _dot(ac, cp)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    denom = va + vb + vc
    with np.errstate(divide="ignore", invalid="ignore"):
        v = vb / denom
        w = vc / denom
        result = a + ab * v[..., None] + ac * w[..., None]          # interior
        # edges
        t_ab = d1 / (d1 - d3)
        e_ab = (vc <= 0) & (d1 >= 0) & (d3 <= 0)
        t_ac = d2 / (d2 - d6)
        e_ac = (vb <= 0) & (d2 >= 0) & (d6 <= 0)
        t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        e_bc = (va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0)
    result = np.where(e_bc[..., None], b + (c - b) * t_bc[..., None], result)
    result = np.where(e_ac[..., None], a + ac * t_ac[..., None], result)
    result = np.where(e_ab[..., None], a + ab * t_ab[..., None], result)
    # vertices (take precedence)
    result = np.where(((d6 >= 0) & (d5 <= d6))[..., None], c, result)
    result = np.where(((d3 >= 0) & (d4 <= d3))[..., None], b, result)
    result = np.where(((d1 <= 0) & (d2 <= 0))[..., None], a, result)
    return result


def _dot(x, y):
    return np.einsum("...i,...i->...", x, y)
