"""The terminal summary of `twin design`: the objective before and after, the keys changed,
the random layouts' best and each simulated gain beside its prediction."""

from __future__ import annotations


def print_design(result: dict, objective: str) -> None:
    b, d = result["base"], result["design"]
    print(f"objective: predicted p95 of {objective}: {b['objective']:.3f} → "
          f"{d['objective']:.3f} mm ({result['search']['evaluations']} evaluations, "
          f"{result['search']['seconds']:.0f} s)")
    for k, v in result["changed"].items():
        print(f"  {k} = {v!r} (was {b['values'][k]!r})")
    if result.get("random"):
        print(f"best of {result['random']['n']} random feasible layouts: {result['random']['best']:.3f} mm")
    for g in (result.get("validation") or {}).get("gains", []):
        sim = "—" if g["simulated"] is None else f"{g['simulated']:+.3f}"
        print(f"  simulated {g['layout']} against the {g['against']}, {g['figure']}: p95 {sim} mm "
              f"(predicted {g['predicted']:+.3f}; " + ("too few trials for an interval" if g["inside"] is None else
                                                      f"{'inside' if g['inside'] else 'OUTSIDE'} the 95 % interval") + ")")
