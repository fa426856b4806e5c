"""What `twin design` writes: design.json (everything, with the seed), report.md (the
before/after table, predicted beside simulated, each beside its floor), convergence.png and
a snapshot of each layout."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from twin.studies.design.search import INFEASIBLE, OBJECTIVES

ROWS = (("worst joint's coaxiality", "worst_coaxiality_p95_mm", "floor_worst_coaxiality_p95_mm"),
        ("worst key characteristic", "worst_kc_p95_mm", "floor_worst_kc_p95_mm"))


def _mm(v, nd=3) -> str:
    return "—" if v is None else f"{v:.{nd}f}"


def _sim(fig: dict | None, name: str) -> str:
    if not fig or fig.get(name, {}).get("p95") is None:
        return "—"
    f = fig[name]
    ci = f"({f['ci95'][0]:.3f}–{f['ci95'][1]:.3f})" if f["ci95"] else "(n too small for an interval)"
    return f"{f['p95']:.3f} {ci}"


def report(result: dict) -> str:
    obj_text = OBJECTIVES[result["objective"]][0]
    lines = [f"# `twin design` of {result['scenario']}", "",
             f"Seed {result['seed']}. Objective: the predicted p95 of {obj_text} "
             f"(`{result['objective']}`), from the covariance through the chain (`jobs/dock/predict.py`, "
             "no simulation inside the search); differential evolution, "
             f"{result['search']['evaluations']} evaluations ({result['search']['distinct']} distinct layouts), "
             f"{result['search']['generations']} generations, {result['search']['seconds']:.0f} s.", "",
             "| variable | base | design | bounds |", "|---|---|---|---|"]
    for v in result["variables"]:
        b = f"{v['lo']:g}–{v['hi']:g}" if not v["choices"] else ", ".join(map(str, v["choices"]))
        lines.append(f"| `{v['key']}` | {v['base']} | {result['design']['values'][v['key']]} | {b} |")
    lines += ["", f"The design overlay: `{result['overlay']}` (only the changed keys).", ""]
    ref = result.get("refused") or {}
    if ref.get("layouts"):
        lines += [f"{ref['layouts']} of the layouts tried were refused; the most common reasons: "
                  + "; ".join(f"{r} ({n}×)" for r, n in ref["reasons"].items()) + ".", ""]
    val = result.get("validation") or {}
    cols = [("base", result["base"]), ("design", result["design"])]
    if result.get("random_best"):
        cols.append(("best of random", result["random_best"]))
    lines += ["## Before and after (p95, mm; the floor: a perfect hole-on-hole fit of the same parts)", "",
              "| figure | " + " | ".join(f"{n}: predicted | {n}: simulated (95 % interval)" for n, _ in cols) + " |",
              "|---|" + "---|---|" * len(cols)]
    for label, key, floor_key in ROWS:
        for lab, k in ((label, key), (f"{label}: floor", floor_key)):
            cells = []
            for n, e in cols:
                pred = (e.get("prediction") or {}).get(k)
                cells += [_mm(pred), _sim(val.get(n), k)]
            lines.append(f"| {lab} | " + " | ".join(cells) + " |")
    if val:
        lines += ["", f"Simulated: {val['trials']} trials a layout on the same trial seeds (study seed "
                  f"{val['seed']}); p95s over the trials that docked (conditional on docking): "
                  + "; ".join(f"{n} {val[n]['docked']} of {val[n]['trials']} docked"
                              + (f" ({', '.join(val[n]['failures'])})" if val[n]["failures"] else "")
                              for n, _ in cols if n in val) + ".", ""]
        for g in val.get("gains", []):
            inside = g["inside"]
            lines.append(f"- {g['layout']} against the {g.get('against', 'base')}, {g['figure']}: predicted "
                         f"{g['predicted']:+.3f} mm, "
                         f"simulated {_mm(g['simulated'], 3)} mm (paired bootstrap 95 % "
                         f"{_mm(g['ci95'][0]) if g['ci95'] else '—'} to {_mm(g['ci95'][1]) if g['ci95'] else '—'}); "
                         + (f"no interval from {g['n']} paired trials: the prediction is not tested."
                            if inside is None else f"the prediction is {'inside' if inside else 'OUTSIDE'} the interval."))
    lines += ["", "## What limits each layout (predicted p95 with one source group alone on, mm)", "",
              "| source group | base: worst coaxiality | base: worst KC | design: worst coaxiality | design: worst KC |",
              "|---|---|---|---|---|"]
    ab, ad = (result[n]["prediction"].get("alone_p95_mm", {}) for n in ("base", "design"))
    for g in sorted(ab, key=lambda g: -ab[g]["worst_coaxiality"]):
        d = ad.get(g, {})
        lines.append(f"| {g} | {ab[g]['worst_coaxiality']:.3f} | {ab[g]['worst_kc']:.3f} | "
                     f"{_mm(d.get('worst_coaxiality'))} | {_mm(d.get('worst_kc'))} |")
    lines += ["", "## Which instrument observes which degree of freedom of the part, and how well", "",
              "From the joint model's Jacobian at the design's docked pose: each instrument's observations with "
              "every prior (its own systematic errors count), the 1σ it alone gives each DOF of the part against "
              "the fixture (µrad; µm at the lug holes' centroid); — where it does not see it.", ""]
    for n in ("base", "design"):
        obs = result[n]["prediction"].get("observed_1sigma_urad_um", {})
        if not obs:
            continue
        dofs = list(next(iter(obs.values())))
        lines += [f"{n}:", "", "| instrument | " + " | ".join(dofs) + " |", "|---|" + "---|" * len(dofs)]
        for g, v in obs.items():
            lines.append(f"| {g} | " + " | ".join("—" if x is None else f"{x:.1f}" for x in v.values()) + " |")
        lines.append("")
    r = result.get("random") or {}
    if r:
        lines += ["", f"Random feasible layouts in the same bounds: {r['n']} drawn; the best predicted "
                  f"{_mm(r['best'])} mm, the median {_mm(r['median'])} mm; the design {_mm(result['design']['objective'])} mm."]
    lines += ["", "![convergence](convergence.png)", "", "Layouts: `snapshot_base.png`, `snapshot_design.png`."]
    return "\n".join(lines) + "\n"


def convergence_plot(path: Path, result: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    hist = np.array(result["history"], float)
    ok = hist < INFEASIBLE
    best = result["search"]["best_per_generation"]
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
    i = np.flatnonzero(ok)
    ax[0].plot(i, hist[ok], ".", ms=2, alpha=0.5, label=f"each feasible evaluation ({ok.sum()} of {len(hist)})")
    if ok.any():
        ax[0].plot(i, np.minimum.accumulate(hist[ok]), lw=1.5, label="best so far")
    ax[0].set_xlabel("evaluation")
    ax[0].set_ylabel(f"predicted p95 [mm]: {result['objective']}")
    ax[0].legend(fontsize=8)
    ax[1].plot(np.arange(1, len(best) + 1), best, "o-")
    ax[1].set_xlabel("generation")
    ax[1].set_ylabel("best of the population [mm]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def snapshot(scenario: str, path: Path) -> None:
    import cv2

    from twin.cell import snapshot
    from twin.cell import build_cell
    from twin.scenario import load_scenario

    cell = build_cell(load_scenario(scenario))
    image = snapshot.render(cell.model, cell.data, snapshot.OVERVIEW, width=960, height=640)
    cv2.imwrite(str(path), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))


def write(out: Path, result: dict) -> None:
    (out / "design.json").write_text(json.dumps(result, indent=2, default=float))
    (out / "report.md").write_text(report(result))
    convergence_plot(out / "convergence.png", result)
