"""Where a docking trial's time goes (issue 15), on these machines.

    python benchmarks/trial_cost.py [--trials N] [--scenario PATH]

Runs N trials of the scenario's docking in this process (one worker, after one warm-up
trial) and prints the median wall time per trial, then, from a profile of one trial, the
share of the main consumers: the physics steps, the cameras (render, read-back, lens,
noise), the hole fits, the predicted uncertainties (reporting only), the collision watch.
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import statistics
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import twin.jobs.dock as dock  # noqa: E402
from twin.scenario import load_scenario  # noqa: E402
from twin.study import trial_seed  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
#: (label, function name as the profiler lists it, its file's tail)
PARTS = (("physics steps (mj_step)", "mj_step", "~"),
         ("cameras: capture", "capture", "cameras.py"),
         ("hole fits (find_circle)", "find_circle", "circle.py"),
         ("paper's propagated covariance", "propagated_covariance", "joint.py"),
         ("global stage's predicted covariance", "predicted", "global_stage.py"),
         ("collision watch (_monitor)", "_monitor", "run.py"))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=5)
    ap.add_argument("--scenario", default=str(ROOT / "scenarios/fork_lug_docking.toml"))
    args = ap.parse_args()
    sc = load_scenario(args.scenario)
    dock.trial(sc, trial_seed(1, 0))  # warm-up: imports, renderer, caches
    walls = []
    for i in range(args.trials):
        t = time.perf_counter()
        row = dock.trial(sc, trial_seed(1, i))
        walls.append(time.perf_counter() - t)
        print(f"trial {i}: {walls[-1]:.2f} s ({row['status']})", flush=True)
    print(f"median {statistics.median(walls):.2f} s per trial on one worker ({args.trials} trials)")
    prof = cProfile.Profile()
    t = time.perf_counter()
    prof.runcall(dock.trial, sc, trial_seed(1, 0))
    total = time.perf_counter() - t
    stats = pstats.Stats(prof).stats
    print(f"one profiled trial: {total:.2f} s (the profiler adds its own cost)")
    for label, name, tail in PARTS:
        cum = sum(v[3] for (file, _, fn), v in stats.items()
                  if (fn == name or fn.endswith(f".{name}>")) and file.endswith(tail))
        print(f"  {label:<38} {cum:6.2f} s  {cum / total * 100:5.1f} %")


if __name__ == "__main__":
    main()
