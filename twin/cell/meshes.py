"""Plates with a real pin hole, as triangle meshes: the lugs and the fork ears.

The measurement cameras must see the hole as a rendered edge, so the visual geometry is a
true holed plate (MuJoCo renders a mesh's own triangles). MuJoCo *collides* a mesh by its
convex hull, which would fill the hole, so these meshes are visual only; collisions use
boxes (see models/mjcf/*/README.md).

Plate frame: hole centre at the origin, hole axis along y, the plate in the x–z plane.
The outline is a half-disc of radius `half_width` on the rounded side and a rectangle
reaching `back` on the other, so it is star-shaped about the hole centre and the faces
triangulate as a strip between matching inner and outer rings.

Run ``python -m twin.cell.meshes`` to rewrite the default OBJ files in models/mjcf.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def holed_plate(
    *, hole_radius: float, half_width: float, back: float, thickness: float,
    rounded_toward: float = -1.0, segments: int = 128,
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V, 3) [m] and triangles (F, 3) of a holed plate.

    rounded_toward: −1 puts the rounded end on −x (a lug pointing into its fork), +1 on
    +x (a fork ear pointing at the lug). Vertices are not shared between the faces and
    the walls, so the renderer keeps the hole's edge sharp.
    """
    if not 0 < hole_radius < half_width:
        raise ValueError("need 0 < hole_radius < half_width")
    theta = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    c, s = np.cos(theta), np.sin(theta)
    forward = c * rounded_toward  # > 0 on the rounded side
    with np.errstate(divide="ignore"):
        r_rect = np.minimum(np.where(forward < 0, back / np.abs(c), np.inf),
                            np.where(np.abs(s) > 1e-12, half_width / np.abs(s), np.inf))
    r_outer = np.where(forward >= 0, half_width, r_rect)
    inner = np.stack([hole_radius * c, np.zeros_like(c), hole_radius * s], axis=1)
    outer = np.stack([r_outer * c, np.zeros_like(c), r_outer * s], axis=1)
    h = np.array([0.0, thickness / 2.0, 0.0])

    verts, faces = [], []

    def ring_strip(a, b, flip):
        """Quads between rings a and b (each (N, 3)), as triangles."""
        base = sum(len(v) for v in verts)
        verts.append(np.vstack([a, b]))
        n = len(a)
        for i in range(n):
            j = (i + 1) % n
            tri1, tri2 = (i, n + i, n + j), (i, n + j, j)
            if flip:
                tri1, tri2 = tri1[::-1], tri2[::-1]
            faces.extend([[base + k for k in tri1], [base + k for k in tri2]])

    ring_strip(inner + h, outer + h, flip=False)    # +y face
    ring_strip(inner - h, outer - h, flip=True)     # −y face
    ring_strip(outer + h, outer - h, flip=False)    # outer wall
    ring_strip(inner - h, inner + h, flip=False)    # bore wall
    V = np.vstack(verts)
    F = np.array(faces, dtype=np.int64)
    # Orient every triangle outward: for this star-shaped solid, a face normal must point
    # away from the plate's mid-plane (faces) or away from / toward the axis (walls).
    tri = V[F]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    centre = tri.mean(axis=1)
    radial = centre * np.array([1.0, 0.0, 1.0])
    rad_len = np.linalg.norm(radial, axis=1)
    on_face = np.abs(np.abs(centre[:, 1]) - thickness / 2.0) < 1e-12
    # a bore triangle's centroid lies just inside the hole radius (chord sag), the outer
    # wall's far outside it
    on_bore = ~on_face & (rad_len < hole_radius * 1.01)
    want = np.where(on_face[:, None], np.sign(centre[:, 1:2]) * np.array([[0.0, 1.0, 0.0]]),
                    np.where(on_bore[:, None], -radial, radial))
    wrong = np.einsum("ij,ij->i", n, want) < 0
    F[wrong] = F[wrong][:, ::-1]
    return V, F


def write_obj(path: Path, vertices: np.ndarray, faces: np.ndarray, comment: str) -> None:
    """Write a mesh as Wavefront OBJ (1-based indices), metres."""
    lines = [f"# {comment}"]
    lines += [f"v {x:.9f} {y:.9f} {z:.9f}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n")


def lug_plate(part) -> tuple[np.ndarray, np.ndarray]:
    """The wing lug of a scenario's `[part]`: rounded toward the fork (−x)."""
    return holed_plate(hole_radius=part.hole_diameter_mm / 2e3, half_width=part.lug_width_mm / 2e3,
                       back=part.lug_reach_mm * 1e-3, thickness=part.lug_thickness_mm * 1e-3,
                       rounded_toward=-1.0)


def ear_plate(part, forks) -> tuple[np.ndarray, np.ndarray]:
    """A fork ear of a scenario: rounded toward the lug (+x), reaching back to the fixture."""
    return holed_plate(hole_radius=forks.hole_diameter_mm / 2e3, half_width=part.lug_width_mm / 2e3,
                       back=EAR_BACK, thickness=forks.ear_thickness_mm * 1e-3, rounded_toward=1.0)


#: Fork ears reach 120 mm back from the hole centre to the clevis body.
EAR_BACK = 0.12


def main() -> None:
    from twin.scenario import load_scenario

    root = Path(__file__).resolve().parents[2]
    s = load_scenario(root / "scenarios" / "fork_lug_docking.toml")
    write_obj(root / "models/mjcf/wing_part/assets/lug.obj", *lug_plate(s.part),
              "wing lug with pin hole, default scenario (twin.cell.meshes)")
    write_obj(root / "models/mjcf/fork_fixture/assets/ear.obj", *ear_plate(s.part, s.forks),
              "fork ear with pin hole, default scenario (twin.cell.meshes)")


if __name__ == "__main__":
    main()
