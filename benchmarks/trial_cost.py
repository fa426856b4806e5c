"""Where a docking trial's time goes (issue 15), on these machines.

    python benchmarks/trial_cost.py [--trials N] [--scenario PATH] [--baseline REV]

Runs N trials of the scenario's docking in this process (one worker, after one warm-up
trial) and prints the median wall time per trial, then, from a profile of one trial, the
share of the main consumers: the physics steps, the cameras (render, read-back, lens,
noise), the hole fits, the predicted uncertainties (reporting only), the collision watch.

`--baseline REV` first times the same trials with the code of git revision REV (a
worktree, in a subprocess, the scenario file of that revision) and prints the ratio: the
cost before a change against after, measured in one run on one machine. Both sides run
their own scenario file, so what the change set in the scenario (the cameras' AOI) counts.
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import statistics
import subprocess
import sys
import tempfile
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
         ("global stage's predicted covariance", "_predicted", "global_stage.py"),
         ("collision watch (_monitor)", "_monitor", "run.py"))


def timed(scenario: str, trials: int) -> float:
    """Median wall time of `trials` docking trials in this process, after one warm-up."""
    sc = load_scenario(scenario)
    dock.trial(sc, trial_seed(1, 0))  # warm-up: imports, renderer, caches
    walls = []
    for i in range(trials):
        t = time.perf_counter()
        row = dock.trial(sc, trial_seed(1, i))
        walls.append(time.perf_counter() - t)
        print(f"trial {i}: {walls[-1]:.2f} s ({row['status']})", flush=True)
    return statistics.median(walls)


def baseline(rev: str, scenario: str, trials: int) -> float:
    """`timed` with the code and scenario file of git revision `rev`, in a subprocess."""
    rel = Path(scenario).resolve().relative_to(ROOT)
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "tree"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "-q", "--detach", str(tree), rev], check=True)
        try:
            code = ("import sys; sys.argv = ['trial_cost']; import runpy; "
                    f"m = runpy.run_path({str(Path(__file__).resolve())!r}, run_name='baseline'); "
                    f"print('MEDIAN', m['timed']({str(tree / rel)!r}, {trials}))")
            out = subprocess.run([sys.executable, "-c", code], cwd=tree, env={**os.environ, "PYTHONPATH": str(tree)},
                                 capture_output=True, text=True, check=True).stdout
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)], check=True)
    return float(out.split("MEDIAN")[-1])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=5)
    ap.add_argument("--scenario", default=str(ROOT / "scenarios/fork_lug_docking.toml"))
    ap.add_argument("--baseline", metavar="REV", help="also time git revision REV, in the same run")
    args = ap.parse_args()
    before = None
    if args.baseline:
        print(f"baseline {args.baseline} …", flush=True)
        before = baseline(args.baseline, args.scenario, args.trials)
        print(f"baseline {args.baseline}: median {before:.2f} s per trial", flush=True)
    sc = load_scenario(args.scenario)
    now = timed(args.scenario, args.trials)
    print(f"median {now:.2f} s per trial on one worker ({args.trials} trials)")
    if before is not None:
        print(f"against {args.baseline}: {before:.2f} → {now:.2f} s per trial, {before / now:.2f}× faster")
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
