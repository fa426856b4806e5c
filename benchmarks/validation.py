"""The docking twin beside the paper it twins (issues 13, 24 and 41): Monte Carlo studies of the
paper's own cell (scenarios/paper_cell.toml) and of the default cell, untuned, on common seeds,
written to docs/validation.md, with the input table also written into
scenarios/paper_cell/README.md.

    python benchmarks/validation.py [--trials 200] [--default-trials 48] [--band-trials 32]
                                    [--budget-trials 12] [--workers 2] [--seed 13] [--out DIR]
    python benchmarks/validation.py --from DIR      # summarise the studies already run in DIR

About 35 min on 2 cores with the defaults. What it reads, in order:
- INPUTS: every input of the paper's cell as sourced, inferred (from the calibration subset,
  benchmarks/paper_cell.py's CALIBRATION, by its stated method) or assumed (with the values
  it is swept over, ASSUMPTIONS);
- the figures (FIGURES), the joints' first: each the twin's median and p5–p95 as the paper
  measured it, its band (the range of the medians over the assumed inputs' values, one at a time,
  on the same trial seeds), the truth, the floor of a perfect hole-on-hole fit, the default cell's;
- for each held-out figure: in or out, and for one out the input that keeps it out, with its
  share from an oat budget of the cell (`twin budget --method oat`), or the assumption that moves it.
"""

from __future__ import annotations

import argparse
import collections
import importlib.util
import json
import re
from pathlib import Path

import numpy as np

from twin.kernel import paper
from twin.studies.budget import reason_class
from twin.studies.journal import read_journal

ROOT = Path(__file__).resolve().parents[1]
CELL, DEFAULT = "paper_cell", "fork_lug_docking"
DOC = ROOT / "docs" / "validation.md"
README = ROOT / "scenarios" / "paper_cell" / "README.md"


def _derive():
    spec = importlib.util.spec_from_file_location("paper_cell_derive", ROOT / "benchmarks" / "paper_cell.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


DERIVE = _derive()

#: Each assumed input's other plausible values, one at a time against the cell: (name, value,
#: overlay lines). The cell's own value is the band's centre.
ASSUMPTIONS = (
    ("re-measuring sweeps", "20", "[dock]\nremeasure_sweeps = 20\n"),
    ("evaluation points' span", "the default's 3.6 m",
     f'[part]\npoints_file = "{ROOT / "scenarios" / "paper_cell" / "part_points_spread.csv"}"\n'),
    ("drawing tolerances", "×0.5", "[as_built]\nfeature_position_um = 12.5\nfeature_angle_deg = 0.0035\n"),
    ("drawing tolerances", "×2", "[as_built]\nfeature_position_um = 50.0\nfeature_angle_deg = 0.014\n"),
    ("AGV wheels", "2 / 1.2 N/µm", "[agv]\nwheel_stiffness_n_per_um = 2.0\nwheel_lateral_stiffness_n_per_um = 1.2\n"),
    ("AGV wheels", "10 / 6 N/µm", "[agv]\nwheel_stiffness_n_per_um = 10.0\nwheel_lateral_stiffness_n_per_um = 6.0\n"),
    ("middle lug's rise", "0.1 m", "lug:-718.0"),
    ("middle lug's rise", "0.3 m", "lug:-518.0"),
)


def inputs() -> list[tuple[str, str, str, str]]:
    """(kind, input, the cell's value, its source / method / swept values)."""
    shift, lever, (lo, hi) = DERIVE.infer_shift(__import__("twin.scenario", fromlist=["x"]).load_scenario(
        ROOT / "scenarios" / f"{CELL}.toml").part)
    swept = collections.defaultdict(list)
    for name, value, _ in ASSUMPTIONS:
        swept[name].append(value)
    sw = {k: "swept: " + ", ".join(v) for k, v in swept.items()}
    return [
        ("sourced", "reference points P_A1..6", "Table 1's moving-part coordinates, as printed", "§4, Table 1"),
        ("sourced", "the start", "Table 1's assembly column, P2's z and P4's y signs restored (P2..P6 fit at 1.5 µm)",
         "Table 1; `twin fit` names the slips (twin.kernel.paper)"),
        ("sourced", "part envelope, site", "4 × 2 × 1.5 m part, 12 × 10 m site, 6 iGPS transmitters", "§4"),
        ("sourced", "plungers", "Keyence GT2-S5, 1 µm", "§4; datasheet (docs/error-sources.md)"),
        ("sourced", "cameras", "AVT F503B, 2588 × 1940 px of 2.2 µm, M0814-MP2 8 mm lens", "§4; datasheets"),
        ("sourced", "iGPS", "0.095 mm static (1σ, z); field 3.9″; transmitter calibration", "NPL, Nikon (docs/error-sources.md)"),
        ("sourced", "joint fit", "pin Ø30 f7 in Ø30 H8 lug and bushed ears: radial 0.020 mm, coaxiality Ø0.040 mm",
         "ISO 286-2, ISO 1101 (twin/kernel/fits.py)"),
        ("sourced, not applied", "hexapod calibration", "the paper's: 4.5 / 3.3 / 4.7 µm; the cell runs the drawn geometry",
         "§4; the twin's identification (`hexapod.controller_geometry = \"calibrated\"`) reaches 8.6 / 4.6 / 3.4 µm "
         "and changes no docking figure measurably (20 paired trials); at 5× a trial's cost it is left out"),
        ("inferred", "span position of the measured points against the lugs",
         f"mounting face at CAD x = {shift:.0f} mm: the reference points {DERIVE.EDGE_INSET * 1e3:.0f} mm from the root "
         f"face, ΔP's lever {lever:.2f} m",
         f"calibration subset: the paper's final ΔP / Δθ = {DERIVE.LEVER_M:.3f} m; the lever closest to it over the "
         f"admissible {lo:.0f}..{hi:.0f} mm (benchmarks/paper_cell.py). The bound binds: the geometry cannot reach "
         "the paper's lever"),
        ("assumed", "re-measuring sweeps", "1 (the paper gives none)", sw["re-measuring sweeps"]),
        ("assumed", "evaluation points P_E1..8", "the default's pattern over the reference points' 0.65 m span, on posts",
         sw["evaluation points' span"] + " (Fig. 3 is an image)"),
        ("assumed", "drawing tolerances", "bore position 25 µm, faces 0.007° (1σ)", sw["drawing tolerances"]),
        ("assumed", "AGV wheels", "5 / 3 N/µm a wheel (2–10 kN/mm for the class)", sw["AGV wheels"]),
        ("assumed", "lugs P_R1..3 and forks", "the default's: 1.4 m apart, the middle one raised 0.2 m",
         sw["middle lug's rise"]),
        ("assumed, no figure moves", "fixture receivers, mount height, assembly frame's height",
         "the default's; receivers 50 mm above the wing; G = world + 3.42 m", "not swept: they set where, not how well"),
        ("assumed, read only by the sign-off", "KC tolerance", "0.2 mm", "moves the KC verdicts, not a figure"),
    ]


#: (figure, the paper's value, re-measured key, true key, floor key, digits, what it rests on).
#: The per-fork 3-D offsets are formed from Δa, Δb, Δc (`offset3d`).
def figures() -> list[tuple]:
    out = []
    for phase, table in (("before", "before the local stage"), ("after", "after the local stage")):
        for k in (1, 2, 3):
            ref = float(np.linalg.norm(paper.CENTRES_MM[k][phase]))
            out.append((f"fork {k} 3-D offset mm, {table} (Table 3)", ref, f"3d:forks_{phase}.fork{k}.estimated",
                        f"3d:forks_{phase}.fork{k}.true", None, 3, "sourced instruments; assumed drawing tolerances"))
            for i, (key, label) in enumerate((("alpha_deg", "α °"), ("gamma_deg", "γ °"))):
                out.append((f"fork {k} {label}, {table} (Table 2)", paper.ANGLES_DEG[k][phase][i],
                            f"forks_{phase}.fork{k}.estimated.{key}", f"forks_{phase}.fork{k}.true.{key}", None, 4,
                            "sourced instruments; assumed drawing tolerances"))
    g, f = "global", "final"
    layout = "inferred span position; assumed P_E, lugs"
    out += [
        ("final ΔP mm (eq. 22), each point measured", paper.LOCAL[0], f"{f}.remeasured_points.position_error_mm",
         f"{f}.true.position_error_mm", "floor.hole_on_hole.position_error_mm", 3, layout + "; assumed sweeps"),
        ("final Δθ ° (eq. 22), each point measured", paper.LOCAL[1], f"{f}.remeasured_points.angle_error_deg",
         f"{f}.true.angle_error_deg", "floor.hole_on_hole.angle_error_deg", 4, layout + "; assumed sweeps"),
        ("final deviation range ± mm (Fig. 10b), each point measured", paper.DEVIATION_RANGE_MM["local"],
         f"{f}.remeasured_points.deviation_range_mm", f"{f}.true.deviation_range_mm",
         "floor.hole_on_hole.deviation_range_mm", 3, layout + "; assumed sweeps"),
        ("final ΔP mm, P_A's fit extrapolated (not the paper's)", paper.LOCAL[0], f"{f}.remeasured.position_error_mm",
         f"{f}.true.position_error_mm", "floor.hole_on_hole.position_error_mm", 3, layout),
        ("final \\|θ\\| ° (the rigid rotation)", None, f"{f}.remeasured.rotation_deg", f"{f}.true.rotation_deg",
         "floor.hole_on_hole.rotation_deg", 4, "sourced instruments; assumed lugs"),
        ("global ΔP mm (eq. 22)", paper.GLOBAL[0], f"{g}.estimated.position_error_mm", f"{g}.true.position_error_mm",
         None, 3, layout + "; assumed AGV wheels"),
        ("global Δθ ° (eq. 22)", paper.GLOBAL[1], f"{g}.estimated.angle_error_deg", f"{g}.true.angle_error_deg",
         None, 4, layout + "; assumed AGV wheels"),
        ("global deviation range ± mm (Fig. 10a)", paper.DEVIATION_RANGE_MM["global"],
         f"{g}.estimated.deviation_range_mm", f"{g}.true.deviation_range_mm", None, 3, layout),
        ("final worst joint's radial offset mm (coaxiality Ø = 2×)", None, "final.joints.believed_worst_coaxiality_mm",
         "final.joints.true_worst_coaxiality_mm", "floor.hole_on_hole.worst_coaxiality_mm", 3,
         "sourced instruments and fit; assumed drawing tolerances"),
        ("final worst KC mm", None, None, "final.kc.true_worst_mm", "floor.hole_on_hole.kc_worst_mm", 3,
         layout + "; assumed drawing tolerances"),
    ]
    return out


def rows(study: Path) -> list[dict]:
    return read_journal(study / "trials.jsonl")


def spread(trials: list[dict], key: str | None) -> np.ndarray:
    if key is None:
        return np.zeros(0)
    if key.startswith("3d:"):
        keys = [f"{key[3:]}.{c}_mm" for c in ("da", "db", "dc")]
        v = [float(np.linalg.norm([r[k] for k in keys])) for r in trials
             if r.get("ok") and all(isinstance(r.get(k), (int, float)) for k in keys)]
    else:
        v = [abs(r[key]) for r in trials if r.get("ok") and isinstance(r.get(key), (int, float))]
    return np.asarray([x for x in v if np.isfinite(x)], float)


def cell(v: np.ndarray, digits: int) -> str:
    if not len(v):
        return "—"
    lo, med, hi = np.percentile(v, [5, 50, 95])
    return f"{med:.{digits}f} ({lo:.{digits}f}–{hi:.{digits}f})"


def band(bands: dict[str, list[dict]], nominal: list[dict], key: str | None) -> tuple[float, float, dict] | None:
    """The range of the medians over the cell and each assumed value (one at a time), the cell's on
    the band studies' trial indices."""
    idx = {r["index"] for v in bands.values() for r in v}
    meds = {"the cell": spread([r for r in nominal if r["index"] in idx], key)} | {k: spread(v, key) for k, v in bands.items()}
    meds = {k: float(np.median(v)) for k, v in meds.items() if len(v)}
    if len(meds) < 2:
        return None
    return min(meds.values()), max(meds.values()), meds


def outcome(trials: list[dict]) -> str:
    ok = sum(1 for r in trials if r.get("ok"))
    reasons = collections.Counter(reason_class(r.get("reason") or r.get("status")) for r in trials if not r.get("ok"))
    text = f"{ok} of {len(trials)} docked"
    if reasons:
        text += " (" + "; ".join(f"{n} × {why}" for why, n in reasons.most_common()) + ")"
    return text


def top_share(budget: dict | None, metric: str) -> str:
    b = ((budget or {}).get("metrics") or {}).get(metric)
    if not b:
        return ""
    r = b["sources"][0]
    return (f"the largest source in an oat budget of the cell is `{r['source']}`, {100 * r['share']:.0f} % "
            f"[{100 * r['share_ci'][0]:.0f}, {100 * r['share_ci'][1]:.0f}] of the mean square of")


#: The oat budget's metric a figure's sources are read from: its own where the budget has it, else
#: the stage's error that sets it (named in the verdict).
def budget_metric(label: str, est: str) -> str:
    if "before the local stage" in label:
        return "global.true.position_error_mm"
    if "after the local stage" in label or label.startswith("final"):
        return "final.true.position_error_mm"
    return est


def verdicts(cellrows: list[dict], bands: dict, budget: dict | None) -> list[str]:
    """Each held-out figure: in or out, and what keeps one out."""
    out = []
    for label, ref, est, true, _, digits, rests in figures():
        if ref is None or label.split(",")[0] in ("final ΔP mm (eq. 22)", "final Δθ ° (eq. 22)") and "each point" in label:
            continue
        v = spread(cellrows, est)
        if not len(v):
            continue
        lo, hi = np.percentile(v, [5, 95])
        b = band(bands, cellrows, est)
        if lo <= ref <= hi:
            out.append(f"- {label}: **in** (paper {round(ref, digits):g}; twin p5–p95 {lo:.{digits}f}–{hi:.{digits}f}).")
            continue
        why = []
        if b:
            nearest = min(b[2].items(), key=lambda kv: abs(kv[1] - ref))
            inside = b[0] <= ref <= b[1]
            why.append(("inside" if inside else "outside") + f" the band {b[0]:.{digits}f}–{b[1]:.{digits}f}; "
                       f"nearest it: {nearest[0]} (median {nearest[1]:.{digits}f})")
        metric = budget_metric(label, est)
        share = top_share(budget, metric)
        if share:
            why.append(share + f" `{metric}`" + ("" if metric == est else ", the error that sets it"))
        side = "below" if ref < lo else "above"
        out.append(f"- {label}: **out**, the paper's {round(ref, digits):g} {side} the twin's p5–p95 ({lo:.{digits}f}–{hi:.{digits}f}); "
                   + "; ".join(why) + f". Rests on: {rests}.")
    return out


def document(cellrows: list[dict], default: list[dict], bands: dict[str, list[dict]], budget: dict | None,
             seed: int | None) -> str:
    kinds = inputs()
    cal = DERIVE.CALIBRATION
    lines = [
        "# The docking twin against the paper, as the paper built and measured",
        "",
        "Written by `python benchmarks/validation.py` (do not edit by hand; its defaults, about 35 min on 2 cores); study seed "
        f"{seed}, every trial index shared by every study. Each figure is the median and, in brackets, p5–p95 "
        "over the docked trials, every error source on at the magnitudes of docs/error-sources.md, untuned.",
        "",
        "## What the paper's cell rests on",
        "",
        "| kind | input | the cell's value | from |", "|---|---|---|---|",
        *[f"| {k} | {i} | {v} | {src} |" for k, i, v, src in kinds],
        "",
        "## Declared before the runs",
        "",
        f"- *Calibration subset*: {', '.join(cal)} (their ratio, {DERIVE.LEVER_M:.3f} m, is the only use; "
        "benchmarks/paper_cell.py, committed before this document's studies).",
        "- *Held out*: every other figure of the paper below: Tables 2 and 3 per fork, the global ΔP and Δθ, "
        "Fig. 10's two ranges. They are reported whether they land or not.",
        "- *Band*: the range of the medians over the cell and each assumed input's other values, one at a time, "
        "on the same trial seeds. A paper figure inside the band but outside the p5–p95 disagrees with the twin's "
        "assumptions, not necessarily with the twin.",
        "",
        f"- paper's cell ({CELL}.toml): {outcome(cellrows)}.",
        f"- default cell ({DEFAULT}.toml, for contrast): {outcome(default)}.",
    ]
    for name, value, _ in ASSUMPTIONS:
        lines.append(f"- band: {name} = {value}: {outcome(bands.get(f'{name} = {value}', []))}.")
    head = ["figure", "paper", "as the paper measured", "band (assumed inputs)", "truth", "floor (hole on hole)",
            "default cell: as measured", "rests on"]
    lines += ["", "## Each figure, the joints first", "",
              "- *as the paper measured*: the cell's own instruments. Per fork, the plungers' and cameras' estimate "
              "(Tables 2, 3; the 3-D offset is |(Δa, Δb, Δc)|). After the global stage, the iGPS re-measurement "
              "through eq. 20–22. After the local stage, the iGPS reading P_A and the receivers at P_E again, each point "
              "where it was measured (the paper's §4); the fit of P_A extrapolated is labelled as not the paper's.",
              "- *truth*: the simulation's, against the fixture as built. *floor*: a perfect hole-on-hole fit of the same "
              "as-built parts (issue 23).", "",
              "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for label, ref, est, true, floor, digits, rests in figures():
        b = band(bands, cellrows, est if est else true)
        calib = " (calibration subset)" if label.startswith(("final ΔP mm (eq. 22), each", "final Δθ ° (eq. 22), each")) else ""
        lines.append("| " + " | ".join([
            label + calib, "—" if ref is None else f"{round(ref, digits):g}", cell(spread(cellrows, est), digits),
            "—" if b is None else f"{b[0]:.{digits}f}–{b[1]:.{digits}f}", cell(spread(cellrows, true), digits),
            cell(spread(cellrows, floor), digits), cell(spread(default, est), digits), rests]) + " |")
    lines += ["", "## The held-out figures: in or out", ""]
    if budget:
        lines += [f"Shares from `budget_{CELL}` (oat, seed {budget.get('seed')}, {budget.get('trials')} trial indices a "
                  f"setting, {budget.get('paired_trials')} docked in every setting; conditional on docking).", ""]
    ver = verdicts(cellrows, bands, budget)
    n_in = sum("**in**" in v for v in ver)
    lines += [f"{n_in} of {len(ver)} held-out figures land inside the twin's p5–p95.", "", *ver]
    lines += ["", "## Each assumption alone (medians, paper's cell)", ""]
    keys = [f for f in figures() if f[0].startswith(("final ΔP mm (eq. 22), each", "final Δθ", "global ΔP", "global Δθ",
                                                     "final worst joint", "fork 2 3-D offset mm, after"))]
    lines += ["| assumed input = value | docked | " + " | ".join(k[0] for k in keys) + " |",
              "|---|---|" + "---|" * len(keys)]
    for name, trials in [("the cell", cellrows)] + list(bands.items()):
        lines.append(f"| {name} | {sum(bool(r.get('ok')) for r in trials)} of {len(trials)} | "
                     + " | ".join(f"{np.median(v):.{k[5]}f}" if len(v := spread(trials, k[2])) else "—" for k in keys) + " |")
    lines += reading(cellrows, default, bands, budget)
    return "\n".join(lines) + "\n"


def _med(trials, key):
    v = spread(trials, key)
    return float(np.median(v)) if len(v) else float("nan")


def reading(p: list[dict], default: list[dict], bands: dict, budget: dict | None) -> list[str]:
    """What the tables say, each reading with the kind of input it rests on."""
    fp, ft = "final.remeasured_points.position_error_mm", "final.true.position_error_mm"
    after = [_med(p, f"3d:forks_after.fork{k}.estimated") for k in (1, 2, 3)]
    before = [_med(p, f"3d:forks_before.fork{k}.estimated") for k in (1, 2, 3)]
    ratio = _med(p, ft) / max(_med(p, "final.true.rotation_deg") * np.pi / 180 * 1e3, 1e-12)
    half = [_med(bands.get("drawing tolerances = ×0.5", []), f"3d:forks_after.fork{k}.estimated") for k in (1, 2, 3)]
    g_dt = _med(p, "global.estimated.angle_error_deg")
    return [
        "", "## Reading", "",
        f"- **At the joints** (sourced instruments; assumed drawing tolerances): the per-fork 3-D offsets as the cell "
        f"measures them are {min(before):.3f}–{max(before):.3f} mm before the local stage and "
        f"{min(after):.3f}–{max(after):.3f} mm after (medians; the paper: 0.152–0.159 and 0.048–0.049), every one of the "
        "paper's after-values inside the twin's p5–p95. No layout choice moves them; the drawing tolerances do "
        f"(×0.5: {min(half):.3f}–{max(half):.3f} mm after). Before the local stage they are set by the global stage, "
        "whose error is mostly the AGV on its assumed wheels (below).",
        f"- **ΔP follows the layout** (inferred span position; assumed P_E and lugs): the twin's final true ΔP / |θ| is "
        f"{ratio:.2f} m (the paper's ΔP / Δθ: {DERIVE.LEVER_M:.2f} m). The inference brings the points' lever from "
        "2.22 m (the default's layout) to 0.72 m, the nearest the wing box allows; the band's spread P_E take it "
        f"back to 1.87 m. Measured as the paper measures, each point read, the final ΔP is {_med(p, fp):.3f} mm (true "
        f"{_med(p, ft):.3f}; the fit of P_A extrapolated {_med(p, 'final.remeasured.position_error_mm'):.3f}; the earlier "
        "layout's docs/validation.md: 0.268): what is left above the paper's 0.058 is the layout the paper does not give "
        "and the assumed drawing tolerances (`features`, the largest share of the final true ΔP), before anything the "
        "twin models of its instruments.",
        f"- **Global Δθ stays below the paper's 0.02°** ({g_dt:.4f}° median, outside every band value; sourced iGPS, "
        "inferred layout): after the global stage the twin's figure is the stage's own estimate, the design model "
        "fitted to the six receivers and the evaluation points placed by it, so no point's own reading enters λ, η, χ. "
        "The paper re-measures each point (§4). The twin's final figure does read each point, and its Δθ is "
        f"{_med(p, 'final.remeasured_points.angle_error_deg'):.4f}° against a true {_med(p, 'final.true.angle_error_deg'):.4f}°: "
        "reading each point after the global stage too would add each point's own reading to the global figure "
        "(not built: the stage's estimate is what the global move is computed from).",
        "- **Global ΔP** (sourced iGPS; assumed AGV wheels): above the paper's 0.16 mm, inside the band: the wheels' "
        "stiffness (2–10 kN/mm for the class, an assumption) carries it: at 10 kN/mm the median is "
        f"{_med(bands.get('AGV wheels = 10 / 6 N/µm', []), 'global.estimated.position_error_mm'):.3f} mm.",
        "- **Withdrawn**: the earlier reading \"0.058 mm is below what these parts usually allow\". The floor it rested "
        "on is set by the assumed lug layout and the assumed drawing tolerances; in the inferred layout the floor's ΔP "
        f"is {_med(p, 'floor.hole_on_hole.position_error_mm'):.3f} mm, and the docking reaches it.",
    ]


def _overlay(out: Path, name: str, value: str, lines: str) -> Path:
    """A scenario overlay of the paper's cell with one assumed input at another value."""
    slug = re.sub(r"[^a-z0-9]+", "_", f"{name} {value}".lower()).strip("_")
    path = out / f"band_{slug}.toml"
    base = ROOT / "scenarios" / f"{CELL}.toml"
    if lines.startswith("lug:"):   # the middle lug raised otherwise: a points file with P_R2 moved in z
        src = (ROOT / "scenarios" / "paper_cell" / "part_points.csv").read_text().splitlines()
        z = float(lines[4:])
        moved = [ln if not ln.startswith("P_R2,") else ",".join(ln.split(",")[:3] + [f"{z:.3f}"]) for ln in src]
        pts = out / f"band_{slug}.csv"
        pts.write_text("\n".join(moved) + "\n")
        lines = f'[part]\npoints_file = "{pts}"\n'
    path.write_text(f'base = "{base}"\nname = "{CELL}_{slug}"\n{lines}')
    return path


def _done(out: Path, trials: int) -> bool:
    """A study of this run already complete in `out` (a regeneration that was interrupted)."""
    f = out / "trials.jsonl"
    return (out / "study.json").is_file() and f.is_file() and len(f.read_text().splitlines()) >= trials


def run_all(args) -> None:
    from twin.studies.budget import run_budget
    from twin.studies.montecarlo import run_study as _run

    def run_study(scenario, *, trials, out, **kw):
        if not _done(out, trials):
            _run(scenario, trials=trials, out=out, **kw)

    args.out = args.out.resolve()
    args.out.mkdir(parents=True, exist_ok=True)
    run_study(str(ROOT / "scenarios" / f"{CELL}.toml"), trials=args.trials, seed=args.seed, out=args.out / CELL,
              workers=args.workers, resume=(args.out / CELL).exists())
    for name, value, lines in ASSUMPTIONS if args.band_trials else ():
        path = _overlay(args.out, name, value, lines)
        run_study(str(path), trials=args.band_trials, seed=args.seed, out=args.out / path.stem,
                  workers=args.workers, resume=(args.out / path.stem).exists())
    if args.default_trials:
        run_study(str(ROOT / "scenarios" / f"{DEFAULT}.toml"), trials=args.default_trials, seed=args.seed,
                  out=args.out / DEFAULT, workers=args.workers, resume=(args.out / DEFAULT).exists())
    if args.budget_trials:
        run_budget(str(ROOT / "scenarios" / f"{CELL}.toml"), method="oat", trials=args.budget_trials, seed=args.seed,
                   out=args.out / f"budget_{CELL}", workers=args.workers,
                   resume=(args.out / f"budget_{CELL}").exists())


def write_readme_table() -> None:
    """The input table into scenarios/paper_cell/README.md, between its markers."""
    text = README.read_text()
    a, b = "<!-- inputs: written by benchmarks/validation.py -->", "<!-- /inputs -->"
    table = "\n".join(["| kind | input | the cell's value | from |", "|---|---|---|---|",
                       *[f"| {k} | {i} | {v} | {src} |" for k, i, v, src in inputs()]])
    if a in text and b in text:
        text = text[:text.index(a) + len(a)] + "\n" + table + "\n" + text[text.index(b):]
        README.write_text(text)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--default-trials", type=int, default=48, help="the default cell's trials (0: none)")
    ap.add_argument("--band-trials", type=int, default=32, help="trials of each assumed value (0: no band)")
    ap.add_argument("--budget-trials", type=int, default=12, help="trial indices of the oat budget (0: none)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--out", type=Path, default=ROOT / "runs" / "validation")
    ap.add_argument("--from", dest="source", type=Path, help="summarise the studies already run into DIR")
    ap.add_argument("--doc", type=Path, default=DOC)
    args = ap.parse_args()
    where = args.source or args.out
    if args.source is None:
        run_all(args)
    cellrows = rows(where / CELL)
    default = rows(where / DEFAULT) if (where / DEFAULT / "trials.jsonl").is_file() else []
    bands = {}
    for name, value, lines in ASSUMPTIONS:
        slug = re.sub(r"[^a-z0-9]+", "_", f"{name} {value}".lower()).strip("_")
        if (where / f"band_{slug}" / "trials.jsonl").is_file():
            bands[f"{name} = {value}"] = rows(where / f"band_{slug}")
    seed = json.loads((where / CELL / "study.json").read_text()).get("seed")
    bpath = where / f"budget_{CELL}" / "budget.json"
    budget = json.loads(bpath.read_text()) if bpath.is_file() else None
    text = document(cellrows, default, bands, budget, seed)
    args.doc.parent.mkdir(parents=True, exist_ok=True)
    args.doc.write_text(text)
    write_readme_table()
    print(text)


if __name__ == "__main__":
    main()
