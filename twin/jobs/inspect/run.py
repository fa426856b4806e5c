"""`twin inspect`: the gantry paper's AGV-and-gantry surface inspection, end to end in physics.

1. **Plan** (`plan`): points, stations and tours from the CAD.
2. **Drive** (`twin.controllers.agv.drive`): the AGV drives to each station on its velocity servos under
   tracker feedback and stops with a stopping error.
3. **Frame** and **points** (`measure`): the gantry frame from reference points, then every
   point of the station's tour, closed on the tracker.
4. **Report** (`report`): eq. 13–17, the truth beside every point.

Faults per point — tracker beam broken (re-tried, then skipped), outside the gantry's reach,
no contact within the feed stroke — are reported with the run going on.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from twin.controllers.agv.drive import drive_to
from twin.controllers.agv.gantry import HOME, GantryAxes
from twin.cell.inspection import build_inspection_cell, tooling_points
from twin.kernel.errors import SolverError
from twin.instruments.suite import build_inspection_instruments
from twin.jobs.inspect import measure, report
from twin.jobs.inspect.plan import plan_inspection
from twin.kernel.signals import interrupted

#: Simulated time between recorded poses [s].
RECORD_PERIOD = 0.05


class InspectionRun:
    def __init__(self, scenario, *, seed=None, recorder=None, progress=None, redraw=None):
        self.s = scenario
        self.cell = build_inspection_cell(scenario, seed=seed, redraw=redraw)
        self.rec = recorder
        self.progress = progress or (lambda m: None)
        ins = build_inspection_instruments(self.cell, scenario.tracker, scenario.gantry.encoder_resolution)
        self.tracker, self.encoders = ins.tracker, ins.gantry_encoders
        self.r = scenario.gantry.smr_radius
        self.axes = GantryAxes(self.cell, self.step)
        self.cell.park(True)
        self.faults: list[str] = []
        self.results = []
        self.tours: list[dict] = []
        self.tooling_design = tooling_points(scenario)
        self.T_world_product_est = self.cell.T_world_product   # until the registration
        self.registration: dict = {}
        self.phase_wall: dict[str, float] = {}
        self._last_rec = -1.0
        self.agv_track: list[np.ndarray] = []   # the AGV's true plan position at each record [m]

    def step(self, n=1):
        for _ in range(n):
            self.cell.step()
            if self.rec is not None and self.cell.data.time - self._last_rec >= RECORD_PERIOD:
                self._record_motion()

    def _record_motion(self):
        d, c = self.cell.data, self.cell
        self._last_rec = d.time
        self.rec.at(d.time)
        self.rec.cell_poses(d.time, d.xpos, d.xmat)
        self.agv_track.append(c.T_world_agv_true()[:2, 3].copy())
        # the recording shows the true SMR (a display of the simulation, not a measurement)
        self.rec.points("cell/smr", d.xpos[c.smr_body][None], (240, 240, 240), radius=0.019)

    def _timed(self, phase, t):
        self.phase_wall[phase] = self.phase_wall.get(phase, 0.0) + time.perf_counter() - t

    def run(self) -> list:
        s, c = self.s, self.cell
        t = time.perf_counter()
        if s.plan.registration == "measured":
            self.T_world_product_est, self.registration = measure.register_product(self)
        plan = plan_inspection(c.aileron, self.T_world_product_est, c.axis_range, s.plan, self.r, c.streams.tour)
        self.tours = plan.tours
        self.phase_wall["plan"] = time.perf_counter() - t
        self.results = plan.points  # kept on the run: a stop mid-way loses nothing measured
        for k, idx in plan.order:
            t = time.perf_counter()
            self.axes.move(HOME.copy(), 0.4, 4.0)
            drive_to(c, self.tracker, lambda: measure.track(self, f"station {k} AGV fix", require_still=True, wait=1.0), self.step,
                     [plan.station_x[k], plan.y_line], s.agv, self.r, c.streams.agv_stop)
            self._timed("drive", t)
            t = time.perf_counter()
            bw = measure.gantry_frame(self)
            self._timed("frame", t)
            self.progress(f"station {k}: AGV at x = {c.T_world_agv_true()[0, 3]:.4f} m, gantry frame "
                          f"from {len(bw.residuals)} references, RMS {bw.rms * 1e3:.4f} mm; {len(idx)} points")
            t = time.perf_counter()
            if self.rec is not None:
                self.rec.static_loop(f"cell/tour/station{k}", plan.targets[idx], (80, 160, 255))
            for pt in [r for r in self.results if r.station == k]:
                for attempt in range(s.plan.retries + 1):
                    pt.fault, pt.tries = None, attempt + 1
                    measure.measure_point(self, pt, bw)
                    if not (pt.fault or "").startswith("tracker"):
                        break
                if pt.fault:
                    self.faults.append(f"{pt.name}: {pt.fault}")
            self._timed("points", t)
        return self.results


def run_inspect(scenario, *, seed=None, out: Path | None = None, record: Path | None = None,
                spawn=False, connect=None, progress=None, redraw=None) -> dict:
    """Run the inspection; the report (and recording) are written even when the run stops."""
    t0 = time.perf_counter()
    run = InspectionRun(scenario, seed=seed, progress=progress, redraw=redraw)
    rec = None
    if record is not None or spawn or connect:
        from twin.cell.geometry import describe   # rerun's import (0.5 s) only when recording
        from twin.record import Recorder, blueprint

        rec = Recorder("twin_inspect", seed=run.cell.seed, geometry=describe(run.cell.model),
                       blueprint=blueprint.inspect, path=record, spawn=spawn, connect=connect)
    run.rec = rec
    status, reason = "inspected", None
    ended = None   # told to end (Ctrl-C, SIGTERM, SIGHUP): the points measured are reported first
    try:
        if rec is not None:
            report.record_static(run, rec)
        results = run.run()
    except SolverError as exc:
        status, reason, results = "stopped", str(exc), run.results
    except KeyboardInterrupt as exc:
        ended, status, reason, results = exc, "stopped", interrupted(exc), run.results
    t = time.perf_counter()
    data = report.post_process(run, results)
    run.phase_wall["post"] = time.perf_counter() - t
    data |= {"scenario": scenario.path, "seed": run.cell.seed, "status": status, "reason": reason,
             "wall_time_s": time.perf_counter() - t0, "sim_time_s": float(run.cell.data.time),
             "phase_wall_times_s": run.phase_wall, "tours": run.tours,
             "faults": run.faults, "fault_count": len(run.faults), **report.registration(run),
             "recording": str(record) if record else None}
    dmap = report.deviation_map(run, data) if data["points"] else None
    if rec is not None:
        report.record_results(rec, results, data)
        if dmap is not None:
            rec.image("deviation_map", dmap[0], quality=95)
        if run.agv_track:  # plan view, x right and y up (the image's v is down)
            rec.track("agv_track", np.array(run.agv_track) * [1.0, -1.0])
        try:
            rec.close()
        except KeyboardInterrupt as exc:   # told to end while the sink takes the recording: the report first
            ended = ended or exc
    if out is not None:
        report.write(out, data)
        if dmap is not None:
            report.write_map(out, *dmap)
        from twin.reports import document

        document.inspect(data, out)
    if ended is not None:
        raise ended
    return data
