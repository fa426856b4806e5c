"""A study's 2-worker speed-up and a recorded run's cost, as a user runs them (issue 26), on
these machines.

    python benchmarks/speedup.py [--trials 8] [--repeats 2] [--scenario PATH] [--baseline REV]

Each repeat starts fresh processes of the command line, as a user types them, and times their
wall clock, start-up and outputs included:

- `twin montecarlo SCENARIO --trials N --workers 1`, then `--workers 2` (the same study seed):
  the ratio is the speed-up; the rows of the two are checked to be identical. From the
  journals: each trial's mean cost with one worker and with two (two workers on two cores
  share caches, memory and the clock, and a lone worker renders and blurs with both cores),
  and the speed-up those costs allow with nothing else paid, 2 · T₁ / T₂;
- `twin dock SCENARIO` with its recording and with `--no-record`: the recording's ratio.

`--baseline REV` runs the same commands with the code and scenario file of git revision REV
(a worktree, put first on the path) in every repeat, alternating with this tree, so that each
ratio against it is measured in one run on one machine. Medians over the repeats.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from twin.studies.journal import read_journal

ROOT = Path(__file__).resolve().parents[1]


def _twin(tree: Path, *args: str) -> float:
    """Wall time of `twin ARGS` run from `tree` with its own code first on the path."""
    env = {**os.environ, "PYTHONPATH": str(tree), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    t = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import sys; from twin.front.cli import main; sys.exit(main())", *args],
                   cwd=tree, env=env, check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t


def _rows(journal: Path) -> list[dict]:
    return sorted(read_journal(journal), key=lambda r: (r["point"], r["index"]))


def measure(tree: Path, scenario: str, trials: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = {}
        for w in (1, 2):
            out[f"w{w}"] = _twin(tree, "montecarlo", scenario, "--trials", str(trials), "--workers", str(w),
                                 "--out", f"{tmp}/w{w}")
        one, two = _rows(Path(tmp, "w1/trials.jsonl")), _rows(Path(tmp, "w2/trials.jsonl"))
        strip = [[{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows] for rows in (one, two)]
        if len(one) != trials or strip[0] != strip[1]:
            raise SystemExit(f"benchmarks/speedup.py: 1 and 2 workers gave different rows ({tree})")
        out["t1"] = statistics.mean(r["wall_time_s"] for r in one)
        out["t2"] = statistics.mean(r["wall_time_s"] for r in two)
        out["rec"] = _twin(tree, "dock", scenario, "--out", f"{tmp}/rec")
        out["norec"] = _twin(tree, "dock", scenario, "--out", f"{tmp}/norec", "--no-record")
    return out


def _worktree(rev: str, tmp: str) -> Path:
    tree = Path(tmp) / "baseline"
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "-q", "--detach", str(tree), rev], check=True)
    return tree


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=8)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--scenario", default="scenarios/fork_lug_docking.toml", help="relative to the tree")
    ap.add_argument("--baseline", metavar="REV", help="also run git revision REV, in the same run")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"this tree": ROOT}
        if args.baseline:
            trees = {f"baseline {args.baseline}": _worktree(args.baseline, tmp), **trees}
        try:
            runs: dict[str, list[dict]] = {name: [] for name in trees}
            for r in range(args.repeats):
                for name, tree in trees.items():
                    m = measure(tree, args.scenario, args.trials)
                    runs[name].append(m)
                    print(f"repeat {r + 1}, {name}: montecarlo --trials {args.trials}: 1 worker {m['w1']:.1f} s, "
                          f"2 workers {m['w2']:.1f} s ({m['w1'] / m['w2']:.2f}×; a trial {m['t1']:.2f} s alone, "
                          f"{m['t2']:.2f} s beside another); dock recorded {m['rec']:.2f} s, "
                          f"unrecorded {m['norec']:.2f} s ({m['rec'] / m['norec']:.2f}×)", flush=True)
        finally:
            if args.baseline:
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(trees[next(iter(trees))])],
                               check=True)
    med = {name: {k: statistics.median(m[k] for m in ms) for k in ms[0]} for name, ms in runs.items()}
    print(f"medians over {args.repeats} repeats ({Path(args.scenario).name}):")
    for name, m in med.items():
        print(f"  {name}: montecarlo 1 worker {m['w1']:.1f} s, 2 workers {m['w2']:.1f} s, speed-up "
              f"{m['w1'] / m['w2']:.2f}× (2·T₁/T₂ = {2 * m['t1'] / m['t2']:.2f}× with nothing else paid); "
              f"dock recorded {m['rec']:.2f} s, unrecorded {m['norec']:.2f} s, {m['rec'] / m['norec']:.2f}×")
    if args.baseline:
        (b, bm), (_, nm) = med.items()
        print(f"  this tree against {b}: montecarlo 1 worker {bm['w1'] / nm['w1']:.2f}× faster, 2 workers "
              f"{bm['w2'] / nm['w2']:.2f}× faster; dock recorded {bm['rec'] / nm['rec']:.2f}× faster")


if __name__ == "__main__":
    main()
