"""`twin design`, end to end: the variables, the search, the overlay, the random baseline and,
with `validate` trials, the studies that prove the gain. One SeedSequence: its spawned
streams drive the search, the random layouts and the bootstrap; the study seed is the seed."""

from __future__ import annotations

import dataclasses
from collections import Counter
from pathlib import Path

import numpy as np

from twin.studies.design import document, validate
from twin.studies.design.overlay import overlay
from twin.studies.design.search import Objective, optimise, prune, random_layouts
from twin.studies.design.variables import parse
from twin.kernel.errors import TwinError
from twin.jobs.dock.predict import predict
from twin.studies.journal import reason_class
from twin.kernel.outdir import make_out_dir
from twin.scenario import load_scenario


def _evaluation(e, scenario: str | None = None, min_transmitters: int = 2) -> dict:
    """An evaluation for the outputs; with `scenario`, its prediction again in detail (what
    limits it: each source group alone)."""
    out = {"values": e.values, "objective": e.objective, "prediction": e.prediction, "violations": e.violations}
    if scenario is not None and not e.violations:
        out["prediction"] = predict(load_scenario(scenario, e.values), min_transmitters, detail=True).as_dict_mm()
    return out


def run_design(scenario: str, *, vary: list[str], objective: str = "coaxiality_above_floor", evaluations: int = 400,
               out: Path, seed: int = 0, min_transmitters: int = 2, random: int = 50, validate_trials: int = 0,
               workers: int = 1, snapshots: bool = True, hold: tuple = (), save_as: Path | None = None,
               command: str | None = None, progress=None) -> dict:
    if load_scenario(scenario).job != "dock":
        raise TwinError(f"twin design: {scenario} is not a docking scenario (job = \"dock\"); only docking cells "
                        "have a predicted chain")
    variables = parse(vary, scenario)
    if evaluations < 1 or random < 0 or validate_trials < 0:
        raise TwinError("twin design: --evaluations must be ≥ 1, --random and --validate ≥ 0")
    make_out_dir(out)
    f = Objective(scenario, variables, objective, min_transmitters, tuple(hold))
    base = f.evaluate({v.key: v.base for v in variables})
    if base.violations:
        raise TwinError(f"twin design: the base layout of {scenario} is infeasible: {base.violations[0]}")
    f.hold_at(base)
    s_search, s_random, s_boot = np.random.SeedSequence(seed).spawn(3)
    search = optimise(f, evaluations, np.random.default_rng(s_search))
    history = [e.objective for e in f.history]
    design = f.evaluate(prune(f, f.values(search["x"]), base.values))
    if design.objective > base.objective:   # DE keeps the base in its first population
        design = base
    changed = {k: v for k, v in design.values.items() if v != base.values[k]}
    note = (f"Made by `twin design` from {scenario} (seed {seed}, objective {objective}): predicted p95 "
            f"{base.objective:.3f} → {design.objective:.3f} mm." + (f"\n{command}" if command else ""))
    name = Path(scenario).stem + "_design"
    (out / "design.toml").write_text(overlay(scenario, changed, out, name, note))
    if save_as is not None:   # the same overlay elsewhere (a scenario to commit), its base relative to it
        Path(save_as).write_text(overlay(scenario, changed, Path(save_as).parent, Path(save_as).stem, note))
    randoms = random_layouts(f, random, np.random.default_rng(s_random)) if random else []
    best_random = min(randoms, key=lambda e: e.objective) if randoms else None
    if best_random is not None:
        rb = {k: v for k, v in best_random.values.items() if v != base.values[k]}
        (out / "random_best.toml").write_text(overlay(scenario, rb, out, Path(scenario).stem + "_random_best",
                                                      f"The best of {len(randoms)} random feasible layouts "
                                                      f"(predicted {best_random.objective:.3f} mm)."))
    refused = Counter(reason_class(e.violations[0]) for e in f.cache.values() if e.violations)
    result = {"scenario": str(scenario), "command": command, "seed": seed, "objective": objective,
              "min_transmitters": min_transmitters,
              "hold": list(hold),
              "variables": [dataclasses.asdict(v) for v in variables], "search": search, "history": history,
              "base": _evaluation(base, scenario, min_transmitters),
              "design": _evaluation(design, scenario, min_transmitters), "changed": changed,
              "overlay": str(out / "design.toml"),
              "refused": {"layouts": sum(refused.values()), "reasons": dict(refused.most_common(5))},
              "random": {"n": len(randoms), "best": best_random.objective if best_random else None,
                         "median": float(np.median([e.objective for e in randoms])) if randoms else None,
                         "objectives": [e.objective for e in randoms]} if random else None,
              "random_best": _evaluation(best_random) if best_random else None}
    if validate_trials:
        result["validation"] = _validate(scenario, out, validate_trials, seed, workers, result, s_boot, progress)
    document.write(out, result)
    if snapshots:
        document.snapshot(scenario, out / "snapshot_base.png")
        document.snapshot(str(out / "design.toml"), out / "snapshot_design.png")
    return result


def _validate(scenario, out: Path, trials: int, seed: int, workers: int, result: dict, s_boot, progress) -> dict:
    layouts = {"base": Path(scenario), "design": out / "design.toml"}
    if result["random_best"]:
        layouts["best of random"] = out / "random_best.toml"
    rows = {n: validate.study(p, trials, seed, out / "studies", n, workers, progress) for n, p in layouts.items()}
    val = {"trials": trials, "seed": seed} | {n: validate.figures(r) for n, r in rows.items()}
    val["gains"] = gains(rows, result, s_boot)
    return val


def gains(rows: dict, result: dict, s_boot) -> list[dict]:
    """Each layout against the base, and the design against the best random one: the paired
    simulated p95 difference with its bootstrap interval, beside the predicted difference."""
    pred = {"base": result["base"], "design": result["design"], "best of random": result.get("random_best")}
    pairs = [("base", n) for n in rows if n != "base"]
    if "best of random" in rows:
        pairs.append(("best of random", "design"))
    boot = np.random.default_rng(s_boot)
    out = []
    for a, b in pairs:
        for name, key in (("worst joint's coaxiality", "worst_coaxiality_p95_mm"), ("worst KC", "worst_kc_p95_mm")):
            g = validate.paired_gain(rows[a], rows[b], validate.METRICS[key], int(boot.integers(2**31)))
            predicted = pred[b]["prediction"][key] - pred[a]["prediction"][key]
            # None: too few trials docked in both for an interval of the difference of p95s
            inside = None if g["ci95"] is None else bool(g["ci95"][0] <= predicted <= g["ci95"][1])
            out.append({"layout": b, "against": a, "figure": name, "predicted": predicted,
                        "simulated": g["difference"], "ci95": g["ci95"], "n": g["n"], "inside": inside})
    return out
