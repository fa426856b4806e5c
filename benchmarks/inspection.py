"""Cost of `twin inspect` per phase (issue 6), on these machines.

    python benchmarks/inspection.py [--runs N]

Runs the default inspection N times (seeds 0..N−1) and prints, per run, the wall time of
each phase (plan: points, stations, tours; drive: the AGV between stations; frame: the
Bursa–Wolf references; points: the closed-loop measurements; post: eq. 13–17), the
simulated time, points per minute of simulated time and the headline accuracies; medians
at the end.
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

from twin.jobs.inspect import run_inspect
from twin.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
PHASES = ("plan", "drive", "frame", "points", "post")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    s = load_scenario(ROOT / "scenarios" / "aileron_inspection.toml")
    print(f"{'seed':>4s}" + "".join(f"{p + ' s':>9s}" for p in PHASES)
          + f"{'wall s':>8s}{'sim s':>7s}{'pts/min':>8s}{'pos mm':>8s}{'RMS mm':>8s}{'u diff mm':>10s}")
    rows = []
    for seed in range(args.runs):
        r = run_inspect(s, seed=seed)
        rows.append(r)
        w = r["phase_wall_times_s"]
        print(f"{seed:4d}" + "".join(f"{w.get(p, 0.0):9.2f}" for p in PHASES)
              + f"{r['wall_time_s']:8.2f}{r['sim_time_s']:7.1f}{r['points_per_minute']:8.1f}"
              + f"{r['positioning_accuracy_mm']:8.4f}{r['positioning_rms_mm']:8.4f}"
              + f"{r['manufacturing_error_rms_diff_mm']:10.4f}", flush=True)
    med = statistics.median
    print("median" + "".join(f"{med([r['phase_wall_times_s'].get(p, 0.0) for r in rows]):9.2f}" for p in PHASES)
          + f"{med([r['wall_time_s'] for r in rows]):8.2f}{med([r['sim_time_s'] for r in rows]):7.1f}"
          + f"{med([r['points_per_minute'] for r in rows]):8.1f}; real-time factor "
          + f"{med([r['sim_time_s'] / r['wall_time_s'] for r in rows]):.1f}×")


if __name__ == "__main__":
    main()
