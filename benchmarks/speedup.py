"""The 2-worker speed-up of a docking study (issue 15), on these machines.

    python benchmarks/speedup.py [--trials 16] [--repeats 3] [--scenario PATH]

Each repeat runs the same trials (the same study seed) with 1 worker and then with 2
workers of the local backend, each study a fresh one as a user would start it (the 2-worker
pool's start-up included), and prints both wall times and their ratio; then the median
ratio over the repeats. The rows of the two studies are checked to be identical.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from twin.study import read_journal, run_study

ROOT = Path(__file__).resolve().parents[1]


def study(scenario: str, trials: int, workers: int) -> tuple[float, list[dict]]:
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        run_study(scenario, trials=trials, seed=1, out=Path(tmp), workers=workers)
        wall = time.perf_counter() - t
        rows = sorted(read_journal(Path(tmp) / "trials.jsonl"), key=lambda r: r["index"])
    return wall, [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=16)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--scenario", default=str(ROOT / "scenarios/fork_lug_docking.toml"))
    args = ap.parse_args()
    ratios = []
    for r in range(args.repeats):
        one, rows1 = study(args.scenario, args.trials, 1)
        two, rows2 = study(args.scenario, args.trials, 2)
        if rows1 != rows2:
            raise SystemExit("benchmarks/speedup.py: 1 and 2 workers gave different rows")
        ratios.append(one / two)
        print(f"repeat {r + 1}: 1 worker {one:6.1f} s ({one / args.trials:.2f} s/trial), "
              f"2 workers {two:6.1f} s: speed-up {one / two:.3f}×", flush=True)
    print(f"median speed-up over {args.repeats} repeats: {statistics.median(ratios):.3f}× "
          f"({args.trials} trials, {Path(args.scenario).name})")


if __name__ == "__main__":
    main()
