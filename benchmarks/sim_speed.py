"""Simulation speed of the docking cell: real-time factor, steps/s, peak memory.

    python benchmarks/sim_speed.py [SCENARIO] [--seconds S] [--repeats N]

Three cases, each timed `repeats` times (median reported), on one core:
  bare    — a bare Stewart platform (the hexapod scene alone, unloaded), the baseline;
  hold    — the composed docking cell holding its pose (physics only);
  drive   — the cell following a quintic pose path, IK + feed-forward every 1 ms step.
Peak memory is the process's maximum resident set size after all cases.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import time
from pathlib import Path

import mujoco

from twin.cell import build_cell
from twin.cell.mjcf import models_dir
from twin.controllers.hexapod.controller import LegController
from twin.controllers.hexapod.drive import DriveLog, move_to
from twin.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]


def time_steps(model, data, steps: int) -> float:
    t = time.perf_counter()
    mujoco.mj_step(model, data, nstep=steps)
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario", nargs="?", default=str(ROOT / "scenarios/fork_lug_docking.toml"))
    ap.add_argument("--seconds", type=float, default=5.0, help="simulated seconds per repeat")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    scenario = load_scenario(args.scenario)
    dt = scenario.sim.timestep_s
    steps = int(args.seconds / dt)

    bare = mujoco.MjModel.from_xml_path(str(models_dir() / "hexapod/scene.xml"))
    rows = {}
    rows["bare"] = [time_steps(bare, mujoco.MjData(bare), steps) for _ in range(args.repeats)]
    cell_times, drive_times = [], []
    for _ in range(args.repeats):
        cell = build_cell(scenario)
        cell_times.append(time_steps(cell.model, cell.data, steps))
        cell = build_cell(scenario)
        ctl = LegController(cell.model, cell.data, cell.layout.hexapod_true)
        T0 = cell.layout.hexapod_true.T_base_home
        T1 = T0.copy()
        T1[0, 3] -= 0.02  # 20 mm at 10 mm/s: ~3.8 s of simulated motion
        t = time.perf_counter()
        log = DriveLog()
        move_to(cell, ctl, T0, T1, limits=cell.scenario.hexapod, log=log)
        drive_times.append((time.perf_counter() - t, log.sim_time))
    rows["hold"] = cell_times

    print(f"scenario {args.scenario}, timestep {dt * 1e3:g} ms, {args.seconds:g} s simulated per repeat, "
          f"median of {args.repeats}")
    print(f"{'case':8s}{'steps/s':>12s}{'real-time factor':>20s}{'vs bare':>10s}")
    base_rate = steps / statistics.median(rows["bare"])
    for name in ("bare", "hold"):
        rate = steps / statistics.median(rows[name])
        print(f"{name:8s}{rate:12.0f}{rate * dt:19.1f}×{rate / base_rate:10.2f}")
    wall = statistics.median(w for w, _ in drive_times)
    sim = drive_times[0][1]
    rate = sim / dt / wall
    print(f"{'drive':8s}{rate:12.0f}{rate * dt:19.1f}×{rate / base_rate:10.2f}")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak memory (max RSS) {peak:.0f} MiB")


if __name__ == "__main__":
    main()
