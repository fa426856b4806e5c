"""A cell from CAD data (issue 24): the part's points and the fixed side's receivers from
`name,x,y,z` CSV files, its shape from a mesh, all written here by the test; and the paper's own
cell pinned to its Table 1."""

import struct

import mujoco
import numpy as np
import pytest

from conftest import DEFAULT, ROOT
from twin.kernel import paper
from twin.kernel.errors import DataError, ScenarioError
from twin.scenario import load_scenario

PAPER_CELL = ROOT / "scenarios" / "paper_cell.toml"
#: A CAD frame well away from the part frame, so that a point left unshifted is metres off.
MOUNT_MM = np.array([120.0, -450.0, -2018.0])


def _write_stl(path, boxes) -> None:
    """A binary STL of axis-aligned boxes [(centre, half-size)] in mm."""
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    tris = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
            (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    faces = [corners[list(t)] * np.array(h) + np.array(c) for c, h in boxes for t in tris]
    with path.open("wb") as fh:
        fh.write(b"twin test part".ljust(80, b" ") + struct.pack("<I", len(faces)))
        for f in faces:
            fh.write(struct.pack("<12fH", 0.0, 0.0, 0.0, *np.asarray(f, np.float32).ravel(), 0))


def _write_points(path, named: dict) -> None:
    path.write_text("name,x,y,z\n" + "".join(f"{n},{p[0]:.6f},{p[1]:.6f},{p[2]:.6f}\n" for n, p in named.items()))


@pytest.fixture(scope="module")
def cad_cell(tmp_path_factory):
    """The default cell's own points, written to CSV in a CAD frame offset by MOUNT_MM, and its
    wing box as an STL: the same cell as the parametric one, from files."""
    from twin.cell.layout import feature_points

    d = tmp_path_factory.mktemp("cad")
    f = feature_points(load_scenario(DEFAULT))
    _write_points(d / "part.csv", {n: p * 1e3 + MOUNT_MM for n, p in f.named().items()})
    _write_points(d / "fixed.csv", {n: p * 1e3 + MOUNT_MM for n, p in f.fixture_named().items()})
    _write_stl(d / "part.stl", [(np.array([0.0, 0.0, 1300.0]) + MOUNT_MM, (2000.0, 1000.0, 200.0))])
    (d / "cell.toml").write_text(
        f'base = "{DEFAULT}"\n[part]\npoints_file = "part.csv"\nshape_file = "part.stl"\n'
        f"mount_mm = {MOUNT_MM.tolist()}\n[forks]\nreceivers_file = \"fixed.csv\"\n")
    return d


def test_a_cell_from_csv_points_and_a_mesh_is_the_parametric_cell(cad_cell):
    from twin.cell import build_cell
    from twin.cell.layout import feature_points

    s = load_scenario(cad_cell / "cell.toml")
    files, parametric = feature_points(s), feature_points(load_scenario(DEFAULT))
    for a, b in ((files.attitude, parametric.attitude), (files.evaluation, parametric.evaluation),
                 (files.lug_holes, parametric.lug_holes), (files.fixture_receivers, parametric.fixture_receivers)):
        np.testing.assert_allclose(a, b, atol=1e-9)   # the CSV's 1 nm digits
    cell = build_cell(s, seed=3)
    m, d = cell.model, cell.data
    shape = m.geom("part/part_shape")
    assert shape.type[0] == mujoco.mjtGeom.mjGEOM_MESH and shape.group[0] == 2
    assert m.geom("part/wing_centre").group[0] == 5     # the boxes left the view
    # the mesh is the part's surface to a beam: a ray from above stops on its top, 1.5 m up the part
    T = cell.T_world_part_true()
    top, below = T @ [0.3, 0.2, 2.5, 1.0], T @ [0.3, 0.2, 1.0, 1.0]
    geomid = np.array([-1], np.int32)
    hit = mujoco.mj_ray(m, d, top[:3], (below - top)[:3] / np.linalg.norm((below - top)[:3]),
                        np.array([0, 0, 1, 0, 0, 0], np.uint8), 1, -1, geomid)
    assert geomid[0] == shape.id and hit == pytest.approx(1.0, abs=2e-3)
    # the recording's ghosts are that mesh, in the part frame
    from twin.jobs.dock.report import _cad_shape

    verts, faces = _cad_shape(m)
    np.testing.assert_allclose(verts.min(axis=0), [-2.0, -1.0, 1.1], atol=1e-6)
    np.testing.assert_allclose(verts.max(axis=0), [2.0, 1.0, 1.5], atol=1e-6)
    assert faces.shape == (12, 3)


def test_a_cell_from_csv_points_and_a_mesh_docks(cad_cell):
    from twin.jobs.dock.run import run_dock

    r = run_dock(load_scenario(cad_cell / "cell.toml"), seed=5)
    assert r.status == "docked", r.reason
    final = r.stages[-1]
    assert final.true["position_error_mm"] < 1.0
    # the paper's evaluation after the local stage is there, and it is the iGPS's, not the
    # loop's residual: the two differ, and the re-measurement's error is the iGPS's scale
    rm = final.remeasured
    assert rm is not None and rm["position_error_mm"] != final.estimated["position_error_mm"]
    assert 0.01 < rm["position_error_mm"] < 1.5
    assert rm["deviation_range_mm"] >= max(rm["dP_A_mm"], rm["dP_E_mm"], rm["dP_R_mm"])


@pytest.mark.parametrize("text, message", [
    ("name,x,y,z\nP_A1,1,2,3\nP_Q9,1,2,3\n", r"part.csv:3: point 'P_Q9' is not one of the part's points"),
    ("name,x,y,z\nP_A1,1,2,3\n", r"part.csv: lacks the part's points P_A2, P_A3"),
    ("name,x,y,z\nP_A1,1,two,3\n", r"part.csv:2: column y of 'P_A1' is not a number"),
    ("name,x,z\nP_A1,1,3\n", r"part.csv:1: header lacks column\(s\) y"),
])
def test_a_bad_points_file_is_one_line_naming_the_file_and_row(tmp_path, text, message):
    (tmp_path / "part.csv").write_text(text)
    (tmp_path / "cell.toml").write_text(f'base = "{DEFAULT}"\n[part]\npoints_file = "part.csv"\n')
    with pytest.raises(DataError, match=message):
        load_scenario(tmp_path / "cell.toml")


def test_a_bad_shape_file_is_refused_before_the_run(tmp_path, capsys):
    from twin.front.cli import main

    (tmp_path / "part.stl").write_text("solid part\nendsolid part\n")
    (tmp_path / "cell.toml").write_text(f'base = "{DEFAULT}"\n[part]\nshape_file = "part.stl"\n')
    with pytest.raises(ScenarioError, match="an ASCII STL; MuJoCo reads binary STL"):
        load_scenario(tmp_path / "cell.toml")
    (tmp_path / "other.toml").write_text(f'base = "{DEFAULT}"\n[part]\nshape_file = "part.step"\n')
    assert main(["dock", str(tmp_path / "other.toml"), "--no-record", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "part.shape_file 'part.step' is not an STL or OBJ mesh" in err[0]


def test_files_are_found_from_the_scenario_that_names_them(tmp_path):
    """An overlay elsewhere (`base =`) inherits its base's files at the base's place."""
    (tmp_path / "mine.toml").write_text(f'base = "{PAPER_CELL}"\nseed = 4\n')
    s = load_scenario(tmp_path / "mine.toml")
    assert s.part.points_file == str(ROOT / "scenarios" / "paper_cell" / "part_points.csv")


# --------------------------------------------------------------------------- the paper's cell


def test_the_paper_cell_puts_the_reference_points_at_table_1s_moving_part_coordinates():
    from twin.cell import build_cell

    s = load_scenario(PAPER_CELL)
    cell = build_cell(s, seed=0)
    mount = np.asarray(s.part.mount_mm)
    np.testing.assert_allclose(cell.layout.features.attitude * 1e3 + mount, paper.TABLE1_MOVING_MM, atol=1e-3)
    # and the model's receivers stand there, but for their nests as built (25 µm, 1σ)
    T = cell.T_world_part_true()
    sites = np.array([cell.data.site_xpos[cell.model.site(f"part/P_A{i}").id] for i in range(1, 7)])
    in_cad = (sites - T[:3, 3]) @ T[:3, :3] * 1e3 + mount
    assert np.abs(in_cad - paper.TABLE1_MOVING_MM).max() < 0.2


def test_table_1s_columns_are_one_rigid_motion_apart_only_after_the_ocr_corrections():
    from scipy.spatial.distance import pdist

    printed = pdist(paper.TABLE1_ASSEMBLY_MM) - pdist(paper.TABLE1_MOVING_MM)
    assert np.abs(printed).max() > 100.0            # as printed: 133 mm apart (P1–P6)
    keep = [i - 1 for i in paper.TABLE1_CONSISTENT]
    corrected = pdist(paper.TABLE1_ASSEMBLY_CORRECTED_MM[keep]) - pdist(paper.TABLE1_MOVING_MM[keep])
    assert np.abs(corrected).max() < 2e-3           # the print's 1 µm rounding


def test_the_paper_cell_starts_where_table_1s_assembly_coordinates_measured_it():
    """The part as the AGV parks it (no scatter) puts P2..P6 at Table 1's corrected assembly
    coordinates, but for the assembly frame's height in this world (an assumption), to the
    print's rounding; P1, whose moving z is an OCR slip, is 150 mm off."""
    from twin.cell.layout import _frames, hexapod_nominal

    s = load_scenario(PAPER_CELL)
    nominal = hexapod_nominal(s.hexapod)
    f = _frames(s, nominal)
    T_world_part = f.T_world_base_true @ nominal.T_base_home @ f.T_platform_part
    pts = (paper.TABLE1_MOVING_MM * 1e-3 - np.asarray(s.part.mount_mm) * 1e-3) @ T_world_part[:3, :3].T + T_world_part[:3, 3]
    offset = pts - paper.TABLE1_ASSEMBLY_CORRECTED_MM * 1e-3
    keep = [i - 1 for i in paper.TABLE1_CONSISTENT]
    shift = offset[keep].mean(axis=0)
    assert np.abs(shift[:2]).max() < 1e-6          # the assembly frame's axes are the world's
    assert np.abs(offset[keep] - shift).max() < 2e-6
    assert abs(np.linalg.norm(offset[0] - shift) - 0.1505) < 1e-3


def test_the_design_check_reads_a_cad_parts_lugs_from_its_file_not_the_parametric_keys(cad_cell):
    """`twin design`'s root-face check is the parametric part's: for a part from CAD, whose lug
    holes come from its file, a stale `part.lug_yz_m` is no reason to refuse the layout; for the
    parametric part it is."""
    from twin.jobs.dock.predict import view, violations

    off_the_face = {"part.lug_yz_m[0][0]": 3.0}
    parametric = load_scenario(DEFAULT, off_the_face)
    assert any("part.lug_yz_m[0]" in v and "leaves the root face" in v
               for v in violations(parametric, view(parametric)))
    cad = load_scenario(cad_cell / "cell.toml", off_the_face)
    assert not [v for v in violations(cad, view(cad)) if "lug_yz_m" in v]


def _derive():
    import importlib.util

    spec = importlib.util.spec_from_file_location("paper_cell_derive", ROOT / "benchmarks" / "paper_cell.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_lever_of_points_on_a_cylinder_about_the_hole_line_is_its_radius():
    """A known truth: points 0.3 m from a line through three collinear holes (any direction)."""
    derive = _derive()
    u = np.array([0.2, 0.9, -0.1]) / np.linalg.norm([0.2, 0.9, -0.1])
    holes = np.outer([-700.0, 0.0, 700.0], u) + [100.0, 50.0, -30.0]
    a = np.cross(u, [1.0, 0.0, 0.0]); a /= np.linalg.norm(a)
    b = np.cross(u, a)
    t = np.linspace(0.0, 2.0 * np.pi, 9)[:-1]
    pts = holes[1] + 300.0 * (np.outer(np.cos(t), a) + np.outer(np.sin(t), b)) + np.outer(np.linspace(-900, 900, 8), u)
    assert abs(derive.lever(pts, holes) - 0.3) < 1e-9
    assert abs(derive.lever(np.vstack([pts, holes]), holes) - 0.3 * np.sqrt(8 / 11)) < 1e-9


def test_the_paper_cells_span_position_is_the_one_inferred_from_its_calibration_subset():
    """The cell's files are what benchmarks/paper_cell.py infers from the paper's final ΔP / Δθ (0.369 m): the
    reference points as near the hole line as the wing box allows (the bound binds), and the lever
    of the file's points still twice the paper's: the geometry cannot reach it."""
    derive = _derive()
    s = load_scenario(PAPER_CELL)
    shift, lever, (lo, hi) = derive.infer_shift(s.part)
    assert s.part.mount_mm[0] == shift and abs(shift - hi) <= 1.0
    pts = np.loadtxt(ROOT / "scenarios" / "paper_cell" / "part_points.csv", delimiter=",", skiprows=2,
                     usecols=(1, 2, 3))
    assert abs(derive.lever(pts, pts[-3:]) - lever) < 1e-6
    assert 1.5 < lever / derive.LEVER_M < 2.5
