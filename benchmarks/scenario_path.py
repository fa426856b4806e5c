"""Where the scenario object goes (issue 42): a docking run followed call by call from
`run_dock`, every function that receives the scenario object itself as an argument, its module
named in the order first entered, with the entries that return to a module already left and
those that climb back to a layer earlier in the data flow (ARCHITECTURE.md's order: a cell
module after a jobs module, a cell module after an instrument).

    python benchmarks/scenario_path.py [SCENARIO]
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: The layers, top of the data flow first (ARCHITECTURE.md).
LAYERS = ("twin.kernel", "twin.scenario", "twin.cell", "twin.instruments", "twin.solvers", "twin.controllers",
          "twin.jobs", "twin.reports", "twin.record", "twin.studies", "twin.front")


def layer(module: str) -> int:
    return max((i for i, p in enumerate(LAYERS) if module == p or module.startswith(p + ".")), default=-1)


def trace(path: str) -> list[str]:
    from twin.jobs.dock.run import run_dock
    from twin.scenario import load_scenario

    s = load_scenario(path)
    entries: list[str] = []

    def profile(frame, event, arg):
        if event != "call":
            return
        mod = frame.f_globals.get("__name__", "")
        if not mod.startswith("twin."):
            return
        if any(v is s for v in frame.f_locals.values()):
            if not entries or entries[-1] != mod:
                entries.append(mod)

    sys.setprofile(profile)
    try:
        run_dock(s, seed=0)
    finally:
        sys.setprofile(None)
    return entries


def main() -> None:
    path = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "scenarios" / "fork_lug_docking.toml")
    entries = trace(path)
    distinct = list(dict.fromkeys(entries))
    returns = sum(1 for i, m in enumerate(entries) if m in entries[:i])
    # a climb: the scenario entering a layer earlier in the data flow than the one it was in
    climbs = [(a, b) for a, b in zip(entries, entries[1:]) if layer(b) < layer(a)]
    print(f"{len(entries)} entries into {len(distinct)} modules; {returns} return to a module left; "
          f"{len(climbs)} climb to a higher layer")
    print("in order:", " → ".join(m.removeprefix("twin.") for m in entries))
    for a, b in climbs:
        print(f"  climb: {a} → {b}")


if __name__ == "__main__":
    main()
