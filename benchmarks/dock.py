"""Accuracy and cost of `twin dock` over seeds (issue 5), on these machines.

    python benchmarks/dock.py [--seeds N] [--trajectory ruckig|quintic|both]

For each seed: exit status, local iterations, the true composite errors after the global
stage and at the end, the wall time of each stage, and for the first seed the same run with
its rerun recording (the `twin dock` default). Medians at the end; the paper's figures
(0.16 mm / 0.02° after global, 0.058 mm / 0.009° after local) beside them. The ideal
scenario (the perfect world) runs first as the baseline: the as-built default's median wall
time is given as a ratio of the ideal one measured in the same run.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import tempfile
import time
from pathlib import Path

from twin.jobs.dock import run_dock
from twin.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--trajectory", default="both", choices=("ruckig", "quintic", "both"))
    args = ap.parse_args()
    base = load_scenario(ROOT / "scenarios" / "fork_lug_docking.toml")
    ideal = load_scenario(ROOT / "scenarios" / "ideal.toml")
    laws = ("ruckig", "quintic") if args.trajectory == "both" else (args.trajectory,)
    walls = {}
    for name, scenario, law in [("ideal", ideal, laws[0])] + [("as built", base, law) for law in laws]:
        s = dataclasses.replace(scenario, dock=dataclasses.replace(scenario.dock, trajectory=law))
        print(f"{name}, trajectory {law}")
        print(f"{'seed':>6s}{'status':>15s}{'it':>4s}{'global mm':>11s}{'global °':>10s}{'final mm':>10s}"
              f"{'final °':>10s}{'global s':>10s}{'local s':>9s}{'wall s':>8s}{'sim s':>7s}")
        rows, within = [], 0
        for seed in range(args.seeds):
            r = run_dock(s, seed=seed)
            g = next((st.true for st in r.stages if st.name == "global"), None)
            f = r.stages[-1].true
            ok = r.status == "docked" and f["position_error_mm"] <= 0.058 and f["angle_error_deg"] <= 0.009
            within += ok
            rows.append((g, f, r))
            print(f"{seed:6d}{r.status:>15s}{r.iterations:4d}"
                  + (f"{g['position_error_mm']:11.4f}{g['angle_error_deg']:10.5f}" if g else " " * 21)
                  + f"{f['position_error_mm']:10.4f}{f['angle_error_deg']:10.5f}"
                  + f"{r.stage_wall_times.get('global', 0):10.2f}{r.stage_wall_times.get('local', 0):9.2f}"
                  + f"{r.wall_time:8.2f}{r.sim_time:7.1f}", flush=True)
        med = lambda xs: statistics.median(xs)  # noqa: E731
        gs = [g for g, _, _ in rows if g]
        print(f"median: global {med([g['position_error_mm'] for g in gs]):.4f} mm "
              f"{med([g['angle_error_deg'] for g in gs]):.5f}°, final "
              f"{med([f['position_error_mm'] for _, f, _ in rows]):.4f} mm "
              f"{med([f['angle_error_deg'] for _, f, _ in rows]):.5f}°, wall {med([r.wall_time for *_, r in rows]):.2f} s; "
              f"{within}/{len(rows)} within the paper's 0.058 mm / 0.009° (paper: global 0.16 mm / 0.02°)")
        walls[(name, law)] = med([r.wall_time for *_, r in rows])
        if name != "ideal":
            print(f"wall time {walls[(name, law)] / walls[('ideal', laws[0])]:.2f}× the ideal scenario's")
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        r = run_dock(base, out=Path(tmp), record=Path(tmp) / "dock.rrd")
        wall = time.perf_counter() - t
        size = (Path(tmp) / "dock.rrd").stat().st_size / 2**20
        print(f"default run with recording (seed {r.seed}): {r.status}, {wall:.2f} s wall "
              f"(global {r.stage_wall_times.get('global', 0):.2f} s, local {r.stage_wall_times.get('local', 0):.2f} s), "
              f"recording {size:.1f} MiB")


if __name__ == "__main__":
    main()
