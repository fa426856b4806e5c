"""Time per call of the joint estimator (issue 14: ≤ 50 ms), on the observations of a real
docking run's local stage, beside the paper's pipeline on the same readings.

    MUJOCO_GL=egl python benchmarks/joint.py [--calls N]

Runs the joint docking scenario once, keeps the first local measurement's observations and
design as the stage passed them, then times (medians over N calls, one core):
- `joint.solve` (the adjustment, its covariance and the blunder tests);
- the paper's local estimate from the same readings (`paper_local.estimate`);
- the paper's covariance by linear propagation (`joint.propagated_covariance`).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from twin.cell import build_cell
from twin.jobs.dock import local_stage
from twin.jobs.dock.design import dock_design
from twin.jobs.dock.run import run_dock
from twin.scenario import load_scenario
from twin.solvers import joint

ROOT = Path(__file__).resolve().parents[1]


def median_s(fn, calls: int) -> float:
    fn()
    times = []
    for _ in range(calls):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--calls", type=int, default=50)
    args = ap.parse_args()
    captured = []
    solve = joint.solve

    def keep(obs, design, X0, E0):
        captured.append((obs, design, X0, E0))
        return solve(obs, design, X0, E0)

    joint.solve = keep
    try:
        scenario = load_scenario(ROOT / "scenarios" / "joint_docking.toml")
        report = run_dock(scenario)
    finally:
        joint.solve = solve
    obs, design, X0, E0 = captured[0]
    # the paper's estimate needs the dock design: rebuilt from the run's scenario and seed
    dd = dock_design(scenario, build_cell(scenario, seed=report.seed).layout)
    paper = local_stage.paper_estimator(design, dd, scenario.dock)
    t_joint = median_s(lambda: solve(obs, design, X0, E0), args.calls)
    t_paper = median_s(lambda: local_stage.paper_estimator(design, dd, scenario.dock)(obs), args.calls)
    t_prop = median_s(lambda: joint.propagated_covariance(paper, obs, design, X0, E0), max(args.calls // 10, 3))
    res = solve(obs, design, X0, E0)
    pairs = sum(len(v) for v in obs.angles_fixture.values()) + sum(len(v) for v in obs.angles_part.values())
    print(f"observations: {pairs} iGPS receiver-transmitter pairs, {obs.travel.size} plungers, "
          f"{len(obs.centre_px)} cameras; χ²/dof {res.chi2_per_dof:.2f}, blunders {res.blunders or 'none'}")
    print(f"joint.solve               {t_joint * 1e3:8.2f} ms per call (median of {args.calls})")
    print(f"paper's local estimate    {t_paper * 1e3:8.2f} ms per call   joint/paper {t_joint / t_paper:.1f}×")
    print(f"paper's propagated cov.   {t_prop * 1e3:8.2f} ms per call")
    # what limits the joint estimate: its predicted ΔP² and |θ|² (the covariance's traces
    # through ΔP's quadratic form and the rotation) split by source
    Q = dd.dp_form
    total_p, total_r = float(np.trace(Q @ res.cov)), float(np.trace(res.cov[:3, :3]))
    print(f"the joint's predicted RMS ΔP {np.sqrt(total_p) * 1e3:.4f} mm, RMS |θ| "
          f"{np.degrees(np.sqrt(total_r)):.5f}°; share of each source:")
    for name, c in sorted(res.by_source.items(), key=lambda kv: -np.trace(Q @ kv[1])):
        print(f"  {name:28s} ΔP {np.trace(Q @ c) / total_p * 100:5.1f} %   |θ| {np.trace(c[:3, :3]) / total_r * 100:5.1f} %")


if __name__ == "__main__":
    main()
