"""What a docking run writes into its run log beside the readings (`record.runlog`): the
header — the stated scenario (every section but `[actual]`, which is the world's) and the
calibrations the cell was given."""

from __future__ import annotations

from pathlib import Path

from twin.record.runlog import RunLog, stated
from twin.scenario import fingerprint


def open_log(path: Path | None) -> RunLog | None:
    return None if path is None else RunLog(path)


def log_header(run, scenario) -> None:
    """The header: what the cell states and was told, known before its first reading."""
    ins = run.ins
    cameras = {name: {"K": cam.K, "distortion": cam.dist, "T_world_cam": cam.T_world_cam_calibrated,
                      "aoi_px": cam.aoi} for name, cam in ins.cameras.items()}
    source = Path(scenario.path)
    run.runlog.header(job="dock", seed=run.cell.seed,
                      scenario={"path": str(source), "sha256": fingerprint(source) if source.is_file() else None},
                      stated=stated(scenario), calibration={"igps_transmitters": ins.igps.calibrated_poses(), "cameras": cameras})
