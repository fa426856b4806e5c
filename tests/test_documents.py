"""DIR/report.md of the docking and the inspection runs and of a study (issue 16): Markdown
that renders on its own — every table well formed, every image it links beside it."""

from __future__ import annotations

import re
from pathlib import Path


def check_document(path: Path, tables: int, images: int) -> str:
    text = path.read_text()
    rows = [line for line in text.splitlines() if line.startswith("|")]
    # a table: header, separator, rows with the header's number of (unescaped) cells
    blocks, current = [], []
    for line in text.splitlines() + [""]:
        if line.startswith("|"):
            current.append(line)
        elif current:
            blocks.append(current)
            current = []
    assert len(blocks) >= tables, (len(blocks), path)
    for block in blocks:
        cells = [len(re.split(r"(?<!\\)\|", line)) for line in block]
        assert len(set(cells)) == 1, block
        assert set(block[1].replace("|", "").split()) == {"---"}, block[1]
        assert len(block) >= 3
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert len(links) >= images, links
    for link in links:
        assert (path.parent / link).is_file(), link
    assert rows
    return text


def test_the_docking_run_report(ideal_runs):
    _, _, out = ideal_runs.read(3)
    text = check_document(out / "report.md", tables=3, images=5)   # 2 figures, 3 camera frames
    assert "seed: 3" in text and "status: **docked**" in text and "mujoco" in text
    # it opens with what an engineer signs off, in words (issue 23)
    assert text.startswith("# Fork-lug docking run\n\n**Docked. Sign-off: accepted, 3 of 3 pins would go in")
    assert "\n\n## What the docking achieved\n\n- Will the pins go in? 3 of 3" in text
    assert "Key characteristics: the worst" in text and "The loop's residual" in text
    assert "0.058" in text and "0.0046" in text   # the paper's local figure and Table 2 beside the run's
    # every figure at its unit's resolution (0.1 µm, 1e-5°), the paper's as it prints them
    stages = text.split("## Stages")[1].split("\n\n")[1].splitlines()
    header = [h.strip() for h in stages[0].strip("|").split(" | ")]
    for line in stages[2:]:
        for h, v in zip(header[1:], [c.strip() for c in line.strip("|").split(" | ")][1:]):
            assert v == "—" or re.fullmatch(r"\d+\.\d{4}" if h.endswith("mm") else r"\d+\.\d{5}", v), (h, v)
    fork = next(line for line in text.splitlines() if line.startswith("| fork 1 Δa mm |")).strip("|").split(" | ")
    assert all(re.fullmatch(r"\d+\.\d{4}", c.strip()) for c in fork[1:4]) and fork[5].strip() == "0.026"


def test_the_inspection_run_report(inspect_runs):
    _, _, out = inspect_runs.read(0)
    text = check_document(out / "report.md", tables=2, images=1)
    assert "deviation_map.png" in text and "19.12" in text    # the map, the paper's Table 2


def test_the_study_report(tmp_path):
    from conftest import IDEAL
    from twin.studies.montecarlo import run_study

    run_study(str(IDEAL), trials=2, seed=0, out=tmp_path, workers=1)
    text = check_document(tmp_path / "report.md", tables=1, images=1)
    assert "n too small" in text   # 2 trials: no interval for p95


def test_a_sweeps_report_tables_and_plots_the_coverage_per_point(tmp_path):
    """`--sweep actual.igps_field=1,2`: is the prediction still honest when the datasheet is
    wrong? One row per point (its failures beside it) and a coverage plot."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from twin.reports.document import _coverage_table
    from twin.studies.montecarlo import _coverage_plot

    def point(ratio, cov, failed):
        return {"sweep": {"actual.igps_field": ratio}, "trials": 10, "succeeded": 10 - failed, "failed": failed,
                "uncertainty": {"stages": {"global": {"coverage_95_position": cov, "coverage_95_rotation": cov,
                                                      "nees_mean": 6.0, "trials": 10},
                                           "final": {"coverage_95_position": cov, "coverage_95_rotation": 0.9,
                                                     "nees_mean": 9.5, "trials": 10}}}}
    summary = {"points": [point(1.0, 0.95, 0), point(2.0, 0.6, 3)]}
    (tmp_path / "report.md").write_text("\n".join(["# study", ""] + _coverage_table(summary)))
    text = check_document(tmp_path / "report.md", tables=1, images=0)
    assert "| actual.igps_field = 2 | 10 | 3 (30 %) | 60.0 % |" in text
    _coverage_plot(tmp_path, summary, "actual.igps_field", [1.0, 2.0], plt)
    assert (tmp_path / "coverage.png").stat().st_size > 1000
    assert _coverage_table({"points": [point(1.0, 0.95, 0)]}) == []   # no sweep, no table
    # estimators compared on the same readings: their table per point, a panel per figure
    from twin.reports.document import _estimator_table

    for e, cov in zip(summary["points"], (0.95, 0.8)):
        e["uncertainty"]["by_estimator"] = {
            name: {"trials": 10} | {f"coverage_95_{w}": c for w in ("position", "rotation", "kc", "joint")}
            | {f"coverage_95_{w}_ci95": [c - 0.1, min(c + 0.05, 1.0)] for w in ("position", "rotation", "kc", "joint")}
            for name, c in (("paper", cov), ("joint+VCE", 0.95))}
    rows = _estimator_table(summary["points"][1]["uncertainty"]["by_estimator"])
    assert "| paper | 10 | 80.0 % [70.0, 85.0] | 80.0 % [70.0, 85.0] | 80.0 % [70.0, 85.0] | 80.0 % [70.0, 85.0] |" in rows
    (tmp_path / "coverage.png").unlink()
    _coverage_plot(tmp_path, summary, "actual.igps_field", [1.0, 2.0], plt)
    assert (tmp_path / "coverage.png").stat().st_size > 1000


def _sign_off_report(excess_mm: float, joints_in: int, no_pose: bool) -> dict:
    joint = {"fork": 2, "worst_coaxiality_mm": 0.087, "margins": {"coaxiality_mm": -0.067}}
    return {"sign_off": {"joints": 3, "joints_in": joints_in, "worst_joint": joint,
                         "believed": {"joints_in": 0, "worst_coaxiality_mm": 0.076, "worst_coaxiality_bound_95_mm": 0.147},
                         "kc": {"worst": "P_E7", "worst_mm": 0.293, "tolerance_mm": 0.2, "in_tolerance": False},
                         "floor": {"hole_on_hole_kc_worst_mm": 0.621, "best_kcs_kc_worst_mm": None if no_pose else 0.4,
                                   "no_pose_meets_every_requirement": no_pose, "excess_kc_mm": excess_mm}}}


def test_the_headline_says_why_a_docking_beats_its_floor():
    """A worst KC below the floor is the KCs bought with the joints (the floor keeps every
    joint in, or every hole on its hole): said so, not printed as a negative share."""
    from twin.reports.sign_off import lines

    below = lines(_sign_off_report(-0.328, 0, True))[2]
    assert below.endswith("The worst KC is 0.328 mm closer than that fit leaves it: the docking placed the KCs "
                          "at the joints' expense (3 of 3 out).")
    assert "-0." not in below and "own share" not in below
    assert "closer than that pose leaves it" in lines(_sign_off_report(-0.1, 1, False))[2]
    assert lines(_sign_off_report(-0.001, 3, False))[2].endswith(
        "The docking's own share of the worst KC: none (it lies 0.001 mm closer than that pose, with every joint in).")
    above = lines(_sign_off_report(0.208, 0, True))[2]
    assert above.endswith("The docking's own share of the worst KC: 0.208 mm; the rest is the parts' tolerances.")


def test_the_headline_leads_the_cells_kc_belief_with_what_it_can_vouch_for():
    """The cell's own worst KC comes from the pose its loop drove to the target, near zero by
    construction (0.011 mm where the truth was 0.829 mm): the sentence gives the 95 % bound
    first and names the estimate for what it is, never 'the cell believes 0.011 mm'."""
    from twin.reports.sign_off import lines

    r = _sign_off_report(0.208, 0, True)
    r["sign_off"]["believed"] |= {"kc_worst_mm": 0.011, "kc_worst_bound_95_mm": 1.149}
    kc = lines(r)[1]
    assert kc.endswith("What the cell can vouch for: at most 1.149 mm at 95 % (its own estimate, 0.011 mm, is "
                       "the pose its loop drove to the target).")
    del r["sign_off"]["believed"]["kc_worst_bound_95_mm"]
    assert lines(r)[1].endswith("The cell cannot check it: its own estimate, 0.011 mm, is the pose its loop drove "
                                "to the target.")


def test_the_headline_says_what_the_cells_readings_prove_and_when_none_could():
    """ISO 14253-1: a joint is proven in when its reading lies inside the limits by their 95 %
    uncertainty. Where the coaxiality's 95 % alone exceeds the requirement, the headline says
    no reading can prove it (the measurement, not the docking, is then what to change)."""
    from twin.reports.sign_off import lines

    r = _sign_off_report(0.208, 0, True) | {"requirement": {"coaxiality_mm": 0.020}}
    r["sign_off"]["believed"] |= {"joints_proven_in": 0, "least_coaxiality_95_mm": 0.071}
    assert lines(r)[0].endswith("(worst 0.076 mm, at most 0.147 mm at 95 %); its readings prove 0 of 3 in (ISO "
                                "14253-1: inside the limits by their 95 %), and no reading of its instruments can: its "
                                "95 % of the radial offset, 0.071 mm at the best joint, exceeds the 0.020 mm allowed; "
                                "what would: a probe through the ear bores (`twin capability --choose joint_probe`).")
    # with a bore probe, what it proves instead of what would (issue 44)
    r["sign_off"]["believed"] |= {"probe_coaxiality_proven_in": 1, "probe_coaxiality_95_mm": 0.0053}
    assert lines(r)[0].endswith("exceeds the 0.020 mm allowed; its bore probe proves the coaxiality of 1 of 3 in "
                                "(its 95 %: 0.005 mm).")
    del r["sign_off"]["believed"]["probe_coaxiality_proven_in"]
    r["sign_off"]["believed"] |= {"joints_proven_in": 2, "least_coaxiality_95_mm": 0.004}
    assert lines(r)[0].endswith("its readings prove 2 of 3 in (ISO 14253-1: inside the limits by their 95 %).")
