"""Where a docking trial's time goes (issue 15), on these machines.

    python benchmarks/trial_cost.py [--trials N] [--scenario PATH] [--baseline REV]

Runs N trials of the scenario's docking in this process (one worker, after one warm-up
trial) and prints the median wall time per trial, then, from a profile of one trial, the
share of the main consumers: the physics steps, the cameras (render, read-back, lens,
noise), the hole fits, the predicted uncertainties (reporting only), the collision watch.

`--baseline REV` times the same trials with the code of git revision REV (a worktree, in a
warmed subprocess, the scenario file of that revision), one trial of each in turn, and prints
the ratio: the cost before a change against after, measured in one run on one machine, each
pair of trials close enough in time that the host's drift falls on both. Both sides run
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
from twin.studies.montecarlo import trial_seed  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
#: (label, function name as the profiler lists it, its file's tail)
PARTS = (("physics steps (mj_step)", "mj_step", "~"),
         ("cameras: capture", "capture", "cameras.py"),
         ("hole fits (find_circle)", "find_circle", "circle.py"),
         ("paper's propagated covariance", "propagated_covariance", "joint.py"),
         ("global stage's predicted covariance", "_predicted", "global_stage.py"),
         ("collision watch (_monitor)", "_monitor", "run.py"))


def warmed(scenario: str):
    """The scenario, after one trial of it in this process: imports, renderer, caches."""
    sc = load_scenario(scenario)
    dock.trial(sc, trial_seed(1, 0))
    return sc


def serve(scenario: str) -> None:
    """One warm-up trial, then a trial for each index read from stdin, its wall time printed:
    the baseline's side of `main`, in a process of its own with the baseline's code."""
    sc = warmed(scenario)
    print("READY", flush=True)
    for line in sys.stdin:
        t = time.perf_counter()
        dock.trial(sc, trial_seed(1, int(line)))
        print(f"WALL {time.perf_counter() - t}", flush=True)


class Baseline:
    """Git revision `rev`'s code and scenario file in a worktree and a warmed process of its
    own, running one trial at a time when asked."""

    def __init__(self, rev: str, scenario: str):
        rel = Path(scenario).resolve().relative_to(ROOT)
        self.tmp = tempfile.TemporaryDirectory()
        self.tree = Path(self.tmp.name) / "tree"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "-q", "--detach", str(self.tree), rev], check=True)
        code = ("import sys; sys.argv = ['trial_cost']; import runpy; "
                f"runpy.run_path({str(Path(__file__).resolve())!r}, run_name='baseline')['serve']({str(self.tree / rel)!r})")
        self.proc = subprocess.Popen([sys.executable, "-c", code], cwd=self.tree, stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True, env={**os.environ, "PYTHONPATH": str(self.tree)})
        self._expect("READY")

    def _expect(self, word: str) -> str:
        for line in self.proc.stdout:
            if line.startswith(word):
                return line
        raise SystemExit(f"benchmarks/trial_cost.py: the baseline's process ended (exit {self.proc.wait()})")

    def trial(self, i: int) -> float:
        self.proc.stdin.write(f"{i}\n")
        self.proc.stdin.flush()
        return float(self._expect("WALL").split()[1])

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait()
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(self.tree)], check=True)
        self.tmp.cleanup()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=5)
    ap.add_argument("--scenario", default=str(ROOT / "scenarios/fork_lug_docking.toml"))
    ap.add_argument("--baseline", metavar="REV", help="also time git revision REV, in the same run")
    args = ap.parse_args()
    base = Baseline(args.baseline, args.scenario) if args.baseline else None
    sc = warmed(args.scenario)
    walls, before = [], []
    try:
        # trial by trial, the baseline's and this tree's in turn, so that the machine's drift
        # (these are shared hosts: a trial's cost moves by 1.5x over minutes) falls on both alike
        for i in range(args.trials):
            if base is not None:
                before.append(base.trial(i))
            t = time.perf_counter()
            row = dock.trial(sc, trial_seed(1, i))
            walls.append(time.perf_counter() - t)
            print(f"trial {i}: {walls[-1]:.2f} s ({row['status']})"
                  + (f", {args.baseline} {before[-1]:.2f} s" if base is not None else ""), flush=True)
    finally:
        if base is not None:
            base.close()
    now = statistics.median(walls)
    print(f"median {now:.2f} s per trial on one worker ({args.trials} trials)")
    if before:
        ratios = [b / w for b, w in zip(before, walls)]
        print(f"against {args.baseline}: {statistics.median(before):.2f} → {now:.2f} s per trial, "
              f"{statistics.median(before) / now:.2f}× faster (median of the paired ratios "
              f"{statistics.median(ratios):.2f}×, {min(ratios):.2f}–{max(ratios):.2f})")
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
