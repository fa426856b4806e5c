"""Cost and accuracy of the virtual instruments (issue 3), on these machines.

    python benchmarks/instruments.py [--frames N]

Rendering: renderer set-up time and ms per frame (render, mono conversion, seeded pixel
noise, 8-bit quantisation) of a measurement camera at full resolution (the baseline), 1/2
and 1/4, and of a colour monitoring camera; medians of N frames,
ratios against the full-resolution frame measured in the same run. Readings: the time of an
iGPS sweep (6 transmitters × 6 receivers, ray-cast line of sight), a plunger read and a
leg-encoder read. Accuracy: the iGPS 3-D point error of each receiver at the start pose from
2000 sweeps intersected with the true transmitter poses (noise only) and with the
calibrated ones (noise + this seed's calibration error).
"""

from __future__ import annotations

import argparse
import resource
import statistics
import time
from pathlib import Path

import numpy as np

from twin.cell import build_cell
from twin.instruments import offscreen
from twin.instruments.cameras import Camera
from twin.instruments.suite import RECEIVERS
from twin.jobs.dock.instruments import docking_instruments
from twin.scenario import load_scenario
from twin.solvers.rays import locate_receivers

ROOT = Path(__file__).resolve().parents[1]


def median_time(fn, n):
    ts = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=7)
    args = ap.parse_args()
    s = load_scenario(ROOT / "scenarios" / "fork_lug_docking.toml")
    cell = build_cell(s)
    ins = docking_instruments(cell)

    print("rendering (EGL, llvmpipe), medians")
    setups = []
    for _ in range(5):  # what `offscreen` saves per trial: a new target, made and freed
        t = time.perf_counter()
        offscreen.Target(cell.model, 2588, 1940).free()
        setups.append(time.perf_counter() - t)
    print(f"  render target set-up (2588×1940 buffer) {statistics.median(setups) * 1e3:5.1f} ms")
    base = None
    lens = s.camera.distortion
    for name, scale, dist in (("fork1_measure", 1.0, (0, 0, 0, 0)), ("fork1_measure", 1.0, lens),
                              ("fork1_measure", 0.5, (0, 0, 0, 0)), ("fork1_measure", 0.25, (0, 0, 0, 0)),
                              ("fork1_monitor", 1.0, (0, 0, 0, 0))):
        cam = Camera(cell.model, cell.data, f"fixture/{name}", downscale=scale, pixel_noise=2.0,
                     rng=np.random.default_rng(0), position_sigma=0.0, angle_sigma=0.0,
                     mono=name.endswith("_measure"), distortion=dist)
        name = name + (" + lens" if any(dist) else "")
        cam.capture()  # warm
        dt = median_time(cam.capture, args.frames)
        base = base or dt
        print(f"  {name} {cam.width}×{cam.height} ({scale:g})".ljust(40)
              + f"{dt * 1e3:8.1f} ms/frame  ({dt / base:.3f}× of full)")
        cam.close()

    print("readings, medians")
    part = list(RECEIVERS)
    print(f"  iGPS sweep, 6 × 6 rays with line of sight {median_time(lambda: ins.igps.measure(part), 50) * 1e3:8.2f} ms")
    print(f"  iGPS sweep, 6 × 10 rays (with the fixture's) {median_time(ins.igps.measure, 50) * 1e3:8.2f} ms")
    print(f"  12 plungers                            {median_time(ins.plungers.measure, 200) * 1e6:8.1f} µs")
    print(f"  6 leg encoders                         {median_time(ins.leg_encoders.measure, 200) * 1e6:8.1f} µs")

    print("iGPS point error at the start pose, 2000 sweeps (3-D RMS, per-axis σ)")
    tx_true = {t.name: t.T_world_true for t in ins.igps.transmitters}
    tx_cal = ins.igps.calibrated_poses()
    sweeps = [ins.igps.measure(part) for _ in range(2000)]
    for j in range(1, 7):
        name = f"P_A{j}"
        truth = cell.data.site_xpos[cell.model.site(f"part/{name}").id]
        out = {}
        for label, tx in (("true poses", tx_true), ("calibrated", tx_cal)):
            fixes = [locate_receivers([sw], tx)[name] for sw in sweeps]
            e = np.array([fix.point - truth for fix, _ in fixes])
            out[label] = (np.sqrt(np.mean(np.sum(e * e, axis=1))), e.std(axis=0), fixes[0][0].rays)
        rms, sd, k = out["true poses"]
        rms_c = out["calibrated"][0]
        print(f"  {name}: {k} transmitters, {rms * 1e3:.4f} mm (σ x/y/z {sd[0] * 1e3:.4f}/{sd[1] * 1e3:.4f}/"
              f"{sd[2] * 1e3:.4f} mm); with calibration error {rms_c * 1e3:.4f} mm")
    ins.close()
    print(f"peak memory {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")


if __name__ == "__main__":
    main()
