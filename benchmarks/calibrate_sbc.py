"""`twin calibrate` proven on hidden worlds (issue 43, item 3), in full physics.

    python benchmarks/calibrate_sbc.py [--worlds 200] [--workers 2] [--seed 0] [--out DIR]
    python benchmarks/calibrate_sbc.py --curve [--workers 2]

Each world draws the factors the calibration learns (the iGPS angle noise's and the plungers')
from the calibration's own prior (log-uniform over 0.3–3), docks once with them as its
`[actual]` ratios, writes its run log, and is calibrated from that log alone, the world unseen.
Simulation-based calibration (Talts et al. 2018): each true factor's posterior CDF value is
uniform over the worlds when the inference is right; printed, per factor: the KS test's p-value
of that uniformity, the 20-bin rank histogram's χ² p-value, and the share of 95 % intervals
that cover the truth.

`--curve`: the learning curve — one world (iGPS noise 1.7×, plungers 0.6× their datasheets)
docked 30 times, calibrated from its first 1, 3, 10 and 30 logs.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
from scipy import stats  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "fork_lug_docking.toml"
FACTORS = ("igps_noise", "plungers")


def world(args) -> dict:
    """One hidden world: its factors, its docking's log, the calibration's CDF at the truth."""
    index, seed, tmp = args
    from twin.jobs.dock.run import run_dock
    from twin.scenario import load_scenario
    from twin.studies.calibrate.posterior import PRIOR
    from twin.studies.calibrate.run import calibrate

    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index,)))
    truth = {f: float(np.exp(rng.uniform(*np.log(PRIOR)))) for f in FACTORS}
    s = load_scenario(SCENARIO, {f"actual.{f}": v for f, v in truth.items()})
    log = Path(tmp) / f"world{index:04d}.jsonl"
    report = run_dock(s, seed=int(rng.integers(2**31)), log=log)
    r = calibrate(str(SCENARIO), [str(log)])
    out = {"index": index, "status": report.status, "truth": truth, "learned": r["learned"]}
    # the posterior's CDF at the truth, from the same statistics the command used
    for f in FACTORS:
        src = r["learned"][f]
        out[f"u_{f}"] = None if not src["dof"] else _cdf_at(src, truth[f])
    log.unlink()
    return out


def _cdf_at(src: dict, f_true: float) -> float:
    """The posterior's CDF at the true factor, from the statistics the command reported."""
    from twin.studies.calibrate.posterior import factor
    from twin.studies.calibrate.repeats import Scatter

    sc = src["scatter"]
    return factor(Scatter(sc["squares_si"], src["dof"], src["sets"]), sc["sigma_si"], sc["resolution_si"]).at(f_true)


def curve_run(args) -> str:
    index, tmp = args
    from twin.jobs.dock.run import run_dock
    from twin.scenario import load_scenario

    s = load_scenario(SCENARIO, {"actual.igps_noise": CURVE["igps_noise"], "actual.plungers": CURVE["plungers"]})
    log = Path(tmp) / f"run{index:03d}.jsonl"
    run_dock(s, seed=1000 + index, log=log)
    return str(log)


CURVE = {"igps_noise": 1.7, "plungers": 0.6}


def curve(workers: int) -> None:
    from twin.studies.calibrate.run import calibrate

    with tempfile.TemporaryDirectory() as tmp, ProcessPoolExecutor(
            workers, mp_context=multiprocessing.get_context("fork")) as pool:
        logs = list(pool.map(curve_run, [(i, tmp) for i in range(30)]))
        print(f"one world, {', '.join(f'{k} {v}x' for k, v in CURVE.items())} its datasheet")
        for n in (1, 3, 10, 30):
            r = calibrate(str(SCENARIO), logs[:n])["learned"]
            print(f"N = {n:2d}: " + "; ".join(
                f"{k} {r[k]['factor']['median']:.3f} ({r[k]['factor']['lo95']:.3f}–{r[k]['factor']['hi95']:.3f}, "
                f"{r[k]['dof']} dof)" for k in CURVE))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--worlds", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="runs/calibrate_sbc")
    ap.add_argument("--curve", action="store_true", help="the learning curve instead")
    a = ap.parse_args()
    if a.curve:
        return curve(a.workers)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp, ProcessPoolExecutor(
            a.workers, mp_context=multiprocessing.get_context("fork")) as pool:
        rows = []
        for i, row in enumerate(pool.map(world, [(i, a.seed, tmp) for i in range(a.worlds)])):
            rows.append(row)
            print(f"\r{i + 1}/{a.worlds} worlds", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    (out / "worlds.json").write_text(json.dumps(rows, indent=1))
    print(f"{a.worlds} hidden worlds (seed {a.seed}), {sum(r['status'] == 'docked' for r in rows)} docked")
    for f in FACTORS:
        u = np.array([r[f"u_{f}"] for r in rows if r[f"u_{f}"] is not None])
        counts = np.histogram(u, bins=20, range=(0, 1))[0]
        chi2 = stats.chisquare(counts).pvalue
        cover = np.mean((u > 0.025) & (u < 0.975))
        print(f"{f}: {len(u)} worlds; uniformity KS p = {stats.kstest(u, 'uniform').pvalue:.3f}, "
              f"rank histogram (20 bins) chi2 p = {chi2:.3f}; 95 % intervals cover {100 * cover:.1f} %")


if __name__ == "__main__":
    main()
