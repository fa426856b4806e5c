"""`twin trial`: one trial of a study or budget run again as it ran, with its report and
recording, and its row compared with the journal's."""

import json

import numpy as np
import pytest

from conftest import DEFAULT
from twin.front.cli import main
from twin.studies.journal import read_journal
from twin.studies.replay import compare_rows, look_again, spec_of
from twin.studies.montecarlo import run_study


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """Two sweep points of one trial each (cheap renders keep it short; the points differ in
    what the cameras see, so their rows differ)."""
    out = tmp_path_factory.mktemp("study")
    run_study(str(DEFAULT), trials=1, seed=3, out=out, sweeps=["camera.downscale=0.25,0.5"])
    return out


def test_a_trial_run_again_is_the_journals_to_the_bit_with_its_report_and_recording(study, capsys):
    rows = {r["point"]: r for r in read_journal(study / "trials.jsonl")}
    assert compare_rows(rows[0], rows[1])["differing"]   # the point's override matters
    rc = main(["trial", str(study), "0", "--point", "1"])
    assert rc == (0 if rows[1]["ok"] else 3)
    printed = capsys.readouterr().out
    assert "camera.downscale = 0.5" in printed and "bit for bit" in printed
    out = study / "trial-1-0"
    told = json.loads((out / "trial.json").read_text())
    assert told["comparison"]["differing"] == [] and told["comparison"]["figures"] > 200
    assert told["seed"] == rows[1]["seed"] and told["overrides"] == {"camera.downscale": 0.5}
    assert json.loads((out / "report.json").read_text())["seed"] == rows[1]["seed"]
    assert (out / "dock.rrd").stat().st_size > 10_000   # the recording of the whole run
    # the study names it among the trials to look at again, with the command
    summary = json.loads((study / "summary.json").read_text())
    assert {it["index"] for it in summary["points"][1]["look_again"]} == {0}
    assert f"twin trial {study} INDEX --point 1" in (study / "report.md").read_text()


def test_one_ulp_or_a_missing_figure_is_named_as_a_difference():
    row = {"point": 0, "index": 2, "seed": 5, "status": "docked", "a_mm": 0.1, "b_deg": 1e-3, "n": 3,
           "wall_time_s": 2.0}
    assert compare_rows(row, dict(row, wall_time_s=9.0)) == {"figures": 7, "equal": 7, "differing": []}
    moved = dict(row, a_mm=float(np.nextafter(0.1, 1.0)))
    assert [d["key"] for d in compare_rows(row, moved)["differing"]] == ["a_mm"]
    gone = {k: v for k, v in row.items() if k != "b_deg"}
    assert [d["key"] for d in compare_rows(row, gone)["differing"]] == ["b_deg"]
    assert [d["key"] for d in compare_rows(row, dict(row, n=3.0))["differing"]] == ["n"]   # a count is not a float
    assert compare_rows(dict(row, a_mm=float("nan")), dict(row, a_mm=float("nan")))["differing"] == []


def test_the_spec_comes_from_the_row_overrides_redraws_and_seed_included():
    meta = {"scenario": "s.toml", "scenario_sha256": "abc"}
    row = {"point": 4, "index": 7, "seed": 11, "sweep.igps.field_arcsec": 0.0, "sweep.dock.trajectory": "quintic",
           "redraw.igps_noise": 3, "final.true.position_error_mm": 0.2}
    spec = spec_of(meta, row)
    assert (spec.scenario, spec.point, spec.index, spec.seed, spec.fingerprint) == ("s.toml", 4, 7, 11, "abc")
    assert spec.overrides == (("igps.field_arcsec", 0.0), ("dock.trajectory", "quintic"))
    assert spec.redraw == (("igps_noise", 3),)


def test_the_trials_to_look_at_again_are_the_worst_and_the_first_of_each_failure():
    rows = [{"index": 0, "ok": True, "x_mm": 0.2, "y_mm": 0.5},
            {"index": 1, "ok": False, "reason": "collision watch: lug1"},
            {"index": 2, "ok": True, "x_mm": 0.7, "y_mm": 0.5},
            {"index": 3, "ok": False, "reason": "collision watch: lug1"},
            {"index": 6, "ok": False, "reason": "collision watch: lug1 0.048 mm apart"},
            {"index": 7, "ok": False, "reason": "collision watch: lug1 0.090 mm apart"},   # the same fault
            {"index": 4, "ok": False, "reason": "no circle found"},
            {"index": 5, "ok": True, "x_mm": 0.1, "y_mm": None}]
    items = look_again(rows, ("x_mm", "y_mm"))
    assert [(it["index"], it["why"], it.get("key")) for it in items] == [
        (1, "failed", None), (4, "failed", None), (6, "failed", None), (2, "largest", "x_mm"),
        (0, "largest", "y_mm")]  # a tie: the first
    assert items[3]["value"] == 0.7


def _fake_study(tmp_path, scenario, sha=None, rows=({"point": 0, "index": 0, "seed": 1, "ok": True},)):
    from twin.scenario import fingerprint

    (tmp_path / "study.json").write_text(json.dumps(
        {"scenario": str(scenario), "scenario_sha256": sha or fingerprint(scenario), "seed": 0, "job": "dock"}))
    (tmp_path / "trials.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    return tmp_path


@pytest.mark.parametrize("case, expected", [
    ("no study", "no study.json there"),
    ("no such trial", "no trial 5 at point 0 in its journal (it has 1, indices 0–0)"),
    ("no such point", "no point 2 in its journal (points: 0)"),
    ("scenario gone", "the study's scenario is not there"),
    ("scenario edited", "changed since the study ran"),
])
def test_a_trial_that_cannot_be_run_as_it_ran_is_one_clear_line_and_exit_2(tmp_path, capsys, case, expected):
    scenario = tmp_path / "cell.toml"
    text = f'base = "{DEFAULT}"\n'
    scenario.write_text(text)
    study = tmp_path / "study"
    study.mkdir()
    args = ["trial", str(study), "0"]
    if case != "no study":
        _fake_study(study, scenario)
    if case == "no such trial":
        args[2] = "5"
    if case == "no such point":
        args += ["--point", "2"]
    if case == "scenario gone":
        scenario.unlink()
    if case == "scenario edited":
        scenario.write_text(text + "\n[dock]\ntolerance_mm = 0.02\n")
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expected in err[0], err
    assert not (study / "trial-0-0").exists()   # nothing ran
