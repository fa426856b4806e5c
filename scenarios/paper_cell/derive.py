"""Derive the docking paper's cell from its Table 1 (issue 24): writes this directory's data
files and prints the `[target]` that puts the part where Table 1 measured it.

    python scenarios/paper_cell/derive.py

The choices and their reasons are in README.md. Run once; the files it writes are the cell's
data (a user's own cell is the same files from CAD, with no script).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.distance import pdist

from twin import paper
from twin.cell.layout import PLATFORM_TO_PART, _parking, hexapod_nominal, parametric_points
from twin.scenario import load_scenario
from twin.solvers import registration
from twin.transforms import inv_T, make_T, pose_vector_from_T

HERE = Path(__file__).resolve().parent
#: The mounting face's centre in the paper's moving-part (CAD) frame [mm]: under the reference
#: points' centroid in x and y (6, 418 → 0, 400), and 1.5 m (the part's height, §4's
#: 4 m × 2 m × 1.5 m) below a wing top 50 mm under the lowest receiver (P5, z = −468.073).
MOUNT_MM = np.array([0.0, 400.0, -2018.0])
#: The docked mounting face at the default cell's height (0.5 m AGV deck + 1.0 m hexapod + 0.06 m).
DOCKED_HEIGHT_M = 1.56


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
    mount = MOUNT_MM * 1e-3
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

    f = parametric_points(s.part)
    rows = [("P_A", i + 1, p) for i, p in enumerate(paper.TABLE1_MOVING_MM)]
    rows += [("P_E", i + 1, p * 1e3 + MOUNT_MM) for i, p in enumerate(f.evaluation)]
    rows += [("P_R", i + 1, p * 1e3 + MOUNT_MM) for i, p in enumerate(f.lug_holes)]
    head = "# The docking paper's cell (scenarios/paper_cell/README.md): the moving part's CAD frame, mm\nname,x,y,z\n"
    (HERE / "part_points.csv").write_text(head + "".join(f"{k}{i},{p[0]:.3f},{p[1]:.3f},{p[2]:.3f}\n"
                                                         for k, i, p in rows))
    (HERE / "fixture_points.csv").write_text(
        head.replace("moving part's CAD frame", "fixed part's frame (the moving part's CAD frame, docked)")
        + "".join(f"P_F{i + 1},{p[0]:.3f},{p[1]:.3f},{p[2]:.3f}\n"
                  for i, p in enumerate(np.asarray(s.forks.receivers_m) * 1e3 + MOUNT_MM)))
    write_shape(HERE / "part.obj", s.part)


def write_shape(path: Path, part) -> None:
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
            lines.append("v {:.3f} {:.3f} {:.3f}".format(*(v * 1e3 + MOUNT_MM)))
        faces += [f"f {8 * b + q[0] + 1} {8 * b + q[1] + 1} {8 * b + q[2] + 1} {8 * b + q[3] + 1}" for q in quads]
    path.write_text("\n".join(lines + faces) + "\n")


if __name__ == "__main__":
    main()
