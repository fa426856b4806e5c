"""`twin fit`, `twin circle`, `twin tour`: output on good data, one clear line on bad data."""

import json

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from twin.front.cli import main
from twin.kernel.synthetic import hole_image


def _write(path, names, pts_mm):
    with open(path, "w") as f:
        f.write("name,x,y,z\n")
        for n, p in zip(names, pts_mm):
            f.write(f"{n},{float(p[0])!r},{float(p[1])!r},{float(p[2])!r}\n")
    return str(path)


@pytest.fixture
def point_files(tmp_path):
    rng = np.random.default_rng(30)
    a = rng.uniform(-2000, 2000, (9, 3))
    R = Rotation.from_euler("xyz", [0.5, -1.0, 20.0], degrees=True).as_matrix()
    t = np.array([120.0, -45.0, 310.0])
    b = a @ R.T + t + rng.normal(0, 0.01, a.shape)
    b[3] += [0.8, -0.3, 0.2]  # one blunder of ~0.9 mm
    names = [f"P{i}" for i in range(9)]
    return _write(tmp_path / "from.csv", names, a), _write(tmp_path / "to.csv", names, b), R, t


def test_fit_json_recovers_transform_and_names_the_blunder(point_files, capsys):
    f, t_csv, R, t = point_files
    assert main(["fit", f, t_csv, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["gross_errors"] == ["P3"]
    clean = out["without_gross_errors"]
    assert np.allclose(clean["rotation"], R, atol=1e-5)
    assert np.allclose(clean["translation_mm"], t, atol=0.05)
    assert np.allclose(clean["angles_xyz_deg"], [0.5, -1.0, 20.0], atol=1e-3)
    assert clean["rms_mm"] < 0.03 < out["all_points"]["rms_mm"]
    assert [r["name"] for r in clean["residuals"] if not r["used"]] == ["P3"]


def test_fit_similarity_reports_scale(point_files, tmp_path, capsys):
    f, _, R, t = point_files
    names = [f"P{i}" for i in range(9)]
    a = np.loadtxt(f, delimiter=",", skiprows=1, usecols=(1, 2, 3))
    to = _write(tmp_path / "scaled.csv", names, (1 + 30e-6) * a @ R.T + t)
    assert main(["fit", f, to, "--model", "similarity", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["all_points"]["scale_ppm"] == pytest.approx(30.0, abs=1e-6)
    assert out["gross_errors"] == []


@pytest.mark.parametrize("rows,msg", [
    ("name,x,y,z\nA,0,0,0\nB,1,0,0\n", "at least 3"),
    ("name,x,y,z\nA,0,0,0\nB,1,1,1\nC,2,2,2\nD,3,3,3\n", "collinear"),
    ("name,x,y,z\nA,0,0,0\nA,1,0,0\nC,0,1,0\n", "duplicate point name 'A'"),
    ("name,x,y,z\nA,0,0,0\nB,1,zero,0\nC,0,1,0\n", "column y of 'B' is not a number"),
    ("name,x,y\nA,0,0\n", "lacks column"),
])
def test_fit_bad_input_is_one_line(tmp_path, capsys, rows, msg):
    p = tmp_path / "bad.csv"
    p.write_text(rows)
    assert main(["fit", str(p), str(p)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("twin: error:") and msg in err and "\n" not in err


def test_circle_command(tmp_path, capsys):
    img = hole_image(640, 520, (300.25, 240.75), 150.0, rng=np.random.default_rng(31), noise=2.0)
    path = str(tmp_path / "hole.png")
    cv2.imwrite(path, img)
    assert main(["circle", path, "--radius-px", "150", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["method"] == "paper"
    assert abs(out["centre_u_px"] - 300.25) < 0.05 and abs(out["centre_v_px"] - 240.75) < 0.05
    blank = str(tmp_path / "blank.png")
    cv2.imwrite(blank, np.full((300, 300), 90, np.uint8))
    assert main(["circle", blank]) == 2
    assert "no circle found" in capsys.readouterr().err
    assert main(["circle", str(tmp_path / "missing.png")]) == 2
    assert "cannot read" in capsys.readouterr().err


def test_tour_command(tmp_path, capsys):
    rng = np.random.default_rng(32)
    pts = rng.uniform(0, 1000, (40, 3))
    names = [f"Q{i}" for i in range(40)]
    path = _write(tmp_path / "pts.csv", names, pts)
    assert main(["tour", path, "--seed", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert sorted(out["order"]) == sorted(names) and out["seed"] == 3
    idx = [names.index(n) for n in out["order"]]
    closed = np.sum(np.linalg.norm(pts[idx] - pts[np.roll(idx, -1)], axis=1))
    assert out["length_mm"] == pytest.approx(closed, rel=1e-9)
    assert main(["tour", path, "--seed", "3", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["order"] == out["order"]


def test_fit_with_sigma_refuses_point_sets_that_do_not_fit_one_transform(tmp_path, capsys):
    """Issue 14: half the points moved by one transform, half by another (1.4–6 mm apart),
    σ = 0.05 mm given: the fit must say the kept points are many σ off (exit 2), not drop
    two and report a fit. The same points moved by one transform with that noise: exit 0."""
    rng = np.random.default_rng(4)
    a = rng.uniform(-1500, 1500, (10, 3))
    R1 = Rotation.from_euler("xyz", [0.0, 0.0, 5.0], degrees=True).as_matrix()
    R2 = Rotation.from_euler("xyz", [0.0, 0.0, 5.1], degrees=True).as_matrix()
    b = np.vstack([a[:5] @ R1.T, a[5:] @ R2.T + [2.0, -1.0, 0.5]])
    names = [f"P{i}" for i in range(10)]
    f, t = _write(tmp_path / "a.csv", names, a), _write(tmp_path / "b.csv", names, b)
    assert main(["fit", f, t, "--sigma-mm", "0.05", "--json"]) == 2
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert out["consistent_with_sigma"] is False and out["chi2_per_dof"] > 10
    assert "mutually inconsistent" in captured.err and "Traceback" not in captured.err
    # without σ too: the halves are two motions, named, not five blunders (issue 41's consensus)
    assert main(["fit", f, t, "--json"]) == 2
    out = json.loads(capsys.readouterr().out)
    assert sorted([out["second_motion"], sorted(set(names) - set(out["second_motion"]))]) == [names[:5], names[5:]]
    good = a @ R1.T + rng.normal(0, 0.05, a.shape)
    g = _write(tmp_path / "g.csv", names, good)
    assert main(["fit", f, g, "--sigma-mm", "0.05", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["consistent_with_sigma"] is True and 0.3 < out["chi2_per_dof"] < 3.0


@pytest.mark.parametrize("argv", [
    ["dock", "{ideal}", "--no-record"], ["inspect", "{inspection}", "--no-record"], ["measure", "{ideal}"],
    ["montecarlo", "{ideal}", "--trials", "1"], ["budget", "{ideal}", "--trials", "2"],
    ["design", "{default}", "--vary", "dock.tilt_source=faces,centres"],
])
def test_an_output_directory_that_cannot_be_made_is_one_line_before_anything_runs(tmp_path, capsys, argv):
    """--out under a file: one line naming the directory and why, exit 2 (before the run, not
    a traceback after it)."""
    from conftest import DEFAULT, IDEAL, ROOT
    from twin.front.cli import main

    (tmp_path / "a_file").write_text("")
    paths = {"ideal": str(IDEAL), "default": str(DEFAULT), "inspection": str(ROOT / "scenarios/aileron_inspection.toml")}
    assert main([a.format(**paths) for a in argv] + ["--out", str(tmp_path / "a_file" / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"twin: error: {tmp_path / 'a_file' / 'out'}: cannot make the output directory there (Not a directory)"]


def test_fit_of_the_papers_table_1_as_printed_names_its_slips(tmp_path, capsys):
    """Issue 41: the docking paper's Table 1 through `twin fit` as a user would run it (the
    printed columns, no σ) fitted all six points at 45.5 mm RMS and named no gross error. The
    project found the slips by hand (scenarios/paper_cell/README.md): P3, P5, P6 agree to 1 µm;
    P2's assembly z and P4's assembly y lost their minus signs; P1 is explained by no slip."""
    from twin.kernel import paper

    names = [f"P{i}" for i in range(1, 7)]
    f = _write(tmp_path / "moving.csv", names, paper.TABLE1_MOVING_MM)
    t = _write(tmp_path / "assembly.csv", names, paper.TABLE1_ASSEMBLY_MM)
    assert main(["fit", f, t, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["gross_errors"] == ["P1", "P2", "P4"]
    assert out["without_gross_errors"]["rms_mm"] < 0.002
    why = {g["name"]: g["agrees_if"] for g in out["slips"]}
    assert why["P1"] == []
    assert [(s["side"], s["axis"], s["kind"]) for s in why["P2"][:1]] == [("to", "z", "sign")]
    assert [(s["side"], s["axis"], s["kind"]) for s in why["P4"][:1]] == [("to", "y", "sign")]
    assert main(["fit", f, t]) == 0
    text = capsys.readouterr().out
    assert "P2: " in text and "reads -32.148 for the printed 32.148 (a lost or added minus sign)" in text
