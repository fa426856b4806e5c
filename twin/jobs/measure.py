"""`twin measure`: one reading of every instrument of the docking cell, truth beside it.

The cell is built at its start pose (the AGV-parked part at stand-off); the iGPS sweeps
the receivers, the plungers and leg encoders are read, and every camera takes a frame.
Receivers seen by ≥ 2 transmitters are intersected with the *calibrated* transmitter poses
(what a real cell would compute) and shown against their true positions.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import cv2
import numpy as np

from twin.cell import build_cell
from twin.jobs.dock.actual import actual
from twin.kernel.errors import TwinError
from twin.instruments.reading import ReadingLog
from twin.jobs.dock.instruments import docking_instruments
from twin.kernel.arguments import natural
from twin.kernel.outdir import make_out_dir
from twin.solvers.rays import locate_receivers


@dataclasses.dataclass
class MeasureReport:
    scenario: str
    seed: int
    log: ReadingLog
    receivers: list[dict]
    frames: list[dict]

    def as_dict(self) -> dict:
        return {"scenario": self.scenario, "seed": self.seed, "receivers": self.receivers,
                "frames": self.frames, **self.log.as_dict()}


def run_measure(scenario, *, seed: int | None = None, out: Path | None = None) -> MeasureReport:
    if out is not None:
        make_out_dir(out)   # before anything is read
    cell = build_cell(actual(scenario), seed=seed)   # the instruments read the world as it is
    ins = docking_instruments(cell)
    try:
        log = ReadingLog(cell.seed)
        sweep = ins.igps.measure()
        log.extend(sweep)
        log.extend(ins.plungers.measure())
        log.extend(ins.leg_encoders.measure())
        fixes = locate_receivers([sweep], ins.igps.calibrated_poses())
        receivers = []
        for name in ins.igps.receivers:
            seen = sum(r.target == name and r.valid for r in sweep)
            true = cell.data.site_xpos[ins.igps.receivers[name]]
            entry = {"name": name, "transmitters": seen, "true_mm": (true * 1e3).tolist()}
            if name in fixes:
                fix = fixes[name][0]
                entry |= {"measured_mm": (fix.point * 1e3).tolist(),
                          "error_mm": float(np.linalg.norm(fix.point - true) * 1e3),
                          "ray_condition": fix.condition}
            receivers.append(entry)
        frames = []
        for name, cam in ins.cameras.items():
            f = cam.capture()
            entry = {"camera": name, "time_s": f.time, "shape": list(f.image.shape), "K": f.K.tolist(),
                     "T_world_cam_calibrated": f.T_world_cam_calibrated.tolist(),
                     "T_world_cam_true": f.T_world_cam_true.tolist()}
            if out is not None:
                path = out / (name.split("/")[-1] + ".png")
                img = f.image if f.image.ndim == 2 else cv2.cvtColor(f.image, cv2.COLOR_RGB2BGR)
                if not cv2.imwrite(str(path), img):
                    raise TwinError(f"cannot write {path}")
                entry["file"] = str(path)
            frames.append(entry)
        report = MeasureReport(scenario.path, cell.seed, log, receivers, frames)
        if out is not None:
            (out / "readings.json").write_text(json.dumps(report.as_dict(), indent=1))
        return report
    finally:
        ins.close()


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", help="directory for readings.json and the camera frames (PNG)")
    p.add_argument("--seed", type=natural, help="the run's seed (default: the scenario's)")
    p.add_argument("--json", action="store_true", help="print the readings as JSON")


def run_cli(scenario, args) -> int:
    from twin.reports.measure import print_measure

    report = run_measure(scenario, seed=args.seed, out=Path(args.out) if args.out else None)
    if args.json:
        print(json.dumps(report.as_dict(), indent=2))
    else:
        print_measure(report.as_dict(), args.scenario, args.out)
    return 0
