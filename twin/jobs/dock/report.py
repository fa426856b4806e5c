"""The docking's report: per stage the estimated and the true docking metrics, the paper's
per-fork tables before and after compensation, status, times and the software versions."""

from __future__ import annotations

import dataclasses
import json
import platform
from pathlib import Path

import numpy as np


#: Exit statuses of a run.
DOCKED, NOT_CONVERGED, STOPPED = "docked", "not converged", "stopped"


@dataclasses.dataclass
class Stage:
    name: str
    sim_time: float
    estimated: dict
    true: dict
    forks: list[dict] | None = None
    predicted: dict | None = None       # the estimate's predicted uncertainty (1σ, 95 %)
    estimate_error: dict | None = None  # its actual error, from the truth: ΔP, |θ|, NEES, inside 95 %

    def as_dict(self) -> dict:
        out = {"name": self.name, "sim_time_s": self.sim_time, "estimated": self.estimated, "true": self.true}
        if self.forks is not None:
            out["forks"] = self.forks
        if self.predicted is not None:
            out["predicted"], out["estimate_error"] = self.predicted, self.estimate_error
        return out


@dataclasses.dataclass
class DockReport:
    scenario: str
    seed: int
    status: str
    reason: str | None
    stages: list[Stage]
    iterations: int
    wall_time: float
    sim_time: float
    stage_wall_times: dict
    forks_before: list[dict] | None
    forks_after: list[dict] | None
    gross_errors: list[str]
    recording: str | None
    watch: dict | None = None  # the collision watch's view beside the truth's (real watch only)
    blunders: list[str] = dataclasses.field(default_factory=list)  # named by the joint estimate

    def as_dict(self) -> dict:
        return {
            "scenario": self.scenario, "seed": self.seed, "status": self.status, "reason": self.reason,
            "iterations": self.iterations, "wall_time_s": self.wall_time, "sim_time_s": self.sim_time,
            "stage_wall_times_s": self.stage_wall_times,
            "stages": [s.as_dict() for s in self.stages],
            "forks_before": self.forks_before, "forks_after": self.forks_after,
            "igps_gross_errors": self.gross_errors, "blunders": self.blunders, "recording": self.recording,
            "software": software_versions(),
        } | ({"watch": self.watch} if self.watch is not None else {})

    def write(self, out: Path) -> None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "report.json").write_text(json.dumps(self.as_dict(), indent=1))


def software_versions() -> dict:
    import cv2
    import mujoco
    import rerun
    import ruckig
    import scipy

    return {"python": platform.python_version(), "mujoco": mujoco.__version__, "numpy": np.__version__,
            "scipy": scipy.__version__, "opencv": cv2.__version__, "ruckig": getattr(ruckig, "__version__", "?"),
            "rerun": rerun.__version__}


#: The ghosts' see-through colours: the part where the estimate puts it, where it really is.
GHOSTS = {"estimated": (255, 150, 40, 90), "true": (60, 200, 90, 90)}


def record_static(run, rec) -> None:
    """The cell's fixed content: the whole MuJoCo model (`twin.record.scene`), the iGPS
    transmitters, and the part's box twice — a ghost at the estimated pose, one at the true."""
    p = run.cell.scenario.part
    rec.at(0.0)
    rec.cell(run.cell.data.xpos, run.cell.data.xmat)
    for kind, colour in GHOSTS.items():
        rec.static_box(f"cell/ghosts/{kind}/wing", [0.0, 0.0, p.height_m - p.wing_thickness_m / 2.0],
                       [p.span_m / 2.0, p.chord_m / 2.0, p.wing_thickness_m / 2.0], colour)
        rec.static_points(f"cell/ghosts/{kind}/lugs", run.design.features.lug_holes, colour[:3], radius=0.015)
    rec.static_points("cell/igps/transmitters", np.array([t.T_world_true[:3, 3] for t in run.ins.igps.transmitters]),
                      (230, 90, 30), radius=0.08)
    rec.pose("cell/ghosts/true", run.truth.T_world_part())


def record_forks(rec, label: str, table: list[dict]) -> None:
    """Per fork, the estimated and the true Δa, Δb, Δc [µm] and α, γ [m°], as bars."""
    for kind in ("estimated", "true"):
        for key, unit, scale in (("da_mm", "um", 1e3), ("db_mm", "um", 1e3), ("dc_mm", "um", 1e3),
                                 ("alpha_deg", "mdeg", 1e3), ("gamma_deg", "mdeg", 1e3)):
            rec.bars(f"forks/{label}/{kind}/{key[:-3] if unit == 'um' else key[:-4]}_{unit}",
                     [e[kind][key] * scale for e in table])
