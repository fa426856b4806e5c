"""`twin capability SCENARIO --choose KIND`: which catalogue instrument makes the joints'
decisions capable, cheapest first, each proven by its own capability study (the type-1 and the
reproducibility studies of `run`, on the same seeds for every entry: common random numbers, the
docking itself the same run in each; an entry's instrument draws from its own stream).

A joint's decision is capable when some instrument of the entry's cell decides it with a stated
TUR of at least 4 (`analysis.TUR_CAPABLE`): the cell signs a joint off with the instrument that
can prove it. The choice is the cheapest entry (its price class) whose every joint is; where none
is, the entry that comes closest (the largest worst-joint TUR) and by how much it misses."""

from __future__ import annotations

import json
from pathlib import Path

from twin.instruments.catalogue import of_kind
from twin.studies.capability.analysis import TUR_CAPABLE
from twin.kernel.jsonable import plain
from twin.kernel.outdir import make_out_dir
from twin.studies.capability.run import check_arguments, run_capability


def joints(result: dict) -> dict[str, dict]:
    """Per joint figure, the decision with the largest stated TUR the entry's cell makes."""
    best: dict[str, dict] = {}
    for d in result["decisions"]:
        if "reason" in d or not d["figure"].startswith("joint"):
            continue
        if d["figure"] not in best or d["tur_stated"] > best[d["figure"]]["tur_stated"]:
            best[d["figure"]] = d
    return best


def cheapest(rated: list[dict]) -> dict:
    """The choice among entries rated cheapest first (each: name, price_class, worst_tur, capable)."""
    ok = [r for r in rated if r["capable"]]
    if ok:
        return {"chosen": ok[0]["name"], "capable": True}
    best = max(rated, key=lambda r: r["worst_tur"])
    return {"chosen": None, "capable": False, "closest": best["name"], "tur_short_by": TUR_CAPABLE - best["worst_tur"]}


def choose(scenario: str, kind: str, *, out: Path, **study) -> dict:
    from twin.scenario import load_scenario

    check_arguments(study.get("runs"), study.get("trials"), study.get("workers", 1), study.get("target_pfa", 0.02))
    entries = of_kind(kind)
    for e in entries:   # every entry a valid scenario first: one clear line before any run
        load_scenario(scenario, e.keys)
    make_out_dir(out)
    rated = []
    for e in entries:
        r = run_capability(scenario, out=out / e.name, overrides=e.keys, **study)
        js = joints(r)
        worst = min((d["tur_stated"] for d in js.values()), default=0.0)
        rated.append({"name": e.name, "text": e.text, "price_class": e.price_class, "source": e.source,
                      "price_basis": e.price_basis, "worst_tur": worst, "capable": bool(js) and worst >= TUR_CAPABLE,
                      "joints": {k: {"decision": d["name"], "tur_stated": d["tur_stated"], "tur_actual": d["tur_actual"],
                                     "risks_iso": next(v for n, v in d["risks"].items() if n.startswith("ISO"))}
                                 for k, d in sorted(js.items())}})
    result = {"scenario": str(scenario), "kind": kind, "seed": study.get("seed"), "entries": rated, **cheapest(rated)}
    (out / "choice.json").write_text(json.dumps(plain(result), indent=1, allow_nan=False))
    return result
