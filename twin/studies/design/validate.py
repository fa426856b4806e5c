"""The design proven by simulation: full Monte Carlo studies of the layouts on the same trial
seeds (`twin.studies.montecarlo`), their p95s with the order-statistics interval, and the paired gain with a
bootstrap interval over the common trials, beside what the prediction said."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from twin.studies.journal import read_journal
from twin.scenario import fingerprint
from twin.studies.montecarlo import percentile_ci, run_study

#: The study's per-trial figures each prediction is checked against [mm].
METRICS = {
    "worst_coaxiality_p95_mm": "final.joints.true_worst_coaxiality_mm",
    "floor_worst_coaxiality_p95_mm": "floor.hole_on_hole.worst_coaxiality_mm",
    "worst_kc_p95_mm": "final.kc.true_worst_mm",
    "floor_worst_kc_p95_mm": "floor.hole_on_hole.kc_worst_mm",
}
BOOTSTRAP = 2000


def study(scenario: Path, trials: int, seed: int, studies: Path, name: str, workers: int, progress=None) -> list[dict]:
    """The layout's study in `studies`/NAME-FINGERPRINT, resumed where it is there: a design
    run again into the same directory reuses the trials of a layout it already studied, and a
    layout that changed (another design.toml, an edited base) gets a study of its own instead
    of trials mixed from two layouts."""
    out = studies / f"{name.replace(' ', '_')}-{fingerprint(scenario)[:12]}"
    run_study(str(scenario), trials=trials, seed=seed, out=out, workers=workers, resume=True, progress=progress)
    # one row per trial index (a trial journaled twice, e.g. re-run after a resume, counts once)
    return sorted({r["index"]: r for r in read_journal(out / "trials.jsonl")}.values(), key=lambda r: r["index"])


def figures(rows: list[dict]) -> dict:
    """Per metric: p95 and its 95 % interval over the trials that docked; the failures."""
    out = {"trials": len(rows), "docked": sum(r.get("status") == "docked" for r in rows),
           "failures": sorted({str(r.get("reason")) for r in rows if r.get("status") != "docked"})}
    for name, key in METRICS.items():
        v = np.array([r[key] for r in rows if r.get(key) is not None and r.get("status") == "docked"], float)
        out[name] = {"p95": float(np.percentile(v, 95)) if len(v) else None, "ci95": percentile_ci(v, 0.95),
                     "n": int(len(v))}
    return out


def paired_gain(base: list[dict], other: list[dict], key: str, seed: int) -> dict:
    """p95(other) − p95(base) over the trial indices both docked, with a paired bootstrap 95 %."""
    a = {r["index"]: r.get(key) for r in base if r.get("status") == "docked"}
    b = {r["index"]: r.get(key) for r in other if r.get("status") == "docked"}
    common = sorted(i for i in a if i in b and a[i] is not None and b[i] is not None)
    if len(common) < 20:
        return {"difference": None, "ci95": None, "n": len(common)}
    x, y = np.array([a[i] for i in common]), np.array([b[i] for i in common])
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, len(common), (BOOTSTRAP, len(common)))
    d = np.percentile(y[idx], 95, axis=1) - np.percentile(x[idx], 95, axis=1)
    return {"difference": float(np.percentile(y, 95) - np.percentile(x, 95)),
            "ci95": [float(np.percentile(d, 2.5)), float(np.percentile(d, 97.5))], "n": len(common)}
