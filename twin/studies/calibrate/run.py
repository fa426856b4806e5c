"""`twin calibrate SCENARIO LOG…`: each error source's factor on its stated magnitude, learned
from one cell's run logs where the logs observe it, and the scenario overlay that states what
was learned (`calibrated.toml`: `base =` the scenario, the learned magnitudes, the logs'
fingerprints), which `twin dock`, `montecarlo` and `design` take as any scenario."""

from __future__ import annotations

import functools
import hashlib
import json
from pathlib import Path

from twin.jobs.dock.actual import scaled_keys
from twin.kernel.errors import TwinError
from twin.record.runlog import read_runlog, stated
from twin.studies.calibrate.posterior import PRIOR, factor
from twin.studies.calibrate.repeats import NONE, scatter


def _sources(job: str):
    from twin.jobs import for_scenario

    table = for_scenario(job).budget()
    if table is None or not getattr(table, "REPEATED", ()):
        raise TwinError(f"twin calibrate: a {job} scenario's run logs observe no source yet (docs/runlog.md)")
    return table


def calibrate(scenario: str, logs: list[str], out: Path | None = None) -> dict:
    """The learned factors (median, 95 % interval) and what the logs leave unlearned; with `out`,
    calibration.json, report.md and calibrated.toml written there."""
    from twin.scenario import fingerprint, load_scenario

    s = load_scenario(scenario)
    table = _sources(s.job)
    if not logs:
        raise TwinError("twin calibrate: no run logs given")
    sha, ours = fingerprint(scenario), stated(s)
    read = []
    for path in logs:
        log = read_runlog(path)
        theirs = log.header["scenario"]
        if theirs.get("sha256") != sha:
            raise TwinError(f"{path}: a log of {theirs.get('path')} (fingerprint {str(theirs.get('sha256'))[:12]}), "
                            f"not of {scenario} ({sha[:12]}): a cell is calibrated from its own logs")
        if log.header["stated"] != ours:
            differ = sorted(k for k in set(log.header["stated"]) | set(ours) if log.header["stated"].get(k) != ours.get(k))
            raise TwinError(f"{path}: its cell states [{'], ['.join(differ)}] otherwise than {scenario}: "
                            f"a cell is calibrated from its own logs")
        read.append(log)
    learned = {}
    for rep in table.REPEATED:
        sc = sum((scatter(log.records, rep.instruments, rep.gap_s, rep.min_repeats) for log in read), NONE)
        sigma = _value(s, rep.sigma_key) * rep.unit
        q = _value(s, rep.resolution_key) * rep.unit if rep.resolution_key else 0.0
        f = factor(sc, sigma, q)
        learned[rep.source] = {"stated": {rep.sigma_key: _value(s, rep.sigma_key)}, "dof": sc.dof, "sets": sc.sets,
                               "scatter": {"squares_si": sc.squares, "sigma_si": sigma, "resolution_si": q},
                               "factor": {"median": f.median, "lo95": f.lo95, "hi95": f.hi95},
                               "calibrated": _restated(s, rep.source, f.median) if sc.dof else None}
    result = {"scenario": str(scenario), "scenario_sha256": sha,
              "logs": [{"path": str(p), "sha256": hashlib.sha256(Path(p).read_bytes()).hexdigest()} for p in logs],
              "prior": {"factor": list(PRIOR), "kind": "log-uniform"}, "learned": learned,
              "not_learned": [{"source": src.name, "why": "fixed within a run: the logs' repeats do not observe it; "
                               "held at its datasheet value"} for src in table.SOURCES if src.name not in learned]}
    if out is not None:
        _write(out, scenario, result)
    return result


def _restated(s, source: str, f: float) -> dict:
    """The source's magnitudes stated as learned; where the scenario draws its world off its
    statement (`[actual]`, a twin's hidden world), the ratio rescaled so that the world stays
    the one the logs came from (a real cell has no `[actual]`: its world is the world)."""
    out = scaled_keys(s, source, f)
    ratio = getattr(s.actual, source, 1.0)
    if ratio != 1.0:
        out[f"actual.{source}"] = ratio / f
    return out


def _value(s, dotted: str):
    """A scenario key's value in the file's units (`plungers.resolution_um`)."""
    return functools.reduce(getattr, dotted.split("."), s)


def _write(out: Path, scenario: str, result: dict) -> None:
    from twin.reports.calibrate import plot, report_md
    from twin.studies.design.overlay import overlay

    out.mkdir(parents=True, exist_ok=True)
    (out / "calibration.json").write_text(json.dumps(result, indent=2))
    (out / "report.md").write_text(report_md(result) + "\n![prior against posterior](factors.png)\n")
    plot(out / "factors.png", result)
    values = {k: v for src in result["learned"].values() for k, v in (src["calibrated"] or {}).items()}
    comment = "learned by twin calibrate from the run logs (sha256):\n" + "\n".join(
        f"  {log['path']}: {log['sha256']}" for log in result["logs"])
    (out / "calibrated.toml").write_text(overlay(scenario, values, out, Path(scenario).stem + "_calibrated", comment))
