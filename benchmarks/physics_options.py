"""MuJoCo's solver options in the docking cell (issue 26, item 3), on these machines.

    python benchmarks/physics_options.py [--steps N] [--repeats R]

Times `mj_step` in the composed docking cell in two states that a trial spends its physics
in: the cell holding at its start (global stage: no contacts) and the part docked with the
plungers released onto the lug faces (local stage: 12 tip contacts). Each option set is timed
on a copy of the same state, alternating sets within every repeat, so the ratios are measured
in one run on one machine (medians). Also prints how many solver iterations a step takes, so
that an iteration limit or a tolerance is judged by what the solver actually does.

Option sets: MuJoCo's default for this model (nv = 54 < 60: a dense Jacobian; the Newton
solver), a sparse Jacobian, the Newton solver's tolerance loosened to 1e-6, and the CG and
PGS solvers. Whether a set is acceptable is
not decided here but by the contact and fidelity tests run with it (tests/test_physical_world.py,
tests/test_hexapod_fidelity.py, tests/test_instruments.py).
"""

from __future__ import annotations

import argparse
import copy
import os
import statistics
import time

os.environ.setdefault("MUJOCO_GL", "egl")   # before MuJoCo is imported: the cameras render

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from twin.cell import build_cell  # noqa: E402
from twin.jobs.dock import run as dock_run  # noqa: E402
from twin.scenario import load_scenario  # noqa: E402

SETS = {"default (dense)": {}, "sparse jacobian": {"jacobian": mujoco.mjtJacobian.mjJAC_SPARSE},
        "tolerance 1e-6": {"tolerance": 1e-6}, "CG solver": {"solver": mujoco.mjtSolver.mjSOL_CG},
        "PGS solver": {"solver": mujoco.mjtSolver.mjSOL_PGS}}


def docked_state(scenario, seed: int):
    """The cell of a real docking run at its end: the part in its forks on the plungers."""
    keep = {}
    close = dock_run.DockingRun.close

    def grab(self):
        keep["model"], keep["data"] = self.cell.model, copy.copy(self.cell.data)
        close(self)

    dock_run.DockingRun.close = grab
    try:
        r = dock_run.run_dock(scenario, seed=seed)
    finally:
        dock_run.DockingRun.close = close
    return r.status, keep["model"], keep["data"]


def time_steps(model, data, steps: int, options: dict) -> tuple[float, float, int]:
    m = copy.copy(model)
    for k, v in options.items():
        setattr(m.opt, k, v)
    d = copy.copy(data)
    its = np.zeros(steps, int)
    t = time.perf_counter()
    for i in range(steps):
        mujoco.mj_step(m, d)
        its[i] = d.solver_niter[0]
    return (time.perf_counter() - t) / steps, float(np.median(its)), int(d.ncon)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--scenario", default="scenarios/fork_lug_docking.toml")
    a = ap.parse_args()
    s = load_scenario(a.scenario)
    start = build_cell(s, seed=1)
    status, m_dock, d_dock = docked_state(s, 1)
    states = {"holding at the start": (start.model, start.data), f"docked ({status}), plungers on": (m_dock, d_dock)}
    print(f"nv {start.model.nv}, solver {start.model.opt.solver}, iterations {start.model.opt.iterations}, "
          f"tolerance {start.model.opt.tolerance:g}; {a.steps} steps × {a.repeats} repeats, median")
    for label, (m, d) in states.items():
        times = {k: [] for k in SETS}
        info = {}
        for _ in range(a.repeats):
            for k, opt in SETS.items():
                dt, its, ncon = time_steps(m, d, a.steps, opt)
                times[k].append(dt)
                info[k] = (its, ncon)
        base = statistics.median(times["default (dense)"])
        print(f"{label}:")
        for k in SETS:
            med = statistics.median(times[k])
            print(f"  {k:18s} {med * 1e6:7.1f} µs/step  ratio {med / base:5.2f}  solver iterations "
                  f"(median) {info[k][0]:.0f}, contacts {info[k][1]}")


if __name__ == "__main__":
    main()
