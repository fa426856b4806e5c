"""Throughput of `twin montecarlo` (issue 7), on these machines.

    python benchmarks/montecarlo.py [--trials N]

For docking and for inspection trials: trials per minute with 1 worker (the baseline) and
with 2 workers of the local backend, the speed-up, and the Ray backend with 2 workers;
backend overhead per trial = (study wall time × workers − Σ trial wall times) / trials.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from twin.studies.journal import read_journal
from twin.studies.montecarlo import run_study

ROOT = Path(__file__).resolve().parents[1]


def study(scenario, trials, workers, backend="local"):
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        run_study(str(scenario), trials=trials, seed=1, out=Path(tmp), workers=workers, backend=backend)
        wall = time.perf_counter() - t
        rows = read_journal(Path(tmp) / "trials.jsonl")
    busy = sum(r["wall_time_s"] for r in rows)
    return wall, busy, sum(r["ok"] for r in rows)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=16)
    args = ap.parse_args()
    n = args.trials
    for job, scenario in (("dock", ROOT / "scenarios/fork_lug_docking.toml"),
                          ("inspect", ROOT / "scenarios/aileron_inspection.toml")):
        m = max(2, n // 8) if job == "inspect" else n
        base = None
        for workers, backend in ((1, "local"), (2, "local"), (2, "ray")):
            wall, busy, ok = study(scenario, m, workers, backend)
            rate = m / wall * 60
            base = base or rate
            overhead = (wall * workers - busy) / m
            print(f"{job:8s}{backend:6s}{workers} workers: {m} trials ({ok} ok) in {wall:7.1f} s, "
                  f"{rate:6.2f} trials/min ({rate / workers:5.2f} per worker), speed-up {rate / base:4.2f}×, "
                  f"overhead {overhead:5.2f} s/trial", flush=True)


if __name__ == "__main__":
    main()
