"""The docking twin beside the paper it twins, as the paper measured (issues 13 and 24): Monte
Carlo studies of the default cell and of the paper's own cell (scenarios/paper_cell.toml),
untuned, with common seeds, written to docs/validation.md.

    python benchmarks/validation.py [--trials 200] [--variant-trials 60] [--budget-trials 20]
                                    [--workers 2] [--seed 13] [--out DIR]
    python benchmarks/validation.py --from DIR      # summarise the studies already run in DIR

DIR holds <scenario>/ for both cells, <scenario><suffix>/ for each variant of the procedure
(VARIANTS) and budget_<scenario>/ for each cell; about 1 h 40 min on 2 cores with the defaults.

Each figure stands four ways: the paper's; the twin's as the paper measured it — after the
global stage the iGPS re-measurement through eq. 20–22 (the stage's own estimate), after the
local stage the iGPS measuring again and the design model fitted to it (the deviation range of
Fig. 10), per fork the plungers' and cameras' estimates (Tables 2 and 3) — as the median and
p5–p95 over the docked trials; the truth beside it; and the floor, what a perfect hole-on-hole
fit of the same as-built parts would score. A figure whose paper value lies outside the twin's
re-measured p5–p95 is listed with the error sources that an oat budget of that cell
(`twin budget SCENARIO --method oat`) finds largest in it, and each variant of
the procedure stands beside the default on the same seeds.
Magnitudes are the scenarios', chosen from their sources (docs/error-sources.md) before this was
run.
"""

from __future__ import annotations

import argparse
import collections
import json
from pathlib import Path

import numpy as np

from twin import paper
from twin.budget import reason_class
from twin.journal import read_journal

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = {"default": "fork_lug_docking", "paper's cell": "paper_cell"}
DOC = ROOT / "docs" / "validation.md"


def rows(study: Path) -> list[dict]:
    return read_journal(study / "trials.jsonl")


def spread(trials: list[dict], key: str | None) -> np.ndarray:
    if key is None:
        return np.zeros(0)
    v = [abs(r[key]) for r in trials if r.get("ok") and isinstance(r.get(key), (int, float))]
    return np.asarray([x for x in v if np.isfinite(x)], float)


def cell(v: np.ndarray, digits: int) -> str:
    if not len(v):
        return "—"
    lo, med, hi = np.percentile(v, [5, 50, 95])
    return f"{med:.{digits}f} ({lo:.{digits}f}–{hi:.{digits}f})"


#: (figure, paper, re-measured key, true key, floor key, digits, budget metric of the re-measured key)
def figures() -> list[tuple]:
    g, f = "global", "final"
    out = [
        ("global ΔP mm (eq. 22)", paper.GLOBAL[0], f"{g}.estimated.position_error_mm", f"{g}.true.position_error_mm",
         None, 3, "global.estimated.position_error_mm"),
        ("global Δθ ° (eq. 22)", paper.GLOBAL[1], f"{g}.estimated.angle_error_deg", f"{g}.true.angle_error_deg",
         None, 4, "global.estimated.angle_error_deg"),
        ("global \\|θ\\| ° (the rigid rotation)", None, f"{g}.estimated.rotation_deg", f"{g}.true.rotation_deg",
         None, 4, None),
        ("global deviation range ± mm (Fig. 10a)", paper.DEVIATION_RANGE_MM["global"],
         f"{g}.estimated.deviation_range_mm", f"{g}.true.deviation_range_mm", None, 3, None),
        # as the paper measures (issue 41): P_A and P_E read again, each point where it was measured
        ("final ΔP mm (eq. 22), each point measured", paper.LOCAL[0], f"{f}.remeasured_points.position_error_mm",
         f"{f}.true.position_error_mm", "floor.hole_on_hole.position_error_mm", 3, "final.true.position_error_mm"),
        ("final Δθ ° (eq. 22), each point measured", paper.LOCAL[1], f"{f}.remeasured_points.angle_error_deg",
         f"{f}.true.angle_error_deg", "floor.hole_on_hole.angle_error_deg", 4, "final.true.rotation_deg"),
        # the budget decomposes the final truth, not its re-measurement: named as such
        ("final ΔP mm (eq. 22), P_A's fit extrapolated (not the paper's)", paper.LOCAL[0],
         f"{f}.remeasured.position_error_mm", f"{f}.true.position_error_mm",
         "floor.hole_on_hole.position_error_mm", 3, "final.true.position_error_mm"),
        ("final Δθ ° (eq. 22), P_A's fit extrapolated (not the paper's)", paper.LOCAL[1],
         f"{f}.remeasured.angle_error_deg", f"{f}.true.angle_error_deg",
         "floor.hole_on_hole.angle_error_deg", 4, "final.true.rotation_deg"),
        ("final \\|θ\\| ° (the rigid rotation)", None, f"{f}.remeasured.rotation_deg", f"{f}.true.rotation_deg",
         "floor.hole_on_hole.rotation_deg", 4, None),
        ("final deviation range ± mm (Fig. 10b)", paper.DEVIATION_RANGE_MM["local"],
         f"{f}.remeasured.deviation_range_mm", f"{f}.true.deviation_range_mm",
         "floor.hole_on_hole.deviation_range_mm", 3, None),
        ("final worst joint's radial offset mm (coaxiality Ø = 2×)", None, "final.joints.believed_worst_coaxiality_mm",
         "final.joints.true_worst_coaxiality_mm", "floor.hole_on_hole.worst_coaxiality_mm", 3, None),
        # the cell's own KC figure after the local stage is the loop's residual, not a re-measurement
        ("final worst KC mm (issue 23)", None, None, "final.kc.true_worst_mm", "floor.hole_on_hole.kc_worst_mm", 3, None),
    ]
    keys = (("alpha_deg", "α °", paper.ANGLES_DEG, 0, 4), ("gamma_deg", "γ °", paper.ANGLES_DEG, 1, 4),
            ("da_mm", "Δa mm", paper.CENTRES_MM, 0, 3), ("db_mm", "Δb mm", paper.CENTRES_MM, 1, 3),
            ("dc_mm", "Δc mm", paper.CENTRES_MM, 2, 3))
    for phase, table in (("before", "Tables 2, 3 before"), ("after", "Tables 2, 3 after")):
        for k in (1, 2, 3):
            for key, label, ref, i, digits in keys:
                out.append((f"{table}: fork {k} {label}", ref[k][phase][i], f"forks_{phase}.fork{k}.estimated.{key}",
                            f"forks_{phase}.fork{k}.true.{key}", None, digits, None))
    return out


def outcome(trials: list[dict]) -> str:
    ok = sum(1 for r in trials if r.get("ok"))
    reasons = collections.Counter(reason_class(r.get("reason") or r.get("status")) for r in trials if not r.get("ok"))
    text = f"{ok} of {len(trials)} docked"
    if reasons:
        text += " (" + "; ".join(f"{n} × {why}" for why, n in reasons.most_common()) + ")"
    return text


def budget_lines(budget: dict | None, metric: str | None) -> str:
    """The oat budget's largest shares of a metric, with their 95 % intervals."""
    b = ((budget or {}).get("metrics") or {}).get(metric) if metric else None
    if not b:
        return "not decomposed by the budget"
    top = b["sources"][:3]
    return "; ".join(f"{r['source']} {100 * r['share']:.0f} % [{100 * r['share_ci'][0]:.0f}, "
                     f"{100 * r['share_ci'][1]:.0f}]" for r in top)


def document(studies: dict[str, list[dict]], budgets: dict[str, dict], seed: int | None) -> str:
    names = list(studies)
    head = ["figure", "paper"]
    for n in names:
        head += [f"{n}: as re-measured", f"{n}: truth", f"{n}: floor (hole on hole)"]
    lines = ["# The docking twin against the paper, as the paper measured",
             "",
             "Written by `python benchmarks/validation.py` (do not edit by hand). Each cell is the median "
             "and, in brackets, p5–p95 over the docked trials of a Monte Carlo study with every error source "
             "on, at the magnitudes of docs/error-sources.md, untuned; both studies use the same trial seeds "
             f"(study seed {seed}).",
             "",
             "- *as re-measured*: what the cell's own instruments report, as the paper measured it. After the "
             "global stage, the iGPS re-measurement of the part against the measured fixture through eq. 20–22; "
             "after the local stage, the iGPS measuring the part again, the design model fitted to its receivers "
             "(Fig. 10's deviation range is the largest |Δp| of the fitted model's named points P_A, P_E, P_R); "
             "per fork, the plungers' and cameras' estimate (Tables 2 and 3, magnitudes).",
             "- *truth*: the simulation's, against the fixture as built.",
             "- *floor*: a perfect hole-on-hole fit of the same as-built lugs and forks (issue 23): what a docking "
             "scores with every pin home. The docking itself does not align the holes, so it may score less than "
             "the floor in ΔP and the KCs, and more in coaxiality.",
             ""]
    for n in names:
        lines.append(f"- {n} ({SCENARIOS[n]}.toml): {outcome(studies[n])}.")
    lines += ["", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    outside = []
    for label, ref, est, true, floor, digits, metric in figures():
        row = [label, "—" if ref is None else f"{ref:g}"]
        for n in names:
            e = spread(studies[n], est)
            row += [cell(e, digits), cell(spread(studies[n], true), digits), cell(spread(studies[n], floor), digits)]
            if ref is not None and len(e):
                lo, hi = np.percentile(e, [5, 95])
                if not lo <= ref <= hi:
                    outside.append((n, label, ref, lo, hi, metric))
        lines.append("| " + " | ".join(row) + " |")
    lines += ["", "## Where the twin and the paper differ by more than the twin's p5–p95", ""]
    if budgets:
        lines += ["The sources named are the largest shares (alone) of the figure's mean square in an oat budget of "
                  "the cell (" + "; ".join(f"{n}: `budget_{SCENARIOS[n]}`, seed {b.get('seed')}, {b.get('trials')} "
                                           f"trial indices a setting, {b.get('paired_trials')} of them docked in "
                                           "every setting" for n, b in budgets.items())
                  + "; conditional on docking), with their 95 % bootstrap intervals.", ""]
    for n, label, ref, lo, hi, metric in outside:
        side = "below" if ref < lo else "above"
        lines.append(f"- {n}, {label}: the paper's {ref:g} lies {side} the twin's p5–p95 ({lo:.4g}–{hi:.4g}). "
                     + (f"Budget of `{metric}`: {budget_lines(budgets[n], metric)}." if metric and n in budgets
                        else ""))
    if "paper's cell" in budgets:
        lines += reading(studies, budgets["paper's cell"])
    return "\n".join(lines) + "\n"


def _share(budget: dict, metric: str, source: str) -> str:
    for r in budget["metrics"][metric]["sources"]:
        if r["source"] == source:
            return f"{100 * r['share']:.0f} % [{100 * r['share_ci'][0]:.0f}, {100 * r['share_ci'][1]:.0f}]"
    return "—"


def _alone(budget: dict, metric: str, source: str) -> float:
    return next(r["p95_only"] for r in budget["metrics"][metric]["sources"] if r["source"] == source)


def _median(trials: list[dict], key: str) -> float:
    v = spread(trials, key)
    return float(np.median(v)) if len(v) else float("nan")


def reading(studies: dict[str, list[dict]], budget: dict) -> list[str]:
    """What the table says, with its numbers from the studies and the budget: the analysis of
    issue 24 (each sentence names the effect and the figure that shows it)."""
    p = studies["paper's cell"]
    g_est, g_true = "global.estimated.position_error_mm", "global.true.position_error_mm"
    lam = [abs(r[f"forks_before.fork{k}.estimated.{a}"]) for r in p if r.get("ok") for k in (1, 2, 3)
           for a in ("alpha_deg", "gamma_deg")]
    return [
        "", "## Reading", "",
        f"- **The paper's re-measurement cannot see the iGPS's systematic field.** In the paper's cell the field "
        f"is {_share(budget, g_est, 'igps_field')} of the re-measured global ΔP and {_share(budget, g_true, 'igps_field')} "
        f"of the true one: the stage moved the part until the same field agreed with itself. So the re-measured "
        f"figure (median {_median(p, g_est):.3f} mm) understates the truth ({_median(p, g_true):.3f} mm); a cell "
        "validated as the paper measured is better on paper than in the joint.",
        f"- **Global ΔP is above the paper's 0.16 mm** by what happens after the last measurement at the stand-off: "
        f"the AGV ({_share(budget, g_est, 'agv')}; {_alone(budget, g_est, 'agv'):.3f} mm at p95 with it alone on) and "
        f"the single re-measuring sweep's noise ({_share(budget, g_est, 'igps_noise')}). The AGV's share is its "
        "wheels' compliance: the part's weight moves 150 mm forward during the insertion, the base tilts on its "
        "wheels (400 kg × 0.15 m against 4 × 5 N/µm at ±0.75 m: 5e-5 rad), and the insertion runs open-loop on the "
        "base measured at the stand-off; measuring again after the insertion, and correcting, would remove it.",
        f"- **Global Δθ is below the paper's 0.02°**, {0.02 / _median(p, 'global.estimated.angle_error_deg'):.0f}× in the "
        f"median, and is mostly the re-measuring sweep's noise ({_share(budget, 'global.estimated.angle_error_deg', 'igps_noise')}). "
        f"The lugs are not more aligned than the paper's: per fork, before the local stage, the plungers' |α| and |γ| "
        f"have median {np.median(lam):.4f}° (Table 2: 0.0066–0.0234°), inside the twin's p5–p95 but for fork 1's γ. "
        "What differs is how Δθ is formed: the twin places the evaluation points by the pose fitted to six "
        "receivers, while the paper re-measures each evaluation point (§4), so each point's own iGPS error enters "
        "λ, η and χ over the pairs' baselines, which the paper does not give (the twin's span 2–3.2 m). An angle from "
        "two points each off by σ is off by √2·σ/b over a baseline b: with the iGPS's static 0.095 mm (1σ in z, the "
        "NPL figure the twin uses) the paper's 0.02° needs b ≈ 0.4 m, the size of its reference-point cluster, and "
        "the twin's baselines would give 0.002–0.004°. That is an "
        "inference, not a measurement: the twin's evaluation points carry no receivers. One global move, as the "
        "paper's, instead of two leaves the figure alike (`dock.global_iterations = 1`, below).",
        f"- **After the local stage, 0.058 mm is below what these parts usually allow with the pins home.** A perfect "
        f"hole-on-hole fit of the same as-built lugs and forks scores ΔP {_median(p, 'floor.hole_on_hole.position_error_mm'):.3f} mm (median) in "
        f"the paper's cell: the lugs and forks as machined (`features`, {_share(budget, 'final.true.position_error_mm', 'features')} "
        f"of the final true ΔP) tilt the part about its 0.2 m joint lever; the iGPS field, through β, is "
        f"{_share(budget, 'final.true.position_error_mm', 'igps_field')}, under the twin's drawing tolerances (25 µm "
        "bore position, 0.007° faces: docs/error-sources.md), which the paper does not state.",
        f"- **The paper's cell is harder to insert**: "
        f"{sum(not r.get('ok') for r in p)} of {len(p)} trials stopped at the insertion (the default: "
        f"{sum(not r.get('ok') for r in studies['default'])}). Its receivers cluster 0.4 m (RMS) about their centroid, "
        "2 m from the lugs, so the global stage's lateral error at the lugs is larger against the 0.25 mm a side that "
        "the fork leaves.",
    ]


#: The procedure's variants compared on the same seeds: (scenario-name suffix, [table], key, value, why).
VARIANTS = (("_centres", "dock", "pitch_source", "centres",
             "β, the pitch about the line through the hole centres, from the three hole centres the cameras "
             "see (the paper) instead of the iGPS (the default: the part's receivers against the fixture's, "
             "20 sweeps averaged)"),
            ("_one_move", "dock", "global_iterations", 1,
             "one global move computed from one measurement, as the paper's §4 computes it from Table 1, "
             "instead of the default's two measure-and-correct cycles at the stand-off"))


#: What a variant is read by: the paper's re-measured global figures and the engineer's final ones.
VARIANT_FIGURES = (("global re-measured ΔP mm", "global.estimated.position_error_mm", 3),
                   ("global re-measured Δθ °", "global.estimated.angle_error_deg", 4),
                   ("global true Δθ °", "global.true.angle_error_deg", 4),
                   ("final true ΔP mm", "final.true.position_error_mm", 3),
                   ("final true \\|θ\\| °", "final.true.rotation_deg", 4),
                   ("worst joint's radial offset mm", "final.joints.true_worst_coaxiality_mm", 3),
                   ("worst KC mm", "final.kc.true_worst_mm", 3))


def variant_section(studies: dict[str, list[dict]], where: Path) -> list[str]:
    """Each variant of the procedure against the default one, trial by trial on the same seeds
    (`where`/<scenario name><suffix>): the medians, the paired median difference, and in how
    many trials the variant is the better (smaller)."""
    lines = []
    for suffix, table, key, value, why in VARIANTS:
        setting = f"{table}.{key} = {json.dumps(value)}"
        found = {label: rows(where / f"{name}{suffix}") for label, name in SCENARIOS.items()
                 if (where / f"{name}{suffix}" / "trials.jsonl").is_file()}
        if not found:
            continue
        lines += ["", f"## `{setting}`", "", f"The variant: {why}. Both on the same trial seeds.", "",
                  "| cell | figure | default | variant | paired median (variant − default) | trials where the variant is smaller |",
                  "|---|---|---|---|---|---|"]
        for label, variant in found.items():
            base = {r["index"]: r for r in studies[label]}
            lines.append(f"| {label} | docked | {sum(base[r['index']].get('ok', False) for r in variant)} of "
                         f"{len(variant)} | {sum(bool(r.get('ok')) for r in variant)} of {len(variant)} | | |")
            pairs = [(base[r["index"]], r) for r in variant if r.get("ok") and base.get(r["index"], {}).get("ok")]
            for name, key, digits in VARIANT_FIGURES:
                a = np.array([abs(x[key]) for x, _ in pairs])
                b = np.array([abs(y[key]) for _, y in pairs])
                lines.append(f"| {label} | {name} | {np.median(a):.{digits}f} | {np.median(b):.{digits}f} | "
                             f"{np.median(b - a):+.{digits}f} | {int((b < a).sum())} of {len(pairs)} |")
    return lines


def run_all(args) -> None:
    """Every study the document reads, into `args.out`: both cells, each variant of the
    procedure (a scenario overlay per cell, written beside its study) and each cell's oat
    budget — all on the same study seed."""
    from twin.budget import run_budget
    from twin.study import run_study

    for name in SCENARIOS.values():
        run_study(str(ROOT / "scenarios" / f"{name}.toml"), trials=args.trials, seed=args.seed,
                  out=args.out / name, workers=args.workers)
    for suffix, table, key, value, _ in VARIANTS if args.variant_trials else ():
        for name in SCENARIOS.values():
            overlay = args.out / f"{name}{suffix}.toml"
            overlay.write_text(f'base = "{ROOT / "scenarios" / f"{name}.toml"}"\nname = "{name}{suffix}"\n'
                               f"[{table}]\n{key} = {json.dumps(value)}\n")
            run_study(str(overlay), trials=args.variant_trials, seed=args.seed, out=args.out / f"{name}{suffix}",
                      workers=args.workers)
    for name in SCENARIOS.values() if args.budget_trials else ():
        run_budget(str(ROOT / "scenarios" / f"{name}.toml"), method="oat", trials=args.budget_trials,
                   seed=args.seed, out=args.out / f"budget_{name}", workers=args.workers)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--variant-trials", type=int, default=60, help="trials of each variant (0: none)")
    ap.add_argument("--budget-trials", type=int, default=20, help="trial indices of the oat budget (0: none)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--out", type=Path, default=ROOT / "runs" / "validation")
    ap.add_argument("--from", dest="source", type=Path, help="summarise the studies already run into DIR")
    ap.add_argument("--doc", type=Path, default=DOC)
    args = ap.parse_args()
    where = args.source or args.out
    if args.source is None:
        run_all(args)
    studies = {label: rows(where / name) for label, name in SCENARIOS.items()}
    seed = json.loads((where / SCENARIOS["default"] / "study.json").read_text()).get("seed")
    budgets = {label: json.loads((where / f"budget_{name}" / "budget.json").read_text())
               for label, name in SCENARIOS.items() if (where / f"budget_{name}" / "budget.json").is_file()}
    text = document(studies, budgets, seed)
    text += "\n".join(variant_section(studies, where)) + "\n"
    args.doc.parent.mkdir(parents=True, exist_ok=True)
    args.doc.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
