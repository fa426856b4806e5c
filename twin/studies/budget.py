"""Error budgets (`twin budget`): which error source limits a job's accuracy.

The sources are the job's switchable error sources (`twin.jobs.<job>.sources`: a name, a
line of description and the scenario keys that switch it off). Three methods:

- `oat` (one at a time): every trial index i is run, with the same seed (common random
  numbers), with all sources on, all off, each source alone on and each source alone off.
  A metric's budget is its mean square — the true error's second moment about zero, the
  target, so that a fixed bias counts beside the scatter; for independent sources it adds
  up. A source's share "alone" is (MS(only it) − MS(none)) / (MS(all) − MS(none)); its
  share "total" is (MS(all) − MS(all but it)) / (MS(all) − MS(none)), which also holds its
  interactions. The 95 % intervals are percentile bootstraps over the trial indices, paired
  across the settings as the trials are. Beside each share stand the RMS and p95 of the
  metric with only that source on, and without it: what removing it would leave.
- `without` (the removal half of `oat`): all on, all off and each source alone off, 2 + k
  settings instead of 2 + 2k. It gives each source's total share and what removing it would
  leave, the question of what to change, at about half the cost; not the share alone. Its
  settings are trials of `oat`'s: the same seed gives the same totals to the bit.
- `sobol`: Saltelli's design and Sobol's first-order and total indices of each metric's
  variance (SALib's `sample.sobol` and `analyze.sobol`, with their bootstrap intervals). The
  factors are the job's random streams (`twin.kernel.seeding.Streams`): a design value u ∈ [0, 1)
  of a factor is the seed of that stream, so the variance decomposed is that of the draws
  themselves; every evaluation of one base sample shares the rest of its trial's seed.
  Sources that draw nothing (bending, thermal, fixed offsets) carry no variance and are not
  factors: their bias is in the `oat` budget.

Every trial is journaled (DIR/trials.jsonl) as `twin montecarlo` does, and `--resume`
runs only what is missing.
"""

from __future__ import annotations

import collections
import csv
import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from twin.kernel.errors import TwinError
from twin.studies.journal import first_failures, open_journal, reason_class, run_missing
from twin.studies.montecarlo import TrialSpec, outcome_shares, share_ci, trial_seed
from twin.studies.sweeps import check_counts

METHODS = ("oat", "without", "sobol")
#: Bootstrap resamples for the `oat` intervals (and SALib's for `sobol`).
RESAMPLES = 2000


@dataclasses.dataclass(frozen=True)
class Setting:
    label: str       # "all", "none", "only NAME", "without NAME"
    overrides: tuple[tuple[str, object], ...]


def oat_settings(sources, alone: bool = True) -> list[Setting]:
    """All on, all off, then each source alone on (unless not `alone`: the `without` method)
    and alone off."""
    off = lambda chosen: tuple((k, v) for s in chosen for k, v in s.off.items())  # noqa: E731
    out = [Setting("all", ()), Setting("none", off(sources))]
    for s in sources:
        if alone:
            out.append(Setting(f"only {s.name}", off([o for o in sources if o is not s])))
        out.append(Setting(f"without {s.name}", off([s])))
    return out


def oat_budget(sources, values: dict[str, np.ndarray], seed: int, level: float = 0.95) -> dict:
    """Each source's share of the mean square of one metric, from `values[label]`: the metric
    per trial index (the same indices, in the same order, for every setting). Without the
    "only" settings (the `without` method) the shares alone are None."""
    sq = {k: np.asarray(v, float) ** 2 for k, v in values.items()}
    two_sided = all(f"only {s.name}" in sq for s in sources)
    n = len(sq["all"])
    if n < 2:
        raise TwinError("an oat budget needs at least 2 trials in every setting")
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(1,)))
    boot = rng.integers(0, n, (RESAMPLES, n))

    def shares(idx):
        ms = {k: v[idx].mean(axis=-1) for k, v in sq.items()}
        # nothing to share when the sources change nothing (NaN, not a division warning)
        total = np.where(ms["all"] - ms["none"] > 0, ms["all"] - ms["none"], np.nan)
        alone = {s.name: (ms[f"only {s.name}"] - ms["none"]) / total for s in sources} if two_sided else None
        tot = {s.name: (ms["all"] - ms[f"without {s.name}"]) / total for s in sources}
        return ms, alone, tot

    ms, alone, tot = shares(np.arange(n))
    b_ms, b_alone, b_tot = shares(boot)
    q = [(1 - level) / 2 * 100, (1 + level) / 2 * 100]
    rows = []
    for s in sources:
        without = np.sqrt(sq[f"without {s.name}"])
        rows.append({"source": s.name, "description": s.description,
                     "share": float(alone[s.name]) if two_sided else None,
                     "share_ci": [float(x) for x in np.percentile(b_alone[s.name], q)] if two_sided else None,
                     "total_share": float(tot[s.name]),
                     "total_share_ci": [float(x) for x in np.percentile(b_tot[s.name], q)],
                     "rms_only": float(math.sqrt(ms[f"only {s.name}"])) if two_sided else None,
                     "p95_only": float(np.percentile(np.sqrt(sq[f"only {s.name}"]), 95)) if two_sided else None,
                     "rms_without": float(math.sqrt(ms[f"without {s.name}"])),
                     "p95_without": float(np.percentile(without, 95))})
    rows.sort(key=lambda r: -r["share" if two_sided else "total_share"])
    return {"trials": n, "rms_all": float(math.sqrt(ms["all"])), "rms_none": float(math.sqrt(ms["none"])),
            "p95_all": float(np.percentile(np.sqrt(sq["all"]), 95)),
            "p95_none": float(np.percentile(np.sqrt(sq["none"]), 95)), "sources": rows}


def sobol_problem(streams: dict[str, str]) -> dict:
    return {"num_vars": len(streams), "names": list(streams), "bounds": [[0.0, 1.0]] * len(streams)}


def sobol_design(streams: dict[str, str], base: int, seed: int) -> np.ndarray:
    """Saltelli's design (SALib) of `base` samples, without second-order terms: base·(D + 2)
    rows, each base sample's D + 2 rows together."""
    from SALib.sample import sobol as sobol_sample

    if base < 2 or base & (base - 1):
        raise TwinError(f"--trials {base}: a sobol budget's base sample count must be a power of 2, at least 2")
    return sobol_sample.sample(sobol_problem(streams), base, calc_second_order=False, scramble=True, seed=seed)


def stream_seed(u: float) -> int:
    """The stream seed a design value u ∈ [0, 1) stands for: the same u, the same draws."""
    return int(u * 2.0**53)


def sobol_budget(streams: dict[str, str], y: np.ndarray, seed: int, level: float = 0.95) -> dict:
    """First-order and total indices of one metric's variance (SALib), from its values in the
    design's row order."""
    from SALib.analyze import sobol as sobol_analyze

    y = np.asarray(y, float)
    res = sobol_analyze.analyze(sobol_problem(streams), y, calc_second_order=False, num_resamples=RESAMPLES,
                                conf_level=level, seed=seed)
    rows = []
    for k, name in enumerate(streams):
        s1, c1, st, ct = (float(res[key][k]) for key in ("S1", "S1_conf", "ST", "ST_conf"))
        rows.append({"source": name, "description": streams[name], "share": s1, "share_ci": [s1 - c1, s1 + c1],
                     "total_share": st, "total_share_ci": [st - ct, st + ct]})
    rows.sort(key=lambda r: -r["share"])
    return {"trials": len(y), "std": float(np.std(y)), "mean": float(np.mean(y)), "sources": rows}


# --------------------------------------------------------------------------- the command

def sources_of(job, names: list[str] | None):
    mod = job.budget()
    if mod is None:
        raise TwinError(f"job {job.name!r} has no error sources to budget")
    sources, streams = mod.SOURCES, dict(mod.STREAMS)
    if names:
        known = {s.name for s in sources}
        bad = [n for n in names if n not in known and n not in streams]
        if bad:
            raise TwinError(f"--sources: no source named {bad[0]!r} (sources: {', '.join(known)}; "
                            f"streams: {', '.join(streams)})")
        sources = tuple(s for s in sources if s.name in names)
        streams = {k: v for k, v in streams.items() if k in names}
    return mod, sources, streams


def run_budget(scenario: str, *, method: str, trials: int, seed: int, out: Path, workers: int = 1,
               backend: str = "local", address: str | None = None, resume: bool = False,
               sources: list[str] | None = None, progress=None) -> dict:
    from twin.jobs import for_scenario
    from twin.scenario import fingerprint, load_scenario

    if method not in METHODS:
        raise TwinError(f"--method {method!r} is not valid (valid: {', '.join(METHODS)})")
    check_counts(trials, workers, 2, 100000)
    base = load_scenario(scenario)
    job = for_scenario(base.job)
    mod, chosen, streams = sources_of(job, sources)
    meta = {"kind": "budget", "scenario": str(scenario), "scenario_sha256": fingerprint(scenario), "seed": seed,
            "job": base.job, "method": method, "trials": trials}
    fp = meta["scenario_sha256"]
    if method != "sobol":
        if not chosen:
            raise TwinError(f"--sources: an {method} budget needs at least one source")
        settings = oat_settings(chosen, alone=method == "oat")
        for st in settings:  # every setting must be a valid scenario: one clear line, before any run
            load_scenario(scenario, dict(st.overrides))
        meta["settings"] = [{"label": st.label, "overrides": dict(st.overrides)} for st in settings]
        # index-major: a budget stopped part way has whole trial indices (every setting) done
        specs = [TrialSpec(str(scenario), st.overrides, p, i, trial_seed(seed, i), fingerprint=fp)
                 for i in range(trials) for p, st in enumerate(settings)]
    else:
        if not streams:
            raise TwinError("--sources: a sobol budget needs at least one random stream")
        X = sobol_design(streams, trials, seed)
        meta["streams"] = streams
        per = len(streams) + 2
        specs = [TrialSpec(str(scenario), (), 0, r, trial_seed(seed, r // per),
                           tuple((k, stream_seed(u)) for k, u in zip(streams, X[r])), fingerprint=fp)
                 for r in range(len(X))]
    # an oat budget's trial i is the same whatever N (its seed is trial_seed(seed, i)): a resume
    # may ask for more trials; a sobol design depends on its N
    rows = open_journal(out, meta, resume, ("kind", "scenario", "scenario_sha256", "seed", "method") +
                        (("settings",) if method != "sobol" else ("streams", "trials")))
    run_missing(out, specs, rows, workers, backend, address, progress)
    latest = {(r["point"], r["index"]): r for r in rows}
    outcomes = job.impl().OUTCOMES
    result = (_oat(chosen, settings, latest, trials, mod.METRICS, seed, outcomes) if method != "sobol"
              else _sobol(streams, latest, len(specs), mod.METRICS, seed, outcomes))
    result = {**meta, **result}
    write_outputs(out, result)
    return result


def _oat(sources, settings, latest, trials, metrics, seed, outcomes=()) -> dict:
    # paired: a trial index counts only where it ran in every setting
    ok = [i for i in range(trials) if all(latest.get((p, i), {}).get("ok") for p in range(len(settings)))]
    failed = trials - len(ok)
    per_metric = {}
    for m in metrics:
        values = {st.label: np.array([latest[(p, i)][m] for i in ok]) for p, st in enumerate(settings)}
        per_metric[m] = oat_budget(sources, values, seed) if len(ok) >= 2 else None
        if per_metric[m] is not None:
            per_metric[m] |= oat_adequacy(per_metric[m])
    by_setting = {st.label: [latest[(p, i)] for i in range(trials) if (p, i) in latest] for p, st in enumerate(settings)}
    return {"dropped_trials": failed, "paired_trials": len(ok), "metrics": per_metric,
            "settings_outcome": {label: setting_outcome(rows, metrics, outcomes) for label, rows in by_setting.items()},
            "failure_ranking": failure_ranking(sources, by_setting)}


def setting_outcome(rows: list[dict], metrics, outcomes=()) -> dict:
    """One setting on its own: how often it failed and why, each metric over its trials that
    docked — conditional on docking (a setting whose every trial fails has none) — and the
    share of each of the job's `outcomes` (right, raised, silent, stopped)."""
    fails = [r for r in rows if not r.get("ok")]
    reasons = collections.Counter(reason_class(r.get("reason")) for r in fails)
    first = first_failures(rows)   # each reason's first trial, to be run again (`twin trial`)
    cond = {}
    for m in metrics:
        v = np.array([r[m] for r in rows if r.get("ok") and r.get(m) is not None], float)
        cond[m] = {"trials": len(v), "rms": float(np.sqrt(np.mean(v ** 2))),
                   "p95": float(np.percentile(v, 95))} if len(v) else None
    return {"trials": len(rows), "failed": len(fails),
            "failure_rate": len(fails) / len(rows) if rows else None,
            "failure_rate_ci95": share_ci(len(fails), len(rows)) if rows else None,
            "reasons": dict(reasons.most_common()), "point": rows[0]["point"] if rows else None,
            "first_failed": {k: first[k]["index"] for k in reasons},
            "conditional_on_docking": cond} | ({"outcomes": outcome_shares(rows, outcomes)} if outcomes and rows else {})


def failure_ranking(sources, by_setting: dict[str, list[dict]]) -> list[dict]:
    """Each source by the failures it causes, as the mean square is shared: alone, the failure
    rate with only it on less that with none (None without the "only" settings); total, with
    all on less that without it."""
    rate = {k: (sum(not r.get("ok") for r in v) / len(v) if v else np.nan) for k, v in by_setting.items()}
    only = lambda s: rate.get(f"only {s.name}")  # noqa: E731
    out = [{"source": s.name, "failure_rate_only": only(s),
            "failure_share_alone": None if only(s) is None else only(s) - rate["none"],
            "failure_share_total": rate["all"] - rate[f"without {s.name}"]} for s in sources]
    return sorted(out, key=lambda r: (-(r["failure_share_alone"] or 0.0), -r["failure_share_total"]))


def _sobol(streams, latest, n_rows, metrics, seed, outcomes=()) -> dict:
    # a failed evaluation breaks its base sample's block: the block goes, the rest stays paired
    per = len(streams) + 2
    n_base = n_rows // per
    blocks = [b for b in range(n_base) if all(latest.get((0, b * per + k), {}).get("ok") for k in range(per))]
    per_metric = {}
    for m in metrics:
        y = np.array([latest[(0, b * per + k)][m] for b in blocks for k in range(per)])
        per_metric[m] = sobol_budget(streams, y, seed) if len(blocks) >= 2 else None
        if per_metric[m] is not None:
            per_metric[m] |= adequacy(per_metric[m], n_base)
    rows = [latest[(0, r)] for r in range(n_rows) if (0, r) in latest]
    return {"dropped_trials": n_base - len(blocks), "metrics": per_metric,
            "settings_outcome": {"design": setting_outcome(rows, metrics, outcomes)}}


#: A Sobol index's 95 % interval half-width that still ranks sources: ±10 points of share.
SOBOL_HALF_WIDTH = 0.10
#: Below this many base samples SALib's bootstrap intervals are too rough to extrapolate from
#: (one index's can be ±10⁵ points at 4): the N needed is then the rule below, a lower bound.
SOBOL_EXTRAPOLATE_FROM = 64
#: An index whose estimator spreads by about its whole range (1) per base sample reaches
#: ±SOBOL_HALF_WIDTH at (1.96 / 0.1)² ≈ 384 samples: 512, the low end of the 500–1000s that
#: Saltelli et al. (2010, Comput. Phys. Commun. 181, 259) use.
SOBOL_RULE_BASE = 512


def half_widths(b: dict) -> np.ndarray:
    """Every share's and total share's 95 % interval half-width (upper side) in a budget (the
    `without` method has no share alone)."""
    return np.array([r[f"{k}_ci"][1] - r[k] for r in b["sources"] for k in ("share", "total_share")
                     if r[k] is not None], float)


def adequacy(b: dict, n_base: int) -> dict:
    """Whether the indices' intervals mean anything: the widest half-width against
    SOBOL_HALF_WIDTH, and the base sample count that would bring the typical one there (the
    intervals narrow as 1/√N), as a power of 2 — at a tiny N, the rule's lower bound."""
    halves = half_widths(b)
    half = max(halves)
    if n_base < SOBOL_EXTRAPOLATE_FROM:
        need, how = float(SOBOL_RULE_BASE), "at least"
    else:
        need, how = n_base * (float(np.median(halves)) / SOBOL_HALF_WIDTH) ** 2, "about"
    return {"widest_half_width": float(half), "adequate": bool(half <= SOBOL_HALF_WIDTH),
            "base_needed": int(2 ** math.ceil(math.log2(max(need, 2.0)))), "base_needed_is": how}


#: A percentile bootstrap over n paired trial indices has C(2n − 1, n) distinct resamples; with
#: fewer than RESAMPLES its 2.5 and 97.5 % points are a few repeated values (n = 2: 3 of them),
#: not an interval. 8 is the least n with RESAMPLES (C(15, 8) = 6435).
OAT_BOOTSTRAP_FROM = next(n for n in range(2, 100) if math.comb(2 * n - 1, n) >= RESAMPLES)


def oat_adequacy(b: dict) -> dict:
    """Whether an oat budget's intervals rank its sources: the widest half-width against
    SOBOL_HALF_WIDTH (the same ±10 points), and the trials that would bring the widest one
    there (the intervals narrow as 1/√n); below OAT_BOOTSTRAP_FROM trials there is no interval
    to extrapolate from, and that count is the lower bound."""
    n = b["trials"]
    halves = half_widths(b)
    if not np.isfinite(halves).any():   # the sources change nothing: no share to rank
        return {"widest_half_width": None, "adequate": None}
    half = float(np.nanmax(halves))
    if n < OAT_BOOTSTRAP_FROM:
        need, how = float(OAT_BOOTSTRAP_FROM), "at least"
    else:
        need, how = n * (half / SOBOL_HALF_WIDTH) ** 2, "about"
    return {"widest_half_width": half, "adequate": bool(n >= OAT_BOOTSTRAP_FROM and half <= SOBOL_HALF_WIDTH),
            "base_needed": int(math.ceil(need)), "base_needed_is": how}


def write_outputs(out: Path, result: dict) -> None:
    from twin.reports.budget import plot

    (out / "budget.json").write_text(json.dumps(result, indent=1))
    with open(out / "budget.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["metric", "source", "description", "share", "share_lo", "share_hi", "total_share",
                    "total_share_lo", "total_share_hi", "rms_only", "p95_only", "rms_without", "p95_without"])
        for m, b in result["metrics"].items():
            for r in (b or {}).get("sources", []):   # blank: no share alone (without), no RMS (sobol)
                values = [r["share"], *(r["share_ci"] or (None, None)), r["total_share"], *r["total_share_ci"],
                          *(r.get(k) for k in ("rms_only", "p95_only", "rms_without", "p95_without"))]
                w.writerow([m, r["source"], r["description"], *("" if v is None else v for v in values)])
    plot(out / "budget.png", result)
