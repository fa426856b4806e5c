"""Derive the docking paper's cell from its Table 1 (issue 24) and its calibration subset (issue
41): writes scenarios/paper_cell/'s data files and prints the `[part] mount_mm` and `[target]`
that put the part where Table 1 measured it. benchmarks/validation.py reads its inference.

    python benchmarks/paper_cell.py

The choices and their reasons are in scenarios/paper_cell/README.md. Run once; the files it
writes are the cell's data (a user's own cell is the same files from CAD, with no script).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.distance import pdist

from twin.kernel import paper
from twin.cell.layout import EDGE_INSET, PLATFORM_TO_PART, RECEIVER_POST, _parking, hexapod_nominal, parametric_points
from twin.scenario import load_scenario
from twin.solvers import registration
from twin.kernel.transforms import inv_T, make_T, pose_vector_from_T

HERE = Path(__file__).resolve().parents[1] / "scenarios" / "paper_cell"
#: The mounting face's centre in the paper's moving-part (CAD) frame [mm], but for its x (the span
#: position, inferred below): under the reference points' centroid in y (418 → 400), and 1.5 m
#: (the part's height, §4's 4 m × 2 m × 1.5 m) below a wing top 50 mm under the lowest receiver
#: (P5, z = −468.073).
MOUNT_YZ_MM = (400.0, -2018.0)
#: The docked mounting face at the default cell's height (0.5 m AGV deck + 1.0 m hexapod + 0.06 m).
DOCKED_HEIGHT_M = 1.56
#: The calibration subset (issue 41): the paper's final ΔP and Δθ (eq. 22, §4). Their ratio is the
#: lever of ΔP's points about the axis of the residual rotation; every other figure is held out.
CALIBRATION = ("final ΔP (eq. 22)", "final Δθ (eq. 22)")
LEVER_M = paper.LOCAL[0] * 1e-3 / np.radians(paper.LOCAL[1])


def layout(shift_mm: float, part, spread: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """P_A, P_E, P_R in the CAD frame [mm] with the mounting face at x = `shift_mm`. P_A are Table
    1's. P_E keep the default's pattern (SPEC §4.7's pairs: across the chord, along the span and
    the leading edge) over the span the reference points cover (an assumption: the paper's Fig. 3
    is an image), or, `spread`, over the default's whole span; each on a receiver post on the top
    skin, as P_A, where the transmitters see it (the default's edge points at mid-thickness are
    hidden from four of six transmitters at this cell's place in the site, and one after docking).
    P_R are the default's lugs."""
    f = parametric_points(part)
    mount = np.array([shift_mm, *MOUNT_YZ_MM])
    evaluation = f.evaluation * 1e3 + mount
    evaluation[:, 2] = (part.height_m + RECEIVER_POST) * 1e3 + mount[2]
    if not spread:
        x = paper.TABLE1_MOVING_MM[:, 0]
        lo, hi = x.min(), x.max()
        half = part.span_m / 2.0 - EDGE_INSET
        evaluation[:, 0] = lo + (f.evaluation[:, 0] + half) / (2.0 * half) * (hi - lo)
    return paper.TABLE1_MOVING_MM, evaluation, f.lug_holes * 1e3 + mount


def lever(points_mm: np.ndarray, holes_mm: np.ndarray) -> float:
    """The RMS distance [m] of `points_mm` from the hole line (the least-squares line through the
    lug hole centres): ΔP / θ for a rotation θ about it."""
    c = holes_mm.mean(axis=0)
    u = np.linalg.svd(holes_mm - c)[2][0]
    r = (points_mm - c) - np.outer((points_mm - c) @ u, u)
    return float(np.sqrt((r ** 2).sum(axis=1).mean()) * 1e-3)


def infer_shift(part) -> tuple[float, float, tuple[float, float]]:
    """The span position of the mounting face (and with it the wing box, the lugs and the fixture)
    against Table 1's reference points, inferred from the calibration subset: the one that brings
    the lever of ΔP's points (P_A, P_E, P_R, eq. 22) closest to the paper's ΔP / Δθ, with the
    reference points over the wing box no nearer its root or tip than the default's edge inset.
    Returns the shift [mm], its lever [m] and the admissible range [mm]."""
    x = paper.TABLE1_MOVING_MM[:, 0]
    half = part.span_m * 1e3 / 2.0 - EDGE_INSET * 1e3
    lo, hi = x.max() - half, x.min() + half
    shifts = np.arange(np.ceil(lo), np.floor(hi) + 1.0)
    levers = np.array([lever(np.vstack(layout(s, part)), layout(s, part)[2]) for s in shifts])
    k = int(np.argmin(np.abs(levers - LEVER_M)))
    return float(shifts[k]), float(levers[k]), (float(lo), float(hi))


def consistency() -> None:
    """How the OCR slips were found: the columns' pairwise distances must agree."""
    d = pdist(paper.TABLE1_ASSEMBLY_MM) - pdist(paper.TABLE1_MOVING_MM)
    pairs = [(i + 1, j + 1) for i in range(6) for j in range(i + 1, 6)]
    print("pairwise distance, assembly − moving [mm], as printed:")
    for (i, j), v in zip(pairs, d):
        print(f"  P{i}–P{j} {v:+10.3f}")
    d = pdist(paper.TABLE1_ASSEMBLY_CORRECTED_MM) - pdist(paper.TABLE1_MOVING_MM)
    ok = [k for k, (i, j) in enumerate(pairs) if i != 1 and j != 1]
    print(f"corrected, without P1: largest |difference| {np.abs(d[ok]).max() * 1e3:.1f} µm")


def main() -> None:
    consistency()
    idx = [i - 1 for i in paper.TABLE1_CONSISTENT]
    moving, assembly = paper.TABLE1_MOVING_MM * 1e-3, paper.TABLE1_ASSEMBLY_CORRECTED_MM * 1e-3
    fit = registration.fit_transform(moving[idx], assembly[idx])
    T_G_cad = make_T(fit.R, fit.t)
    res = assembly - (moving @ T_G_cad[:3, :3].T + T_G_cad[:3, 3])
    print("start-pose fit residuals [µm]:", np.round(np.linalg.norm(res, axis=1) * 1e6, 1))
    print(f"  P1's moving z as its rigid image: {((inv_T(T_G_cad) @ np.r_[assembly[0], 1])[2]) * 1e3:.3f} mm "
          f"(printed {paper.TABLE1_MOVING_MM[0, 2]})")

    s = load_scenario(HERE.parent / "fork_lug_docking.toml")
    shift, achieved, (lo, hi) = infer_shift(s.part)
    print(f"calibration subset {CALIBRATION}: ΔP/Δθ = {LEVER_M:.4f} m")
    print(f"  the span position inferred: mount x = {shift:.0f} mm (admissible {lo:.0f}..{hi:.0f}); "
          f"lever {achieved:.4f} m (the default's layout at mount x = 0: "
          f"{lever(np.vstack(layout(0.0, s.part, True)), layout(0.0, s.part, True)[2]):.4f} m)")
    mount_mm = np.array([shift, *MOUNT_YZ_MM])
    print(f"[part] mount_mm = [{mount_mm[0]:.1f}, {mount_mm[1]:.1f}, {mount_mm[2]:.1f}]")
    mount = mount_mm * 1e-3
    T_G_part = T_G_cad @ make_T(p=mount)
    # the part as the AGV parks it (the default's parking error, no scatter): T_target S H⁻¹ P H
    H = hexapod_nominal(s.hexapod).T_base_home @ make_T(p=[0.0, 0.0, PLATFORM_TO_PART])
    S = make_T(p=[s.forks.stand_off_mm * 1e-3, 0.0, 0.0])
    park = S @ inv_T(H) @ _parking(s) @ H
    T_target_G = T_G_part @ inv_T(park)
    h = DOCKED_HEIGHT_M - T_target_G[2, 3]
    T_target = make_T(p=[0.0, 0.0, h]) @ T_target_G
    v = pose_vector_from_T(T_target)
    print(f"assembly frame G = world shifted up by {h:.6f} m (axes parallel)")
    print("[target]")
    print(f"position_m = [{v[0]:.7f}, {v[1]:.7f}, {v[2]:.7f}]")
    print(f"angles_deg = [{np.degrees(v[3]):.7f}, {np.degrees(v[4]):.7f}, {np.degrees(v[5]):.7f}]")

    head = "# The docking paper's cell (scenarios/paper_cell/README.md): the moving part's CAD frame, mm\nname,x,y,z\n"
    for name, spread in (("part_points.csv", False), ("part_points_spread.csv", True)):
        a, e, r = layout(shift, s.part, spread)
        rows = [("P_A", a), ("P_E", e), ("P_R", r)]
        (HERE / name).write_text(head + "".join(f"{k}{i + 1},{p[0]:.3f},{p[1]:.3f},{p[2]:.3f}\n"
                                                for k, pts in rows for i, p in enumerate(pts)))
        print(f"  {name}: lever {lever(np.vstack((a, e, r)), r):.4f} m")
    (HERE / "fixture_points.csv").write_text(
        head.replace("moving part's CAD frame", "fixed part's frame (the moving part's CAD frame, docked)")
        + "".join(f"P_F{i + 1},{p[0]:.3f},{p[1]:.3f},{p[2]:.3f}\n"
                  for i, p in enumerate(np.asarray(s.forks.receivers_m) * 1e3 + mount_mm)))
    write_shape(HERE / "part.obj", s.part, mount_mm)


def write_shape(path: Path, part, mount_mm: np.ndarray) -> None:
    """The part's envelope (§4: 4 m × 2 m × 1.5 m): its mounting block under a wing box, as the
    default's parametric part, in the CAD frame [mm]."""
    fixture_h = part.height_m - part.wing_thickness_m
    boxes = [((0.0, 0.0, fixture_h / 2.0), (0.45, 0.45, fixture_h / 2.0)),
             ((0.0, 0.0, part.height_m - part.wing_thickness_m / 2.0),
              (part.span_m / 2.0, part.chord_m / 2.0, part.wing_thickness_m / 2.0))]
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    lines = ["# The docking paper's part (scenarios/paper_cell/README.md): CAD frame, mm"]
    faces = []
    for b, (c, h) in enumerate(boxes):
        for v in corners * np.array(h) + np.array(c):
            lines.append("v {:.3f} {:.3f} {:.3f}".format(*(v * 1e3 + mount_mm)))
        faces += [f"f {8 * b + q[0] + 1} {8 * b + q[1] + 1} {8 * b + q[2] + 1} {8 * b + q[3] + 1}" for q in quads]
    path.write_text("\n".join(lines + faces) + "\n")


if __name__ == "__main__":
    main()
