"""Where a docking run's first seconds go (issue 26, item 5), on these machines.

    python benchmarks/startup.py [--repeats 3] [--scenario PATH]

Each repeat starts a fresh Python process, as a user's command or a study's worker does, and
times in it, in order: the interpreter with twin's job imported (numpy, scipy, OpenCV, MuJoCo,
the job's modules), the scenario read, the cell composed and compiled, the instruments made
(render targets, lens maps), the rest of the run's set-up (design data, the collision watch's
own model), the first docking run, and a second run in the same process. The first run less the
second is what a cold process pays once (the renderer's first frames, caches); a study's worker
pays all of it once, then only the second-run figure per trial. Medians over the repeats.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import json, os, sys, time
t0 = time.perf_counter()
os.environ.setdefault("MUJOCO_GL", "egl")
import twin.jobs.dock  # noqa: F401
from twin.cell import build_cell
from twin.jobs.dock.instruments import docking_instruments
from twin.jobs.dock.actual import actual
from twin.jobs.dock.run import DockingRun, run_dock
from twin.scenario import load_scenario
out = {"imports": time.perf_counter() - t0}
t = time.perf_counter(); s = load_scenario(sys.argv[1]); out["scenario"] = time.perf_counter() - t
t = time.perf_counter(); cell = build_cell(actual(s), seed=1); out["cell (compose, compile)"] = time.perf_counter() - t
t = time.perf_counter(); ins = docking_instruments(cell); out["instruments (render targets, lens maps)"] = time.perf_counter() - t
ins.close()
t = time.perf_counter(); run = DockingRun(s, seed=1); full = time.perf_counter() - t; run.close()
out["run set-up in all (cell, instruments, design, watch)"] = full
t = time.perf_counter(); run_dock(s, seed=2); out["first docking run"] = time.perf_counter() - t
t = time.perf_counter(); run_dock(s, seed=2); out["second docking run"] = time.perf_counter() - t
out["process, to the second run's end"] = time.perf_counter() - t0
print(json.dumps(out))
"""


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "fork_lug_docking.toml"))
    args = ap.parse_args()
    runs = []
    for _ in range(args.repeats):
        t = time.perf_counter()
        res = subprocess.run([sys.executable, "-c", CHILD, args.scenario], capture_output=True, text=True, check=True)
        d = json.loads(res.stdout.strip().splitlines()[-1])
        d["interpreter start to exit"] = time.perf_counter() - t
        runs.append(d)
    print(f"{'phase':58s}{'median s':>10s}   (each of {args.repeats} fresh processes)")
    for key in runs[0]:
        print(f"{key:58s}{statistics.median(r[key] for r in runs):10.2f}   "
              + " ".join(f"{r[key]:.2f}" for r in runs))
    once = statistics.median(r["first docking run"] - r["second docking run"] for r in runs)
    print(f"\npaid once per process: the imports and the first run's extra {once:.2f} s; a study's worker pays them "
          "once, then the second-run figure per trial")


if __name__ == "__main__":
    main()
