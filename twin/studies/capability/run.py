"""`twin capability SCENARIO`: the two studies of a measurement system's capability, run as one
journal (`DIR/trials.jsonl`, `--resume`, `twin trial`): point 0, the type-1 study, `runs` dockings
of one as-built cell (the seed of the reproducibility study's trial 0) with only the instruments'
random errors drawn anew (the job's RANDOM redraws: the same calibrated instruments, as a shop
repeats a measurement); point 1, the reproducibility study, `trials` cells drawn anew with the
trial seeds of `twin montecarlo --seed S` (common seeds: its trial i is this study's)."""

from __future__ import annotations

import json
from pathlib import Path

from twin.kernel.errors import TwinError
from twin.kernel.jsonable import plain
from twin.kernel.seeding import child_seed
from twin.studies.backends import TrialSpec
from twin.studies.capability.analysis import REPRO, TYPE1, analyse
from twin.studies.journal import open_journal, run_missing
from twin.studies.montecarlo import trial_seed
from twin.studies.sweeps import check_counts


def redraw_seed(study_seed: int, repeat: int, stream: int) -> int:
    """The seed of a type-1 repeat's redrawn stream: a branch of SeedSequence(S) apart from the
    trials' (spawn key (1, repeat, stream); `trial_seed` uses (index,))."""
    return child_seed(study_seed, 1, repeat, stream)


def specs(scenario: str, fp: str, seed: int, runs: int, trials: int, random: tuple[str, ...],
          overrides: tuple = ()) -> list[TrialSpec]:
    world = trial_seed(seed, 0)
    one = [TrialSpec(scenario, overrides, TYPE1, i, world,
                     tuple((k, redraw_seed(seed, i, j)) for j, k in enumerate(random)), fingerprint=fp)
           for i in range(runs)]
    return one + [TrialSpec(scenario, overrides, REPRO, i, trial_seed(seed, i), fingerprint=fp) for i in range(trials)]


def check_arguments(runs, trials, workers, target_pfa) -> None:
    """A study's counts and its sought risk, each a clear line before anything is made."""
    check_counts(trials, workers, 2, 100000)
    if isinstance(runs, bool) or not isinstance(runs, int) or not 2 <= runs <= 100000:
        raise TwinError(f"--runs {runs!r} is not valid (valid: an integer from 2 to 100000)")
    if not 0.0 < target_pfa < 0.5:
        raise TwinError(f"--max-false-accept {target_pfa * 100:g} is not valid (valid: a percentage above 0 and below 50)")


def run_capability(scenario: str, *, runs: int, trials: int, seed: int, out: Path, workers: int = 1,
                   backend: str = "local", address: str | None = None, resume: bool = False,
                   target_pfa: float = 0.02, progress=None, overrides: dict | None = None) -> dict:
    """`overrides`: scenario keys set for every trial (a catalogue entry, `choose`)."""
    from twin.jobs import for_scenario
    from twin.scenario import fingerprint, load_scenario

    check_arguments(runs, trials, workers, target_pfa)
    base = load_scenario(scenario, overrides)
    job = for_scenario(base.job)
    mod = job.budget()
    decisions, random = getattr(mod, "DECISIONS", ()), getattr(mod, "RANDOM", ())
    if not decisions:
        raise TwinError(f"{scenario}: a {base.job} cell makes no decision `twin capability` can study "
                        f"(a job lists them as DECISIONS)")
    fp = fingerprint(scenario)
    meta = {"kind": "capability", "scenario": str(scenario), "scenario_sha256": fp, "seed": seed, "job": base.job,
            "runs": runs, "trials": trials, "world_seed": trial_seed(seed, 0), "redrawn": list(random),
            "max_false_accept": target_pfa, "overrides": dict(overrides or {})}
    rows = open_journal(out, meta, resume, ("kind", "scenario", "scenario_sha256", "seed", "redrawn", "overrides"))
    run_missing(out, specs(str(scenario), fp, seed, runs, trials, random, tuple(sorted((overrides or {}).items()))),
                rows, workers, backend, address, progress)
    latest = {(r["point"], r["index"]): r for r in rows}
    rows = [latest[k] for k in sorted(latest) if (k[0] == TYPE1 and k[1] < runs) or (k[0] == REPRO and k[1] < trials)]
    result = {**meta, "docked": {"type1": sum(bool(r.get("ok")) for r in rows if r["point"] == TYPE1),
                                 "reproducibility": sum(bool(r.get("ok")) for r in rows if r["point"] == REPRO)},
              "decisions": analyse(rows, decisions, target_pfa)}
    write_outputs(out, result)
    return result


def write_outputs(out: Path, result: dict) -> None:
    from twin.reports.capability import markdown
    from twin.studies.capability.plot import oc_plot

    slim = {**result, "decisions": [{k: v for k, v in d.items() if k != "oc"} for d in result["decisions"]]}
    # strict JSON: a perfect measurement's ∞ (TUR, Cg) and an undefined figure are null
    (out / "capability.json").write_text(json.dumps(plain(slim), indent=1, allow_nan=False))
    oc_plot(out / "oc.png", result)
    (out / "report.md").write_text(markdown(result))

