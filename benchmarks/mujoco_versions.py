"""Step time of the docking cell under two MuJoCo releases, measured in one run (issue 22).

    python benchmarks/mujoco_versions.py PYTHON_A PYTHON_B [--repeats N] [--seconds S]

Each PYTHON is the interpreter of a virtual environment that has this project installed
with one MuJoCo release, for example:

    grep -v '^mujoco' requirements-test.txt > /tmp/req40.txt   # the lock pins 4.1's mujoco packages
    python3 -m venv /tmp/mj40 && /tmp/mj40/bin/pip install -r /tmp/req40.txt mujoco==4.0.1 && /tmp/mj40/bin/pip install --no-deps -e .
    python3 -m venv /tmp/mj41 && /tmp/mj41/bin/pip install -r requirements-test.txt && /tmp/mj41/bin/pip install --no-deps -e .

The two sides alternate (A, B, A, B, …) in fresh subprocesses, so that a machine that
slows down part way slows both. Per side, the median over the repeats of:
  hold    — µs per `mj_step` of the composed docking cell holding its start pose: the
            six-leg closed chain and its servos, no contact (the constraint rows of the
            chain alone);
  trial   — wall seconds of one docking trial of the scenario (global stage, insertion,
            plungers on the lugs, cameras, compensation), after one warm-up trial;
  physics — the share of that trial spent in `mj_step` (profiled), in µs per step.
The ratio printed is A's median over B's.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: What one subprocess measures; it prints one JSON line.
PROBE = r"""
import cProfile, json, os, pstats, sys, time
os.environ.setdefault("MUJOCO_GL", "egl")
import mujoco
import twin.jobs.dock as dock
from twin.cell import build_cell
from twin.scenario import load_scenario
from twin.study import trial_seed

scenario, seconds = sys.argv[1], float(sys.argv[2])
sc = load_scenario(scenario)
cell = build_cell(sc)
steps = int(seconds / sc.sim.timestep_s)
mujoco.mj_step(cell.model, cell.data, nstep=100)
t = time.perf_counter()
mujoco.mj_step(cell.model, cell.data, nstep=steps)
hold_us = (time.perf_counter() - t) / steps * 1e6
dock.trial(sc, trial_seed(1, 0))  # warm-up: renderer, lens maps, caches
prof = cProfile.Profile()
t = time.perf_counter()
prof.enable()
row = dock.trial(sc, trial_seed(1, 1))
prof.disable()
trial_s = time.perf_counter() - t
stats = pstats.Stats(prof).stats
calls, step_s = 0, 0.0
for (file, _, name), (cc, nc, tt, ct, _) in stats.items():
    if "mj_step" in name:
        calls, step_s = calls + nc, step_s + tt
sim_steps = round(row["sim_time_s"] / sc.sim.timestep_s)
print(json.dumps({"mujoco": mujoco.__version__, "hold_us": hold_us, "trial_s": trial_s,
                  "physics_us": step_s / max(sim_steps, 1) * 1e6, "status": row["status"]}))
"""


def probe(python: str, scenario: str, seconds: float) -> dict:
    out = subprocess.run([python, "-c", PROBE, scenario, str(seconds)], cwd=ROOT, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("python_a")
    ap.add_argument("python_b")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=5.0, help="simulated seconds of the hold case")
    ap.add_argument("--scenario", default=str(ROOT / "scenarios/fork_lug_docking.toml"))
    args = ap.parse_args()
    runs = {"a": [], "b": []}
    for i in range(args.repeats):
        for side, python in (("a", args.python_a), ("b", args.python_b)):
            r = probe(python, args.scenario, args.seconds)
            runs[side].append(r)
            print(f"repeat {i} {side}: mujoco {r['mujoco']}, hold {r['hold_us']:.1f} µs/step, trial "
                  f"{r['trial_s']:.2f} s ({r['status']}), physics {r['physics_us']:.1f} µs/step", flush=True)
    med = {s: {k: statistics.median(r[k] for r in runs[s]) for k in ("hold_us", "trial_s", "physics_us")}
           for s in runs}
    va, vb = runs["a"][0]["mujoco"], runs["b"][0]["mujoco"]
    print(f"\nmedian of {args.repeats}, {args.scenario}")
    print(f"{'':28s}{'mujoco ' + va:>16s}{'mujoco ' + vb:>16s}{'ratio A/B':>12s}")
    for key, label, unit in (("hold_us", "hold: mj_step", "µs"), ("physics_us", "trial: mj_step", "µs"),
                             ("trial_s", "trial: wall", "s")):
        a, b = med["a"][key], med["b"][key]
        print(f"{label + ' (' + unit + ')':28s}{a:16.2f}{b:16.2f}{a / b:12.2f}")


if __name__ == "__main__":
    sys.exit(main())
