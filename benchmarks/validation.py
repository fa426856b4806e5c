"""The docking twin beside the paper it twins, as the paper measured (issues 13 and 24): Monte
Carlo studies of the default cell and of the paper's own cell (scenarios/paper_cell.toml),
untuned, with common seeds, written to docs/validation.md.

    python benchmarks/validation.py [--trials 200] [--workers 2] [--seed 13] [--out DIR]
                                    [--budget BUDGET_DIR]
    python benchmarks/validation.py --from DIR [--budget BUDGET_DIR]   # studies already run

Each figure stands four ways: the paper's; the twin's as the paper measured it — after the
global stage the iGPS re-measurement through eq. 20–22 (the stage's own estimate), after the
local stage the iGPS measuring again and the design model fitted to it (the deviation range of
Fig. 10), per fork the plungers' and cameras' estimates (Tables 2 and 3) — as the median and
p5–p95 over the docked trials; the truth beside it; and the floor, what a perfect hole-on-hole
fit of the same as-built parts would score. A figure whose paper value lies outside the twin's
re-measured p5–p95 is listed with the error sources that an oat budget of the paper's cell
(`twin budget scenarios/paper_cell.toml --method oat`, given with --budget) finds largest in it.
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

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = {"default": "fork_lug_docking", "paper's cell": "paper_cell"}
DOC = ROOT / "docs" / "validation.md"


def rows(study: Path) -> list[dict]:
    return [json.loads(line) for line in (study / "trials.jsonl").read_text().splitlines() if line.strip()]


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
        # the budget decomposes the final truth, not its re-measurement: named as such
        ("final ΔP mm (eq. 22)", paper.LOCAL[0], f"{f}.remeasured.position_error_mm", f"{f}.true.position_error_mm",
         "floor.hole_on_hole.position_error_mm", 3, "final.true.position_error_mm"),
        ("final Δθ ° (eq. 22)", paper.LOCAL[1], f"{f}.remeasured.angle_error_deg", f"{f}.true.angle_error_deg",
         "floor.hole_on_hole.angle_error_deg", 4, "final.true.rotation_deg"),
        ("final \\|θ\\| ° (the rigid rotation)", None, f"{f}.remeasured.rotation_deg", f"{f}.true.rotation_deg",
         "floor.hole_on_hole.rotation_deg", 4, None),
        ("final deviation range ± mm (Fig. 10b)", paper.DEVIATION_RANGE_MM["local"],
         f"{f}.remeasured.deviation_range_mm", f"{f}.true.deviation_range_mm",
         "floor.hole_on_hole.deviation_range_mm", 3, None),
        ("final worst joint's coaxiality mm (issue 23)", None, "final.joints.believed_worst_coaxiality_mm",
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
    reasons = collections.Counter(r.get("reason") or r.get("status") for r in trials if not r.get("ok"))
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


def document(studies: dict[str, list[dict]], budget: dict | None, seed: int | None, budget_path: str | None) -> str:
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
             "- *floor*: a perfect hole-on-hole fit of the same as-built lugs and forks (issue 23), what no "
             "docking can beat at these parts.",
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
    if budget_path:
        lines += [f"The sources named are the largest shares of the re-measured figure's mean square in an oat "
                  f"budget of the paper's cell ({budget.get('trials')} trials a setting, seed {budget.get('seed')}, "
                  f"`{budget_path}`), with their 95 % bootstrap intervals.", ""]
    for n, label, ref, lo, hi, metric in outside:
        side = "below" if ref < lo else "above"
        lines.append(f"- {n}, {label}: the paper's {ref:g} lies {side} the twin's p5–p95 ({lo:.4g}–{hi:.4g}). "
                     + (f"Budget of `{metric}`: {budget_lines(budget, metric)}." if n == "paper's cell" and metric
                        and budget else ""))
    return "\n".join(lines) + "\n"


#: What the pitch comparison shows per cell: the engineer's figures after the local stage.
PITCH_FIGURES = (("final true ΔP mm", "final.true.position_error_mm", 3),
                 ("final true \\|θ\\| °", "final.true.rotation_deg", 4),
                 ("worst joint's coaxiality mm", "final.joints.true_worst_coaxiality_mm", 3),
                 ("worst KC mm", "final.kc.true_worst_mm", 3))


def pitch_section(studies: dict[str, list[dict]], variants: dict[str, list[dict]]) -> list[str]:
    """β, the pitch about the hole axes, from the iGPS (the default) against the hole centres
    (the paper's `pitch_source = "centres"`), trial by trial on the same seeds: the median of
    each figure and the paired median difference with its sign test's count."""
    lines = ["", "## `dock.pitch_source`: where β is better taken from", "",
             "β, the part's pitch about the line through its hole centres, is invisible to the plungers. The "
             "default takes it from the iGPS (the part's receivers against the fixture's, 20 sweeps averaged); the "
             "paper from the three hole centres the cameras see. Both on the same trial seeds:", "",
             "| cell | figure | `igps` | `centres` | paired median (centres − igps) | trials where centres is better |",
             "|---|---|---|---|---|---|"]
    for label, centres in variants.items():
        base = {r["index"]: r for r in studies[label] if r.get("ok")}
        pairs = [(base[r["index"]], r) for r in centres if r.get("ok") and r["index"] in base]
        for name, key, digits in PITCH_FIGURES:
            a = np.array([abs(x[key]) for x, _ in pairs])
            b = np.array([abs(y[key]) for _, y in pairs])
            lines.append(f"| {label} | {name} | {np.median(a):.{digits}f} | {np.median(b):.{digits}f} | "
                         f"{np.median(b - a):+.{digits}f} | {int((b < a).sum())} of {len(pairs)} |")
    return lines


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--out", type=Path, default=ROOT / "runs" / "validation")
    ap.add_argument("--from", dest="source", type=Path, help="the studies already run: DIR/<scenario name>")
    ap.add_argument("--budget", type=Path, help="an oat budget of the paper's cell (its directory)")
    ap.add_argument("--pitch", type=Path, help="studies of each cell with dock.pitch_source = \"centres\" "
                                                "(DIR/<scenario name>_centres), on the same seed")
    ap.add_argument("--doc", type=Path, default=DOC)
    args = ap.parse_args()
    where = args.source or args.out
    if args.source is None:
        from twin.study import run_study

        for name in SCENARIOS.values():
            run_study(str(ROOT / "scenarios" / f"{name}.toml"), trials=args.trials, seed=args.seed,
                      out=where / name, workers=args.workers)
    studies = {label: rows(where / name) for label, name in SCENARIOS.items()}
    seed = json.loads((where / SCENARIOS["default"] / "study.json").read_text()).get("seed") \
        if (where / SCENARIOS["default"] / "study.json").is_file() else args.seed
    budget = json.loads((args.budget / "budget.json").read_text()) if args.budget else None
    text = document(studies, budget, seed, str(args.budget) if args.budget else None)
    if args.pitch:
        variants = {label: rows(args.pitch / f"{name}_centres") for label, name in SCENARIOS.items()}
        text += "\n".join(pitch_section(studies, variants)) + "\n"
    args.doc.parent.mkdir(parents=True, exist_ok=True)
    args.doc.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
