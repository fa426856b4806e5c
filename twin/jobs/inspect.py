"""`twin inspect`: the gantry paper's AGV-and-gantry surface inspection, end to end in physics.

1. **Plan** (eq. 1–4): points on chordwise feature lines of the nominal CAD, offset by the
   SMR radius along the normal; stations along x from the gantry's X stroke; per station a
   closed tour (the paper's GA–ACO, improved by local search by default).
2. **Drive** (physics): the AGV drives to each station on its velocity servos, the tracker
   fixing the parked SMR every `feedback_period_s` and the heading corrected from the
   successive displacement against the intended line; it stops with a stopping error.
3. **Frame**: at each station the gantry moves the SMR to `reference_points` positions, the
   tracker measures each, and Bursa–Wolf (eq. 5–12) maps gantry axis coordinates to world.
4. **Points**: per point, a fast move (the three axes' speeds apportioned so they arrive
   together) to the stand-off point u0 above the target, closed on the tracker until within
   `loop_tolerance_um`; a slow work feed along the normal until the SMR touches the true
   surface (detected from the contact, physically); the tracker reading once the SMR is
   still; a fast retreat.
5. **Post-processing** (eq. 13–17): noise points, projection onto the CAD, manufacturing
   error u and its bands, positioning accuracy (the paper's norm of the mean signed error and
   the RMS), points per minute of simulated time — estimated from the measurements, with
   the truth (the twin's deviation field) beside every point.

Faults per point — tracker beam broken (re-tried, then skipped), outside the gantry's reach,
no contact within the feed stroke — are reported with the run going on.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import time
from pathlib import Path

import numpy as np
import rerun as rr

from twin.cell.aileron import feature_points
from twin.cell.inspection import build_inspection_cell
from twin.errors import SolverError
from twin.instruments.encoders import Encoders
from twin.instruments.tracker import LaserTracker
from twin.solvers import gantry_plan, helmert, surface, tour
from twin.transforms import inv_T, transform_points

#: Reach kept free at each end of the X stroke for the AGV's stopping error [m].
STATION_MARGIN = 0.025
# Peaks of the quintic s(τ)'s derivatives: 15/8 and 10/√3.
_S1, _S2 = 1.875, 10.0 / np.sqrt(3.0)


@dataclasses.dataclass
class PointResult:
    name: str
    station: int
    target: np.ndarray            # Q: offset target (world) [m]
    nominal: np.ndarray           # the CAD point (world)
    normal: np.ndarray            # CAD normal (world)
    measured: np.ndarray | None = None    # P: SMR centre at contact (tracker)
    standoff_error: np.ndarray | None = None  # S − P_S after the closed loop
    true_centre: np.ndarray | None = None
    fault: str | None = None
    tries: int = 0
    time: float = 0.0


class InspectionRun:
    def __init__(self, scenario, *, seed=None, recorder=None, progress=None):
        self.s = scenario
        self.cell = build_inspection_cell(scenario, seed=seed)
        c = self.cell
        self.rec = recorder
        self.progress = progress or (lambda m: None)
        self.tracker = LaserTracker(c.model, c.data, scenario.tracker, c.rng["tracker"])
        self.encoders = Encoders(c.model, c.data, [f"agv/gantry_{a}_encoder" for a in "xyz"],
                                 scenario.gantry.encoder_resolution_um * 1e-6)
        self.r = scenario.gantry.smr_radius_mm * 1e-3
        self.cmd = np.array([0.5, 0.4, 0.0])      # gantry set-points (home: centre, top)
        c.data.ctrl[c.axis_ctrl] = self.cmd
        c.park(True)
        self.faults: list[str] = []
        self.results: list[PointResult] = []
        self.phase_wall: dict[str, float] = {}
        self._last_rec = -1.0

    # ------------------------------------------------------------------ low level
    def step(self, n=1):
        for _ in range(n):
            self.cell.step()
            if self.rec is not None and self.cell.data.time - self._last_rec >= 0.05:
                self._record_motion()

    def _record_motion(self):
        d, c = self.cell.data, self.cell
        self._last_rec = d.time
        self.rec.at(d.time)
        self.rec.pose("cell/agv", c.T_world_agv_true())
        # the recording shows the true SMR (a display of the simulation, not a measurement)
        self.rec.rec.log("cell/smr", rr.Points3D([d.xpos[c.smr_body]], radii=0.019, colors=[(240, 240, 240)]))

    def encoder_axes(self) -> np.ndarray:
        return np.array([r.measured[0] for r in self.encoders.measure()])

    def track(self, require_still=True, wait=0.5):
        """A tracker reading of the SMR centre (world) or (None, fault); waits up to `wait`
        seconds for the SMR to come to rest when a still reading is required."""
        t_end = self.cell.data.time + wait
        while True:
            r = self.tracker.measure(self.cell.smr_body, self.r, require_still=require_still)
            if r.valid:
                p = self.tracker.to_world(r.measured)
                if self.rec is not None:
                    self.rec.at(self.cell.data.time)
                    self.rec.rays("cell/tracker/beam", self.tracker.T_world_head[:3, 3][None], p[None], (255, 60, 60))
                return p, None
            if "moving" not in r.fault or self.cell.data.time >= t_end:
                return None, r.fault
            self.step(10)

    def move_axes(self, goal: np.ndarray, speed: float, accel: float) -> None:
        """Quintic set-point ramp to `goal`, all axes arriving together (speeds apportioned)."""
        start = self.cmd.copy()
        dist = float(np.max(np.abs(goal - start)))
        if dist == 0.0:
            return
        T = max(_S1 * dist / speed, np.sqrt(_S2 * dist / accel), 2e-3)
        n = int(np.ceil(T / self.cell.model.opt.timestep))
        for i in range(1, n + 1):
            tau = i / n
            s = tau ** 3 * (10 - 15 * tau + 6 * tau ** 2)
            self.cell.data.ctrl[self.cell.axis_ctrl] = start + s * (goal - start)
            self.step()
        self.cmd = goal.copy()

    def in_reach(self, g: np.ndarray) -> bool:
        lo, hi = self.cell.axis_range[:, 0] + 1e-3, self.cell.axis_range[:, 1] - 1e-3
        return bool(np.all(g >= lo) and np.all(g <= hi))

    # ------------------------------------------------------------------ AGV
    def drive_to(self, goal_xy: np.ndarray, rng) -> None:
        """Drive the AGV to `goal_xy` (world) along x on its velocity servos. Every feedback
        period the tracker fixes the parked SMR (tracking mode, while it moves). The heading
        is corrected by line interpolation: the direction of the displacement since the last
        fix against the intended line (+x through the goal) gives the lateral velocity that
        brings the AGV back onto the line. (The chassis is modelled holonomic — x, y slides
        and a yaw hinge — and the SMR parks over the yaw axis, so the yaw servo just holds.)
        It stops with a stopping error — its odometry between fixes — so the gantry frame is
        re-established at every station."""
        s, c = self.s, self.cell
        d = c.data
        v_max = s.agv.speed_mm_s * 1e-3
        period = max(1, int(round(s.agv.feedback_period_s / c.model.opt.timestep)))
        goal = np.asarray(goal_xy, float) + rng.normal(0.0, s.agv.stopping_error_mm * 1e-3, 2)
        yaw_error = rng.normal(0.0, np.radians(s.agv.stopping_error_deg))
        p0, fault = self.track(require_still=True, wait=1.0)
        if p0 is None:
            raise SolverError(f"AGV: the tracker cannot see the parked SMR ({fault})")
        c.park(False)
        # parked at the gantry's home the SMR sits over the AGV's centre: the AGV is steered by it
        target = goal
        est_prev = p0[:2]
        vy = 0.0
        for _ in range(400):
            remaining = target[0] - est_prev[0]
            if abs(remaining) < 0.5e-3:
                break
            vx = np.sign(remaining) * min(v_max, abs(remaining) / s.agv.feedback_period_s)
            d.ctrl[c.drive_ctrl] = [vx, vy, 0.0]
            self.step(period)
            r = self.tracker.measure(c.smr_body, self.r, require_still=False)
            if not r.valid:
                d.ctrl[c.drive_ctrl] = [0.0, 0.0, 0.0]
                raise SolverError(f"AGV: tracker feedback lost while driving ({r.fault})")
            est = self.tracker.to_world(r.measured)[:2]
            step = est - est_prev
            if abs(step[0]) > 1e-4:
                # line interpolation: where the present heading leads by the goal's x, against
                # the line y = goal y; steer out that offset over the next few fixes
                slope = step[1] / step[0]
                y_at_goal = est[1] + slope * (target[0] - est[0])
                vy = float(np.clip(vy - (y_at_goal - target[1]) / (4 * s.agv.feedback_period_s),
                                   -0.02, 0.02))
            est_prev = est
        d.ctrl[c.drive_ctrl] = [0.0, 0.0, yaw_error / 0.2]
        self.step(200)
        d.ctrl[c.drive_ctrl] = [0.0, 0.0, 0.0]
        c.park(True)
        self.step(int(0.5 / c.model.opt.timestep))

    # ------------------------------------------------------------------ frame
    def gantry_frame(self) -> helmert.BursaWolf:
        """Bursa–Wolf from gantry axis coordinates (encoders) to world (tracker), from the
        SMR at reference positions spread over the work volume, high above the product."""
        g = self.s.gantry
        lo, hi = self.cell.axis_range[:, 0], self.cell.axis_range[:, 1]
        rng = np.random.default_rng(7)  # fixed reference pattern: a calibration routine
        refs = []
        corners = [(0.05, 0.05), (0.95, 0.05), (0.95, 0.95), (0.05, 0.95), (0.5, 0.5), (0.25, 0.75)]
        for k in range(g.reference_points):
            fx, fy = corners[k] if k < len(corners) else rng.uniform(0.05, 0.95, 2)
            fz = 0.95 if k % 2 == 0 else 0.75
            refs.append(lo + np.array([fx, fy, fz]) * (hi - lo))
        axes, world = [], []
        for ref in refs:
            self.move_axes(ref, g.fast_speed_mm_s * 1e-3, g.fast_acceleration_mm_s2 * 1e-3)
            self.step(int(self.s.sim.settle_s / self.cell.model.opt.timestep))
            p, fault = self.track()
            if p is None:
                self.faults.append(f"gantry frame reference skipped: {fault}")
                continue
            axes.append(self.encoder_axes())
            world.append(p)
        if len(axes) < 4:
            raise SolverError(f"only {len(axes)} gantry reference points measured; Bursa–Wolf needs 4")
        return helmert.fit_bursa_wolf(np.array(axes), np.array(world))

    # ------------------------------------------------------------------ one point
    def measure_point(self, pt: PointResult, bw: helmert.BursaWolf) -> None:
        g, c = self.s.gantry, self.cell
        fast, acc = g.fast_speed_mm_s * 1e-3, g.fast_acceleration_mm_s2 * 1e-3
        S = pt.target + g.stand_off_mm * 1e-3 * pt.normal
        to_axes = lambda w: (inv_T_bw(bw, w[None]))[0]  # noqa: E731
        gS = to_axes(S)
        n_axes = bw.R.T @ pt.normal
        feed_end = to_axes(pt.target - (g.feed_stroke_mm * 1e-3 - 0.0) * pt.normal)
        if not (self.in_reach(gS) and self.in_reach(feed_end)):
            pt.fault = "outside the gantry's reach"
            return
        # fast to the stand-off point, then the closed tracker loop
        self.move_axes(gS, fast, acc)
        goal = gS.copy()
        P_S = None
        for _ in range(g.loop_iterations):
            self.step(int(0.05 / c.model.opt.timestep))
            P_S, fault = self.track()
            if P_S is None:
                pt.fault = f"tracker: {fault}"
                return
            err = S - P_S
            if np.linalg.norm(err) <= g.loop_tolerance_um * 1e-6:
                break
            goal = goal + bw.R.T @ err / (1.0 + bw.scale)
            self.move_axes(goal, fast, acc)
        pt.standoff_error = S - P_S
        # slow work feed along −n until contact
        feed = g.feed_speed_mm_s * 1e-3 * c.model.opt.timestep
        steps = int(np.ceil((g.stand_off_mm + g.feed_stroke_mm) * 1e-3 / feed))
        touched = False
        for _ in range(steps):
            goal = goal - n_axes * feed
            c.data.ctrl[c.axis_ctrl] = goal
            self.step()
            if c.smr_touching():
                touched = True
                break
        if not touched:
            pt.fault = "no contact within the work-feed stroke"
            self.cmd = goal
            self.move_axes(gS, fast, acc)
            return
        # hold where it touched, read once still
        self.cmd = self.encoder_axes()
        c.data.ctrl[c.axis_ctrl] = self.cmd
        P, fault = self.track(wait=0.5)
        pt.true_centre = c.data.xpos[c.smr_body].copy()
        pt.time = float(c.data.time)
        if P is None:
            pt.fault = f"tracker: {fault}"
        else:
            pt.measured = P
        self.move_axes(gS, fast, acc)

    # ------------------------------------------------------------------ the run
    def run(self) -> list[PointResult]:
        s, c = self.s, self.cell
        t = time.perf_counter()
        pts_p, normals_p, names = feature_points(c.aileron, s.plan)
        T_wp = c.T_world_product
        targets = gantry_plan.smr_offset(transform_points(T_wp, pts_p), normals_p @ T_wp[:3, :3].T, self.r)
        nominal = transform_points(T_wp, pts_p)
        normals = normals_p @ T_wp[:3, :3].T
        # the station pitch d of eq. 2–3 is the gantry's X stroke, less a margin at each end
        # for the AGV's stopping error
        stroke = float(np.diff(c.axis_range[0])[0])
        d = stroke - 2 * STATION_MARGIN
        x_min = float(nominal[:, 0].min())
        stations = gantry_plan.partition_stations(targets, [x_min - 1e-6 + d, 0.0, 0.0], d)
        self.station_tours = []
        order = []
        for k in range(1, len(stations.positions) + 1):
            idx = np.flatnonzero(stations.of_point == k)
            if len(idx) == 0:
                continue
            D = tour.distance_matrix(targets[idx])
            tr = tour.solve(D, s.plan.tour_method, c.rng["tour"]) if len(idx) > 2 else \
                tour.Tour(np.arange(len(idx)), tour.tour_length(D, np.arange(len(idx))), "trivial")
            self.station_tours.append({"station": k, "points": int(len(idx)), "method": tr.method,
                                       "length_mm": tr.length * 1e3})
            order.append((k, idx[tr.order]))
        self.phase_wall["plan"] = time.perf_counter() - t
        results = [PointResult(names[i], k, targets[i], nominal[i], normals[i]) for k, idx in order for i in idx]
        self.results = results  # kept on the run: a stop mid-way loses nothing measured
        y_line = float(nominal[:, 1].mean())
        drive_rng = c.rng["agv"]
        for k, idx in order:
            station_x = x_min + (k - 1) * d + d / 2.0 - 1e-6
            t = time.perf_counter()
            self.move_axes(np.array([0.5, 0.4, 0.0]), 0.4, 4.0)
            self.drive_to(np.array([station_x, y_line]), drive_rng)
            self.phase_wall["drive"] = self.phase_wall.get("drive", 0.0) + time.perf_counter() - t
            t = time.perf_counter()
            bw = self.gantry_frame()
            self.phase_wall["frame"] = self.phase_wall.get("frame", 0.0) + time.perf_counter() - t
            self.progress(f"station {k}: AGV at x = {c.T_world_agv_true()[0, 3]:.4f} m, gantry frame "
                          f"from {len(bw.residuals)} references, RMS {bw.rms * 1e6:.1f} µm; {len(idx)} points")
            t = time.perf_counter()
            if self.rec is not None:
                self.rec.rec.log(f"cell/tour/station{k}", rr.LineStrips3D(
                    [np.vstack([targets[idx], targets[idx[:1]]])], colors=[(80, 160, 255)], radii=0.001), static=True)
            for pt in [r for r in results if r.station == k]:
                for attempt in range(s.plan.retries + 1):
                    pt.fault, pt.tries = None, attempt + 1
                    self.measure_point(pt, bw)
                    if not (pt.fault or "").startswith("tracker"):
                        break
                if pt.fault:
                    self.faults.append(f"{pt.name}: {pt.fault}")
            self.phase_wall["points"] = self.phase_wall.get("points", 0.0) + time.perf_counter() - t
        return results


def inv_T_bw(bw: helmert.BursaWolf, world: np.ndarray) -> np.ndarray:
    """Gantry axis coordinates of world points under a Bursa–Wolf fit."""
    return (np.asarray(world, float) - bw.translation) @ bw.R / (1.0 + bw.scale)


@dataclasses.dataclass
class InspectReport:
    data: dict

    def as_dict(self) -> dict:
        return self.data


def run_inspect(scenario, *, seed=None, out: Path | None = None, record: Path | None = None,
                spawn=False, connect=None, progress=None) -> InspectReport:
    from twin.record import Recorder

    t0 = time.perf_counter()
    seed = scenario.seed if seed is None else seed
    rec = Recorder("twin_inspect", seed=seed, path=record, spawn=spawn, connect=connect) \
        if (record is not None or spawn or connect) else None
    run = InspectionRun(scenario, seed=seed, recorder=rec, progress=progress)
    status, reason = "inspected", None
    try:
        if rec is not None:
            _record_static(run, rec)
        results = run.run()
    except SolverError as exc:
        status, reason, results = "stopped", str(exc), getattr(run, "results", [])
    t = time.perf_counter()
    data = post_process(run, results)
    run.phase_wall["post"] = time.perf_counter() - t
    data |= {"scenario": scenario.path, "seed": run.cell.seed, "status": status, "reason": reason,
             "wall_time_s": time.perf_counter() - t0, "sim_time_s": float(run.cell.data.time),
             "phase_wall_times_s": run.phase_wall, "tours": getattr(run, "station_tours", []),
             "faults": run.faults, "fault_count": len(run.faults),
             "recording": str(record) if record else None}
    if rec is not None:
        ok = [r for r in results if r.measured is not None]
        if ok:
            u = np.array([p["estimated_error_mm"] for p in data["points"] if p["estimated_error_mm"] is not None])
            colours = [_colour(v) for v in u]
            rec.rec.log("cell/measured", rr.Points3D(
                [r.measured for r in ok], colors=colours, radii=0.004), static=True)
        for r in ok:  # manufacturing error, estimated and true, at the time each point was read
            row = next(p for p in data["points"] if p["name"] == r.name)
            rec.scalar("errors/manufacturing/estimated_mm", r.time, row["estimated_error_mm"])
            rec.scalar("errors/manufacturing/true_mm", r.time, row["true_error_mm"])
        rec.close()
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        points = data.pop("points")
        (out / "report.json").write_text(json.dumps(data | {"points_file": "points.csv"}, indent=1))
        with open(out / "points.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(points[0].keys()) if points else ["name"])
            w.writeheader()
            w.writerows(points)
        data["points"] = points
    return InspectReport(data)


def _colour(u_mm: float):
    a = min(abs(u_mm) / 0.8, 1.0)
    return (int(255 * a), int(200 * (1 - a)), int(255 * (1 - a)) if u_mm < 0 else 60)


def post_process(run: InspectionRun, results: list[PointResult]) -> dict:
    """Eq. 13–17 on the measured points, and the truth beside each."""
    s, c = run.s, run.cell
    a = c.aileron
    T_wp = c.T_world_product
    mesh_p = a.cad_mesh(s.part.cad_grid_mm * 1e-3)
    mesh = surface.TriangleMesh(transform_points(T_wp, mesh_p.vertices), mesh_p.faces)
    ok = [r for r in results if r.measured is not None]
    rows = []
    out = {"points_planned": len(results), "points_measured": len(ok)}
    if ok:
        P = np.array([r.measured for r in ok])
        Q = np.array([r.target for r in ok])
        me = surface.manufacturing_error(mesh, P, Q, run.r, s.plan.noise_threshold_mm * 1e-3)
        proj_p = transform_points(inv_T(T_wp), me.projected)
        u_true = a.deviation(proj_p[:, 0], proj_p[:, 1])
        standoff = np.array([r.standoff_error for r in ok])
        mean_norm, rms = surface.positioning_accuracy(standoff)
        good = ~me.noise
        diff = (me.error - u_true)[good]
        est_counts = me.band_counts
        true_counts, _ = np.histogram(np.abs(u_true[good]), bins=np.array(surface.BANDS))
        n_good = max(int(good.sum()), 1)
        times = np.array([r.time for r in ok])
        minutes = (times.max() - times.min()) / 60.0 if len(ok) > 1 else np.nan
        out |= {
            "positioning_accuracy_mm": mean_norm * 1e3,   # the paper's Table 1 statistic
            "positioning_mean_error_mm": (standoff.mean(axis=0) * 1e3).tolist(),
            "positioning_rms_mm": rms * 1e3,              # the honest figure
            "noise_points": int(me.noise.sum()),
            "manufacturing_error_rms_diff_mm": float(np.sqrt(np.mean(diff ** 2)) * 1e3),
            "bands_mm": ["0–0.2", "0.2–0.4", "0.4–0.6", "0.6–0.8", ">0.8"],
            "bands_estimated_percent": (100.0 * est_counts / n_good).tolist(),
            "bands_true_percent": (100.0 * true_counts / n_good).tolist(),
            "max_error_mm": float(me.error[good].max() * 1e3), "min_error_mm": float(me.error[good].min() * 1e3),
            "max_true_error_mm": float(u_true[good].max() * 1e3), "min_true_error_mm": float(u_true[good].min() * 1e3),
            "points_per_minute": len(ok) / minutes if minutes and minutes > 0 else None,
        }
    by_name = {}
    for i, r in enumerate(ok):
        by_name[r.name] = i
    for r in results:
        i = by_name.get(r.name)
        row = {"name": r.name, "station": r.station,
               "target_x_mm": r.target[0] * 1e3, "target_y_mm": r.target[1] * 1e3, "target_z_mm": r.target[2] * 1e3,
               "measured_x_mm": None, "measured_y_mm": None, "measured_z_mm": None,
               "projected_x_mm": None, "projected_y_mm": None, "projected_z_mm": None,
               "standoff_error_mm": None, "estimated_error_mm": None, "true_error_mm": None,
               "noise": None, "fault": r.fault, "tries": r.tries}
        if i is not None:
            row |= {"measured_x_mm": P[i, 0] * 1e3, "measured_y_mm": P[i, 1] * 1e3, "measured_z_mm": P[i, 2] * 1e3,
                    "projected_x_mm": me.projected[i, 0] * 1e3, "projected_y_mm": me.projected[i, 1] * 1e3,
                    "projected_z_mm": me.projected[i, 2] * 1e3,
                    "standoff_error_mm": float(np.linalg.norm(standoff[i]) * 1e3),
                    "estimated_error_mm": float(me.error[i] * 1e3), "true_error_mm": float(u_true[i] * 1e3),
                    "noise": bool(me.noise[i])}
        rows.append(row)
    out["points"] = rows
    return out


def _record_static(run: InspectionRun, rec) -> None:
    c = run.cell
    m = c.aileron.cad_mesh(run.s.part.cad_grid_mm * 1e-3)
    V = transform_points(c.T_world_product, m.vertices)
    rec.at(0.0)
    rec.rec.log("cell/product/cad", rr.Mesh3D(vertex_positions=V, triangle_indices=m.faces,
                                              vertex_colors=[(200, 205, 190)] * len(V)), static=True)
    # the true (manufactured) surface on the same grid, its deviation exaggerated ×100
    p = transform_points(inv_T(c.T_world_product), V)
    dz = c.aileron.z_true(p[:, 0], p[:, 1]) - c.aileron.z_nominal(p[:, 0], p[:, 1])
    Vt = V + np.outer(99.0 * dz, [0.0, 0.0, 1.0])
    rec.rec.log("cell/product/true_x100", rr.Mesh3D(vertex_positions=Vt, triangle_indices=m.faces,
                                                    vertex_colors=[(230, 150, 120)] * len(V)), static=True)
    rec.rec.log("cell/tracker", rr.Points3D([run.tracker.T_world_head[:3, 3]], radii=0.05, colors=[(220, 220, 200)]),
                static=True)
