"""The terminal table and the figure of `twin budget` (twin.studies.budget): per metric, the sources
ranked by share, with what only each and what all but each leave; where trials failed, each
setting's failure rate and reasons, the sources ranked by the failures they cause, and the
metrics over the trials that docked (conditional on docking)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from twin.reports.resolution import figure, unit_of
from twin.reports.study import outcome_line


#: Each method as a table or figure names it.
METHOD_NAMES = {"oat": "oat", "without": "without (oat's removal half)", "sobol": "sobol"}


def budget_table(result: dict) -> str:
    oat = result["method"] != "sobol"        # oat or its removal half, without: settings of trials
    alone = result["method"] != "without"    # a share alone (sobol: first order)
    size = (f"{result['trials']} trials per setting, {len(result['settings'])} settings" if oat else
            f"{result['trials']} base samples × {len(result['streams']) + 2} runs")
    lines = [f"twin budget {result['scenario']} — {METHOD_NAMES[result['method']]}, seed {result['seed']}, {size}"
             + (f", {result['dropped_trials']} dropped (a failed run)" if result["dropped_trials"] else "")]
    outcome = result.get("settings_outcome") or {}
    failing = any(o["failed"] for o in outcome.values())
    if any(o.get("outcomes") for o in outcome.values()):
        lines += ["", "outcomes per setting (share of its trials, Clopper–Pearson 95 %)"]
        lines += [f"  {label:<28} {outcome_line(o['outcomes'])}" for label, o in outcome.items() if o.get("outcomes")]
    if failing:
        lines += _failures(result, outcome)
    for m, b in result["metrics"].items():
        if not b:
            lines += ["", f"{m}: no shares — no trial index docked in every setting (they need pairs)"]
            if failing:
                lines += [f"  conditional on docking, {label}: "
                          + (f"RMS {figure(c['rms'], unit_of(m))}, p95 {figure(c['p95'], unit_of(m))} over "
                             f"{c['trials']} docked" if c else "none docked")
                          for label, o in outcome.items() for c in [o["conditional_on_docking"].get(m)]]
            continue
        u = unit_of(m)
        head = (f"{m}: RMS all on {figure(b['rms_all'], u)}, all off {figure(b['rms_none'], u)}; p95 all on "
                f"{figure(b['p95_all'], u)}" if oat else f"{m}: mean {figure(b['mean'], u)}, std {figure(b['std'], u)}")
        if failing:
            head += f" — over the {b['trials']} {'trial indices' if oat else 'base samples'} that docked " \
                    "in every setting (conditional on docking)"
        lines += ["", head]
        if b.get("adequate") is False:
            what = "trials a setting" if oat else "base samples"
            lines.append(f"  too few {what} for these intervals to rank anything (widest ±"
                         f"{b['widest_half_width'] * 100:.0f} points of share): {b['base_needed_is']} --trials {b['base_needed']} "
                         f"reach ±10" + (f" ({b['trials']} trials give a bootstrap of {math.comb(2 * b['trials'] - 1, b['trials'])} "
                                         f"distinct resamples)" if oat and b["base_needed_is"] == "at least" else ""))
        cols = [(f"{'share %':>8} {'95 % interval':>17}", lambda r: _share(r, "share"), alone),
                (f"{'total %':>8} {'95 % interval':>17}", lambda r: _share(r, "total_share"), True),
                (f"{'p95 alone':>10}", lambda r: f"{figure(r['p95_only'], u):>10}", oat and alone),
                (f"{'p95 without':>12}", lambda r: f"{figure(r['p95_without'], u):>12}", oat)]
        cols = [(head, cell) for head, cell, shown in cols if shown]
        lines.append(f"  {'source':<18}" + "".join(f" {head}" for head, _ in cols))
        lines += [f"  {r['source']:<18}" + "".join(f" {cell(r)}" for _, cell in cols) for r in b["sources"]]
    return "\n".join(lines)


def _share(r: dict, key: str) -> str:
    """A share and its 95 % interval, in percent."""
    lo, hi = r[f"{key}_ci"]
    return f"{r[key] * 100:8.1f} [{lo * 100:6.1f}, {hi * 100:6.1f}]"


def _failures(result: dict, outcome: dict) -> list[str]:
    lines = ["", "failures per setting (a figure of its own: the metrics below are over the trials that docked; "
             "`twin trial DIR INDEX --point P` runs the first of a reason again, with its recording)"]
    for label, o in outcome.items():
        ci = o["failure_rate_ci95"]
        reason = next(iter(o["reasons"]), "")
        first = (o.get("first_failed") or {}).get(reason)
        lines.append(f"  {label:<28} {o['failed']:>4} of {o['trials']:<4} {o['failure_rate'] * 100:5.1f} % "
                     f"[{ci[0] * 100:5.1f}, {ci[1] * 100:5.1f}]" + (f"  {reason}" if reason else "")
                     + (f" (first: trial {first} --point {o['point']})" if first is not None else ""))
    ranking = result.get("failure_ranking")
    if ranking:
        lines += ["sources by the failures they cause (failure rate with only it on, less with none; total: all "
                  "on less without it)"]
        lines += [f"  {r['source']:<18} " + ("" if r["failure_share_alone"] is None else
                                               f"alone {r['failure_share_alone'] * 100:+6.1f} %  ")
                  + f"total {r['failure_share_total'] * 100:+6.1f} %" for r in ranking]
    return lines


def plot(path: Path, result: dict) -> None:
    """A ranked bar chart per metric: each source's share with its interval, and the total
    (with interactions) as an outline; the `without` method's totals, which have no share
    alone, as the bars."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    metrics = [m for m, b in result["metrics"].items() if b]
    if not metrics:
        return
    alone = result["method"] != "without"
    n = len(result["metrics"][metrics[0]]["sources"])
    fig, axes = plt.subplots(1, len(metrics), figsize=(4.2 * len(metrics), 0.35 * n + 1.6), squeeze=False)
    for ax, m in zip(axes[0], metrics):
        rows = result["metrics"][m]["sources"][::-1]
        y = np.arange(len(rows))
        key = "share" if alone else "total_share"
        share = np.array([r[key] for r in rows]) * 100
        lo = np.array([r[f"{key}_ci"][0] for r in rows]) * 100
        hi = np.array([r[f"{key}_ci"][1] for r in rows]) * 100
        ax.barh(y, share, color="tab:blue", xerr=[np.maximum(share - lo, 0), np.maximum(hi - share, 0)],
                label={"sobol": "first order", "oat": "alone"}.get(result["method"], "total"))
        if alone:
            ax.barh(y, [r["total_share"] * 100 for r in rows], fill=False, edgecolor="k", lw=0.8,
                    label="total")
        ax.set_yticks(y, [r["source"] for r in rows], fontsize=8)
        ax.set_xlabel("share [%]")
        ax.set_title(m.replace(".true.", " ").replace("_", " "), fontsize=9)
        ax.axvline(0, color="k", lw=0.5)
    axes[0][0].legend(fontsize=7, loc="lower right")
    size = "base samples" if result["method"] == "sobol" else "trials per setting"
    fig.suptitle(f"{METHOD_NAMES[result['method']]} budget of {Path(result['scenario']).name} (seed {result['seed']}, "
                 f"{result['trials']} {size})", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def print_sources(sources: dict[str, str], streams: dict[str, str], as_json: bool) -> None:
    """`twin budget --list`: the job's switchable sources (oat) and random streams (sobol)."""
    if as_json:
        import json

        print(json.dumps({"sources": sources, "streams": streams}, indent=2))
        return
    print("sources (oat):")
    for name, what in sources.items():
        print(f"  {name:<18} {what}")
    print("random streams (sobol):")
    for name, what in streams.items():
        print(f"  {name:<18} {what}")
