"""The run log (issue 43, item 1): what a real cell's controller logs, and nothing the simulation
alone knows — no true value, pose or geometry, no as-built draw, no [actual] ratio — in a schema
that is read back strictly."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from twin.jobs.dock import run as dock_run
from twin.kernel.errors import DataError
from twin.record import runlog
from twin.scenario import load_scenario

DEFAULT = Path(__file__).resolve().parents[1] / "scenarios" / "fork_lug_docking.toml"


def numbers(value) -> list[float]:
    """Every number in a nested structure (dicts, lists, arrays, dataclasses)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return [x for f in dataclasses.fields(value) for x in numbers(getattr(value, f.name))]
    if isinstance(value, dict):
        return [x for v in value.values() for x in numbers(v)]
    if isinstance(value, (list, tuple)):
        return [x for v in value for x in numbers(v)]
    if isinstance(value, np.ndarray):
        return [float(x) for x in value.ravel()]
    if isinstance(value, (int, float, np.floating)) and not isinstance(value, bool):
        return [float(value)]
    return []


def continuous(values) -> set[float]:
    """The values no drawing would state: not a round number (≤ 9 significant digits), which
    a true value drawn or simulated never is."""
    return {v for v in values if np.isfinite(v) and v != float(f"{v:.9g}")}


def keys(value) -> set[str]:
    if isinstance(value, dict):
        return set(value) | {k for v in value.values() for k in keys(v)}
    if isinstance(value, list):
        return {k for v in value for k in keys(v)}
    return set()


@pytest.fixture(scope="module")
def logged(tmp_path_factory):
    """A default docking with the iGPS field at twice its stated value, its log, and every
    truth its world held: the readings' true values, the as-built draws and geometry, the
    instruments' true poses and intrinsics, the part's true pose at the end."""
    path = tmp_path_factory.mktemp("runlog") / "runlog.jsonl"
    s = load_scenario(DEFAULT, {"actual.igps_field": 2.0, "actual.plungers": 3.0})
    truth: list[float] = []
    kept = {}
    close, readings = dock_run.DockingRun.close, runlog.RunLog.readings

    def keep(self):
        kept["run"] = self
        close(self)

    def collect(self, rs):
        truth.extend(x for r in rs for x in numbers(r.true))
        readings(self, rs)

    dock_run.DockingRun.close, runlog.RunLog.readings = keep, collect
    try:
        report = dock_run.run_dock(s, seed=11, log=path)
    finally:
        dock_run.DockingRun.close, runlog.RunLog.readings = close, readings
    run = kept["run"]
    L = run.cell.layout
    truth += numbers(L.as_built) + numbers(L.hexapod_true) + numbers(L.T_world_base_true)
    truth += numbers(L.T_world_fixture_true) + numbers(run.truth.T_world_part())
    ins = run.ins
    truth += [x for t in ins.igps.transmitters for x in numbers(t.T_world_true)]
    truth += [x for c in ins.cameras.values() for x in numbers(c.T_world_cam_true()) + numbers(c.K_true)]
    truth += [x for t in ins.igps.transmitters for x in numbers(t.field)]
    return s, report, path, continuous(truth)


def test_the_log_holds_what_the_controller_saw_and_no_truth(logged):
    s, report, path, truth = logged
    log = runlog.read_runlog(path)
    assert log.header["job"] == "dock" and log.header["seed"] == report.seed
    assert log.ended["status"] == report.status
    kinds = {r["record"] for r in log.records}
    assert {"reading", "command", "fit", "end"} <= kinds
    kinds_of = {r["instrument"].split("_")[0].rstrip("0123456789") for r in log.of("reading")}
    assert {"igps", "leg", "fork"} <= kinds_of   # the transmitters, the legs' encoders, the plungers
    assert len(log.of("fit")) >= 3 and len(log.of("command")) >= 3
    # the stated magnitudes, never the actual ones; no [actual] table; no key that says truth
    assert log.header["stated"]["igps"]["field_arcsec"] == s.igps.field_arcsec
    assert "actual" not in log.header["stated"]
    text = path.read_text()
    assert not [k for k in keys([json.loads(line) for line in text.splitlines()]) if "true" in k.lower()]
    logged_numbers = continuous(numbers([json.loads(line) for line in text.splitlines()]))
    assert len(truth) > 5000   # the truth it looks for is all there (readings, poses, draws)
    leaked = logged_numbers & truth
    assert not leaked, f"{len(leaked)} true values in the log, e.g. {sorted(leaked)[:3]}"


def test_the_truth_check_finds_a_true_value_written_into_a_log(logged, tmp_path):
    """The check above could fail: one true value written as a reading is found."""
    _, _, path, truth = logged
    bad = tmp_path / "leak.jsonl"
    lines = path.read_text().splitlines()
    leak = {"record": "reading", "t_s": 1.0, "instrument": "igps1", "target": "P_A1",
            "quantities": ["azimuth_rad"], "value": [sorted(truth)[len(truth) // 2]], "fault": None}
    bad.write_text("\n".join([*lines[:-1], json.dumps(leak), lines[-1]]) + "\n")
    found = continuous(numbers([json.loads(line) for line in bad.read_text().splitlines()])) & truth
    assert len(found) == 1


@pytest.mark.parametrize("edit, message", [
    (lambda lines: lines[:-1], None),                                   # cut off: read, no end
    (lambda lines: [lines[0], "{not json", *lines[1:]], "row 2: not a JSON object"),
    (lambda lines: lines[1:], "row 1: a run log starts with its header"),
    (lambda lines: [lines[0], lines[0], *lines[1:]], "row 2: a second header"),
    (lambda lines: [lines[0], '{"record": "reading", "t_s": 1.0}', *lines[1:]],
     "row 2: a reading record without instrument, target, quantities, value, fault"),
    (lambda lines: [lines[0], '{"record": "photo"}', *lines[1:]], "row 2: record 'photo' is not one of"),
    (lambda lines: [*lines, lines[1]], "a record after the run's end"),
    (lambda lines: [lines[0].replace('"version": 1', '"version": 99'), *lines[1:]], "version 99"),
    (lambda lines: [], "an empty run log"),
])
def test_a_bad_log_is_one_line_naming_its_file_and_row(logged, tmp_path, edit, message):
    _, _, path, _ = logged
    bad = tmp_path / "bad.jsonl"
    bad.write_text("\n".join(edit(path.read_text().splitlines())))
    if message is None:
        log = runlog.read_runlog(bad)
        assert log.ended is None and log.records
        return
    with pytest.raises(DataError) as exc:
        runlog.read_runlog(bad)
    assert message in str(exc.value) and str(bad) in str(exc.value) and "\n" not in str(exc.value)


def test_a_study_writes_each_trials_log_on_request(tmp_path):
    from twin.studies.montecarlo import run_study

    summary = run_study(str(DEFAULT), trials=1, seed=5, out=tmp_path / "mc", logs=True)
    (log_file,) = sorted((tmp_path / "mc" / "logs").iterdir())
    log = runlog.read_runlog(log_file)
    assert log_file.name == "point0-trial00000.jsonl"
    assert log.ended["status"] == ("docked" if summary["points"][0]["succeeded"] == 1 else "stopped")
    assert log.header["seed"] != 5   # the trial's own seed, spawned from the study's


def test_an_inspection_study_asked_for_logs_is_refused_before_it_writes(tmp_path):
    from twin.kernel.errors import TwinError
    from twin.studies.montecarlo import run_study

    with pytest.raises(TwinError, match="--logs: inspect studies write no run logs yet"):
        run_study(str(DEFAULT.with_name("aileron_inspection.toml")), trials=1, seed=5, out=tmp_path / "mc", logs=True)
    assert not (tmp_path / "mc").exists()
