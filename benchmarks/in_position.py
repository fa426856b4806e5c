"""Holds that end in position against the fixed holds (issue 26, items 1–2), on these machines.

    python benchmarks/in_position.py [--trials N] [--scenario PATH]

Runs each of N trial seeds twice, with `[in_position] mode = "fixed"` and "signals", and
compares, stage by stage while the two runs take the same steps, the part's true pose (against
the target) at the moment each stage is measured: the position of its frame and its rotation.
The watches' readings draw from a stream of their own, so both runs' measurements draw the
same noise: what differs is only when they are taken. Prints the medians and the largest
differences, the simulated and the wall time per trial (medians, with their ratio), and how
long each kind of hold lasted with the signals. A study of each mode with common seeds
(`twin montecarlo … --sweep`) is the statistical check beside this one.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")

from twin.jobs.dock import run as dock_run  # noqa: E402
from twin.scenario import load_scenario  # noqa: E402
from twin.solvers.uncertainty import pose_log  # noqa: E402
from twin.study import trial_seed  # noqa: E402
from twin.transforms import inv_T  # noqa: E402


def one(scenario, seed: int) -> dict:
    """A run, with each stage's true pose (the part against the true target) as it was added."""
    poses: list[tuple[str, np.ndarray]] = []
    holds: list = []
    add = dock_run.DockingRun.add_stage

    def spy(self, name, *a, **k):
        ref = k.get("reference")
        ref = self.truth.T_world_target if ref is None else ref
        poses.append((name, self.truth.T_ref_part(ref)))
        holds[:] = self.holds
        return add(self, name, *a, **k)

    dock_run.DockingRun.add_stage = spy
    try:
        t0 = time.perf_counter()
        r = dock_run.run_dock(scenario, seed=seed)
        wall = time.perf_counter() - t0
    finally:
        dock_run.DockingRun.add_stage = add
    return {"status": r.status, "sim": r.sim_time, "wall": wall, "poses": poses, "holds": list(holds)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=8)
    ap.add_argument("--scenario", default="scenarios/fork_lug_docking.toml")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    modes = {m: load_scenario(a.scenario, {"in_position.mode": m}) for m in ("fixed", "signals")}
    one(modes["fixed"], trial_seed(a.seed, 10**6))   # warm-up: imports, model compile, render context
    dpos, drot, worst, sims, walls, held = [], [], [], {m: [] for m in modes}, {m: [] for m in modes}, {}
    for i in range(a.trials):
        seed = trial_seed(a.seed, i)
        out = {m: one(s, seed) for m, s in modes.items()}
        for m in modes:
            sims[m].append(out[m]["sim"])
            walls[m].append(out[m]["wall"])
        for what, s in out["signals"]["holds"]:
            held.setdefault(what, []).append(s)
        diverged = None
        for (name, Tf), (name_s, Ts) in zip(out["fixed"]["poses"], out["signals"]["poses"]):
            if name != name_s:
                diverged = name
                break
            e = pose_log(inv_T(Tf) @ Ts)
            dpos.append(np.linalg.norm(e[3:]) * 1e6)
            drot.append(np.degrees(np.linalg.norm(e[:3])))
            worst.append((dpos[-1], drot[-1], seed, name))
        print(f"seed {seed}: fixed {out['fixed']['status']} ({len(out['fixed']['poses'])} stages, "
              f"{out['fixed']['sim']:.1f} s simulated), signals {out['signals']['status']} "
              f"({len(out['signals']['poses'])} stages, {out['signals']['sim']:.1f} s)"
              + (f"; the procedures part at {diverged!r}" if diverged else ""), flush=True)
    dpos, drot = np.array(dpos), np.array(drot)
    print(f"\nthe true pose at each measurement, signals against fixed, over {len(dpos)} stages of {a.trials} seeds:")
    print(f"  position: median {np.median(dpos):.3f} µm, p95 {np.percentile(dpos, 95):.3f}, max {dpos.max():.3f}; "
          f"{np.mean(dpos <= 1.0) * 100:.0f} % within 1 µm")
    print(f"  rotation: median {np.median(drot):.2e}°, p95 {np.percentile(drot, 95):.2e}, max {drot.max():.2e}; "
          f"{np.mean(drot <= 1e-5) * 100:.0f} % within 1e-5°")
    for p, r, seed, name in sorted(worst, reverse=True)[:5]:
        print(f"  largest: seed {seed} {name!r}: {p:.3f} µm, {r:.2e}°")
    med = {m: statistics.median(v) for m, v in sims.items()}
    wmed = {m: statistics.median(v) for m, v in walls.items()}
    print(f"simulated time per trial: fixed {med['fixed']:.1f} s, signals {med['signals']:.1f} s "
          f"(ratio {med['signals'] / med['fixed']:.2f}); wall: fixed {wmed['fixed']:.2f} s, signals "
          f"{wmed['signals']:.2f} s (ratio {wmed['signals'] / wmed['fixed']:.2f})")
    for what, v in held.items():
        print(f"  hold {what}: median {statistics.median(v):.3f} s, max {max(v):.3f} s over {len(v)}")


if __name__ == "__main__":
    main()
