"""One trial of a study or budget run again, as it ran, with its report and recording
(`twin trial DIR INDEX`): the trial an engineer wants to look at — the one that failed, the
worst joint — replayed in the viewer instead of guessed at from its row.

A trial's row depends on its spec alone (`twin.studies.backends`): the scenario it ran (its
fingerprint, kept in the study's meta), the sweep point's or budget setting's overrides and
the redrawn streams (both in the row), and its seed. So the replay rebuilds the spec from the
journal, refuses a scenario edited since, runs it at one BLAS thread as every study trial runs,
and compares its row with the journal's value by value. On the machine and build that ran the
study they agree to the bit (a recording only reads the run); elsewhere the last bits may move
(README, the goldens' tolerances), and the comparison names every figure that did.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from twin.studies.backends import TrialSpec, one_blas_thread, run_trial
from twin.kernel.errors import TwinError
from twin.studies.journal import first_failures, read_journal
from twin.kernel.outdir import make_out_dir

#: What a row holds that no rerun repeats: how long it took.
NOT_COMPARED = ("wall_time_s",)
#: How many failures a study names to look at again, each the first trial with its reason.
FAILURES_NAMED = 3
#: A failure's reason as the study names it, cut to this many characters.
REASON_CHARS = 160


def look_again(rows: list[dict], keys: tuple[str, ...]) -> list[dict]:
    """The trials of one sweep point worth opening: the first to fail for each of the first
    few reasons (`journal.reason_class`: a reason with its numbers out), and the worst trial
    for each of `keys` (the largest value over the trials that succeeded; a tie, the first)."""
    out = []
    for r in list(first_failures(rows).values())[:FAILURES_NAMED]:   # the same fault at other distances is one
        why = r.get("reason") or r.get("status") or "?"
        out.append({"index": r["index"], "why": "failed",
                    "reason": why if len(why) <= REASON_CHARS else why[:REASON_CHARS - 1] + "…"})
    for key in keys:
        have = [r for r in rows if r.get("ok") and isinstance(r.get(key), (int, float))]
        if have:
            worst = max(have, key=lambda r: (r[key], -r["index"]))
            out.append({"index": worst["index"], "why": "largest", "key": key, "value": worst[key]})
    return out


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return type(a) is type(b) and a == b


def compare_rows(journal: dict, again: dict) -> dict:
    """Every figure of the two rows (but `NOT_COMPARED`), value by value and exactly: equal
    floats to the bit, the same type; a key only one row has differs. `again` is taken as the
    journal would hold it (JSON, whose floats round-trip to the bit)."""
    again = json.loads(json.dumps(again))
    keys = [k for k in dict.fromkeys([*journal, *again]) if k not in NOT_COMPARED]
    differing = [{"key": k, "journal": journal.get(k), "replay": again.get(k)}
                 for k in keys if not (k in journal and k in again and _same(journal[k], again[k]))]
    return {"figures": len(keys), "equal": len(keys) - len(differing), "differing": differing}


def _meta(study: Path) -> dict:
    path = study / "study.json"
    if not path.is_file():
        raise TwinError(f"{study}: no study.json there: not a study's or budget's directory")
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise TwinError(f"{path}: not valid JSON ({exc.msg}, line {exc.lineno})") from None


def spec_of(meta: dict, row: dict) -> TrialSpec:
    """The spec the row was run from: the study's scenario, the row's overrides (`sweep.KEY`,
    as the backends write them), redrawn streams (`redraw.NAME`) and seed."""
    overrides = tuple((k[len("sweep."):], v) for k, v in row.items() if k.startswith("sweep."))
    redraw = tuple((k[len("redraw."):], v) for k, v in row.items() if k.startswith("redraw."))
    return TrialSpec(meta["scenario"], overrides, row["point"], row["index"], row["seed"], redraw,
                     fingerprint=meta.get("scenario_sha256", ""))


def find_row(study: Path, index: int, point: int) -> dict:
    rows = read_journal(study / "trials.jsonl")
    for r in rows:
        if r.get("point") == point and r.get("index") == index:
            return r
    points = sorted({r.get("point") for r in rows})
    if point not in points:
        have = ", ".join(map(str, points)) or "none: the journal is empty"
        raise TwinError(f"{study}: no point {point} in its journal (points: {have})")
    indices = sorted(r["index"] for r in rows if r.get("point") == point)
    raise TwinError(f"{study}: no trial {index} at point {point} in its journal (it has {len(indices)}, "
                    f"indices {indices[0]}–{indices[-1]})")


def replay_trial(study, index: int, point: int = 0, out=None, record: bool = True) -> dict:
    """Run trial `index` of sweep point (or budget setting) `point` of the study in `study`
    again, writing its report (and recording) into `out` (default STUDY/trial-POINT-INDEX)."""
    from twin.scenario import fingerprint

    study = Path(study)
    meta = _meta(study)
    row = find_row(study, index, point)
    spec = spec_of(meta, row)
    if not Path(spec.scenario).is_file():
        raise TwinError(f"{spec.scenario}: the study's scenario is not there (a study names it as it was "
                        f"given, relative to where the study ran)")
    if spec.fingerprint and fingerprint(spec.scenario) != spec.fingerprint:
        raise TwinError(f"{spec.scenario}: changed since the study ran (its fingerprint, or that of a file it "
                        f"names, is not the one in {study / 'study.json'}); the trial cannot be run as it ran")
    out = make_out_dir(out if out is not None else study / f"trial-{point}-{index}")
    recording = out / f"{meta.get('job', 'run')}.rrd" if record else None
    with one_blas_thread():   # as every trial of a study runs (`LocalBackend.run`)
        again = run_trial(spec, out=out, record=recording)
    settings = meta.get("settings") or []   # a budget's: each with its label
    result = {"study": str(study), "scenario": spec.scenario, "point": point,
              "setting": settings[point].get("label") if point < len(settings) else None, "index": index, "seed": spec.seed,
              "overrides": dict(spec.overrides), "redraw": dict(spec.redraw), "out": str(out),
              "recording": str(recording) if recording else None, "status": again.get("status"),
              "reason": again.get("reason"), "ok": bool(again.get("ok")),
              "comparison": compare_rows(row, again)}
    # what this directory is: its report.json names the scenario, not the study's overrides
    (out / "trial.json").write_text(json.dumps(result, indent=1))
    return result


__all__ = ["compare_rows", "look_again", "replay_trial", "spec_of"]
