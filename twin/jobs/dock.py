"""`twin dock`: the docking paper's closed-loop fork-lug docking, end to end in physics.

The run (SPEC §4, §6):

1. **Global stage.** The iGPS measures P_A1..6 (what is in line of sight), registration
   gives the part's pose, and the hexapod — driven by its legs in MuJoCo — turns the part
   to the target attitude about the lug-hole centroid (position held), then moves it to the
   stand-off pose (attitude held), on ruckig or quintic paths. Measure and correct
   `dock.global_iterations` times there, then insert along the forks' axis (−x) to the
   target with the plungers retracted, and settle.
2. **Local stage.** The plungers are released onto the lug faces: α, γ (and the lugs'
   axial position) per fork; the measurement cameras are rendered, the hole is fitted and
   back-projected onto the lug face plane: Δa, Δc per fork. The forks are fused with their
   weights, the correction pose composed (angles, the pitch β from the three centres,
   then the translation), turned into leg increments and executed in B steps; settle,
   measure again, until inside tolerance or the iteration limit.
3. **Safety.** Lug–ear contacts are watched during every motion; a contact, a pose out of
   the workspace, too few receivers, a plunger fault or "no circle found" stops the motion
   (the legs hold where they are) and ends the run with the reason — everything measured
   up to then stays in the report and the recording.
4. **Evaluation.** ΔP, Δθ, λ, η, χ, per-fork α, γ, Δa, Δb, Δc and coaxiality, estimated
   (from the instruments only) and true (from MuJoCo), after each stage.

The estimation code sees readings, calibrated instrument poses, the design (CAD) geometry
and the hexapod's own (scenario-selected) geometry — never the simulation's truth.
"""

from __future__ import annotations

import dataclasses
import platform
import time
from pathlib import Path

import mujoco
import numpy as np

from twin.cell import build_cell
from twin.errors import SolverError, TwinError, WorkspaceError
from twin.hexapod.controller import LegController
from twin.hexapod.drive import DriveLog, follow, settle
from twin.hexapod.geometry import forward_kinematics
from twin.hexapod.motion import quintic_path, ruckig_path
from twin.instruments.igps import locate_receivers
from twin.instruments.suite import build_instruments
from twin.solvers import compensation, docking_metrics, monocular, plane_angles, registration
from twin.solvers.circle import find_circle
from twin.transforms import inv_T, make_T, transform_points

#: Time between iGPS sweeps [s] (40 Hz).
IGPS_PERIOD = 0.025
#: Plunger readings averaged per local measurement (1 ms apart).
PLUNGER_READS = 20
#: Exit statuses of a run.
DOCKED, NOT_CONVERGED, STOPPED = "docked", "not converged", "stopped"


class StopRun(TwinError):
    """A safety stop: the motion is halted and the run ends with this reason."""


@dataclasses.dataclass
class Stage:
    name: str
    sim_time: float
    estimated: dict
    true: dict
    forks: list[dict] | None = None

    def as_dict(self) -> dict:
        out = {"name": self.name, "sim_time_s": self.sim_time, "estimated": self.estimated, "true": self.true}
        if self.forks is not None:
            out["forks"] = self.forks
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

    def as_dict(self) -> dict:
        import cv2
        import ruckig
        import scipy

        return {
            "scenario": self.scenario, "seed": self.seed, "status": self.status, "reason": self.reason,
            "iterations": self.iterations, "wall_time_s": self.wall_time, "sim_time_s": self.sim_time,
            "stage_wall_times_s": self.stage_wall_times,
            "stages": [s.as_dict() for s in self.stages],
            "forks_before": self.forks_before, "forks_after": self.forks_after,
            "igps_gross_errors": self.gross_errors, "recording": self.recording,
            "software": {"python": platform.python_version(), "mujoco": mujoco.__version__,
                         "numpy": np.__version__, "scipy": scipy.__version__, "opencv": cv2.__version__,
                         "ruckig": getattr(ruckig, "__version__", "?"), "rerun": _rerun_version()},
        }


def _rerun_version() -> str:
    import rerun

    return rerun.__version__


def _normal_angles_deg(R) -> tuple[float, float]:
    a, g = plane_angles.normal_angles(R)
    return float(np.degrees(a)), float(np.degrees(g))


class DockingRun:
    """One docking run: the cell, its instruments, the leg controller and the estimates."""

    def __init__(self, scenario, *, seed: int | None = None, recorder=None, progress=None):
        self.s = scenario
        self.cell = build_cell(scenario, seed=seed)
        self.ins = build_instruments(self.cell)
        self.rec = recorder
        self.progress = progress or (lambda msg: None)
        L = self.cell.layout
        geometry = L.hexapod_true if scenario.hexapod.controller_geometry == "true" else L.hexapod_nominal
        self.ctl = LegController(self.cell.model, self.cell.data, geometry)
        self.log = DriveLog()
        self.stages: list[Stage] = []
        self.iterations = 0
        self.gross_errors: list[str] = []
        self.forks_before: list[dict] | None = None   # the paper's Tables 2 and 3, before …
        self.forks_after: list[dict] | None = None    # … and after compensation
        # design (CAD) data the estimation may use
        self.features = L.features
        self.T_world_target = L.T_world_part_target
        self.R_wf = self.T_world_target[:3, :3]          # fork frames' axes
        self.pivot_part = self.features.lug_holes.mean(axis=0)
        self.T_platform_part = L.T_platform_part
        self.T_bp_cmd = L.T_base_platform_initial        # what the controller holds
        self.ctl.hold(self.T_bp_cmd)
        self._contact_pairs = self._lug_ear_pairs()
        self._leg_sensor = np.array([self.cell.model.sensor_adr[self.cell.model.sensor(f"hexapod/leg{k}_encoder").id]
                                     for k in range(1, 7)])
        self._last_record = -1.0
        m = self.cell.model
        self._lug_bodies = [m.body(f"part/lug{k}").id for k in (1, 2, 3)]
        self._fork_bodies = [m.body(f"fixture/fork{k}").id for k in (1, 2, 3)]

    # ------------------------------------------------------------------ safety
    def _lug_ear_pairs(self) -> set[tuple[int, int]]:
        m = self.cell.model
        lugs = [m.geom(f"part/lug{k}_collision").id for k in (1, 2, 3)]
        ears = [m.geom(f"fixture/fork{k}_{e}").id for k in (1, 2, 3) for e in ("ear_near", "ear_far", "bottom")]
        return {(a, b) for a in lugs for b in ears} | {(b, a) for a in lugs for b in ears}

    def contact_fault(self) -> str | None:
        d, m = self.cell.data, self.cell.model
        for i in range(d.ncon):
            c = d.contact[i]
            if (c.geom1, c.geom2) in self._contact_pairs and c.dist < 0:
                return (f"unplanned contact between {m.geom(c.geom1).name} and {m.geom(c.geom2).name} "
                        f"at t = {d.time:.3f} s ({-c.dist * 1e6:.1f} µm deep)")
        return None

    def _monitor(self):
        fault = self.contact_fault()
        if self.rec is not None and self.cell.data.time - self._last_record >= 0.05:
            self._record_motion()
        return fault

    # ------------------------------------------------------------------ motion
    def _path(self, T0, T1, pivot_platform):
        hx = self.s.hexapod
        kw = dict(max_velocity=hx.max_velocity_mm_s * 1e-3, max_acceleration=hx.max_acceleration_mm_s2 * 1e-3,
                  max_jerk=hx.max_jerk_mm_s3 * 1e-3, pivot=pivot_platform)
        make = ruckig_path if self.s.dock.trajectory == "ruckig" else quintic_path
        return make(self.ctl.geometry, T0, T1, **kw)

    def move(self, T_bp_goal: np.ndarray, what: str) -> None:
        """Drive the legs to a platform goal (controller's base frame), contact-watched."""
        pivot = transform_points(self.T_platform_part, self.pivot_part[None])[0]
        try:
            path = self._path(self.T_bp_cmd, T_bp_goal, pivot)
            reason = follow(self.cell, self.ctl, path, log=self.log, monitor=self._monitor)
        except WorkspaceError as exc:
            raise StopRun(f"{what}: {exc}") from None
        if reason:
            self._hold_here()
            raise StopRun(f"{what}: {reason}")
        self.T_bp_cmd = T_bp_goal

    def _hold_here(self) -> None:
        """After a stop, hold the commanded set-points (already written) and let it settle."""
        settle(self.cell, 0.2, log=self.log)

    def settle(self, seconds: float | None = None) -> None:
        n = int(round((self.s.sim.settle_s if seconds is None else seconds) / 0.05))
        for _ in range(max(n, 1)):
            settle(self.cell, 0.05, log=self.log)
            fault = self._monitor()
            if fault:
                raise StopRun(f"while settling: {fault}")

    # ------------------------------------------------------------------ global measurement
    def encoder_pose(self) -> np.ndarray:
        """T_base_platform from the leg encoders through the controller's geometry (FK)."""
        travel = np.array([r.measured[0] for r in self.ins.leg_encoders.measure()])
        return forward_kinematics(self.ctl.geometry, self.ctl.L0 + travel, T_guess=self.T_bp_cmd)

    def igps_pose(self, sweeps: int | None = None) -> tuple[np.ndarray, dict]:
        """The part's pose in world from averaged iGPS sweeps and registration (the iGPS
        runs at 40 Hz: consecutive sweeps are 25 ms of simulated time apart)."""
        k = self.s.dock.igps_sweeps if sweeps is None else sweeps
        sweeps = []
        for i in range(k):
            if i:
                settle(self.cell, IGPS_PERIOD, log=self.log)
            sweeps.append(self.ins.igps.measure())
        fixes = locate_receivers(sweeps, self.ins.igps.calibrated_poses())
        design_all = self.features.named()
        names = [n for n in self.ins.igps.receivers if n in fixes]
        pts = [fixes[n][0].point for n in names]
        design = [design_all[n] for n in names]
        rays_out = [(o, fixes[n][0].point) for n in names for o in fixes[n][1]]
        if len(names) < 3:
            seen = ", ".join(names) or "none"
            raise StopRun(f"too few iGPS receivers in view: {len(names)} of {len(self.ins.igps.receivers)} "
                          f"measured ({seen}); a pose needs 3")
        try:
            result = registration.robust_fit(np.array(design), np.array(pts))
        except SolverError as exc:
            raise StopRun(f"iGPS registration: {exc}") from None
        gross = [names[i] for i in result.gross_errors]
        for g in gross:
            if g not in self.gross_errors:
                self.gross_errors.append(g)
        T = make_T(result.fit.R, result.fit.t)
        if self.rec is not None:
            self.rec.at(self.cell.data.time)
            true_pts = np.array([self.cell.data.site_xpos[self.ins.igps.receivers[n]] for n in names])
            self.rec.points("cell/igps/measured", np.array(pts), (255, 140, 0), labels=names)
            self.rec.points("cell/igps/true", true_pts, (40, 200, 40))
            self.rec.rays("cell/igps/rays", np.array([o for o, _ in rays_out]),
                          np.array([e for _, e in rays_out]), (255, 200, 80))
        return T, {"receivers": names, "gross_errors": gross, "rms_mm": result.fit.rms * 1e3}

    def base_estimate(self, T_world_part_est: np.ndarray) -> np.ndarray:
        """Where the hexapod base stands in world (the AGV parked it): from the part's
        measured pose and the legs' own forward kinematics."""
        return T_world_part_est @ inv_T(self.T_platform_part) @ inv_T(self.encoder_pose())

    def platform_goal(self, T_world_base_est: np.ndarray, T_world_part_goal: np.ndarray) -> np.ndarray:
        return inv_T(T_world_base_est) @ T_world_part_goal @ inv_T(self.T_platform_part)

    # ------------------------------------------------------------------ metrics
    def true_T_target_part(self) -> np.ndarray:
        return inv_T(self.T_world_target) @ self.cell.T_world_part_true()

    def quality(self, T_target_part: np.ndarray, d_alpha=None, d_gamma=None) -> dict:
        if d_alpha is None:
            d_alpha, d_gamma = plane_angles.normal_angles(T_target_part[:3, :3])
        f = self.features
        q = docking_metrics.docking_quality(T_target_part, f.attitude, f.evaluation, f.lug_holes, d_alpha, d_gamma)
        return q.as_dict_mm_deg()

    def true_forks(self) -> list[dict]:
        """Per fork, from MuJoCo: the lug's α, γ and hole-centre offset in the fork frame, and
        coaxiality (radial offset of the lug hole axis and its tilt)."""
        d = self.cell.data
        out = []
        for k in range(3):
            T_wl = make_T(d.xmat[self._lug_bodies[k]].reshape(3, 3), d.xpos[self._lug_bodies[k]])
            T_wf = make_T(d.xmat[self._fork_bodies[k]].reshape(3, 3), d.xpos[self._fork_bodies[k]])
            T_fl = inv_T(T_wf) @ T_wl
            a, g = _normal_angles_deg(T_fl[:3, :3])
            c = T_fl[:3, 3]
            axis = T_fl[:3, :3] @ np.array([0.0, 1.0, 0.0])
            out.append({"fork": k + 1, "alpha_deg": a, "gamma_deg": g, "da_mm": c[0] * 1e3, "db_mm": c[1] * 1e3,
                        "dc_mm": c[2] * 1e3, "coaxiality_mm": float(np.hypot(c[0], c[2]) * 1e3),
                        "axis_tilt_deg": float(np.degrees(np.arccos(np.clip(axis[1], -1, 1))))})
        return out

    def add_stage(self, name: str, estimated: dict, forks=None, reference: np.ndarray | None = None) -> Stage:
        """Record a stage: the estimate as given, the truth from MuJoCo, both against
        `reference` (the pose the stage aims at; the target by default)."""
        ref = self.T_world_target if reference is None else reference
        true = self.quality(inv_T(ref) @ self.cell.T_world_part_true())
        st = Stage(name, float(self.cell.data.time), estimated, true, forks)
        self.stages.append(st)
        if self.rec is not None:
            t = self.cell.data.time
            for kind, q in (("true", true), ("estimated", estimated)):
                if q:
                    self.rec.scalar(f"errors/{kind}/position_mm", t, q["position_error_mm"])
                    self.rec.scalar(f"errors/{kind}/angle_deg", t, q["angle_error_deg"])
        self.progress(f"{name}: true ΔP {true['position_error_mm']:.4f} mm, Δθ {true['angle_error_deg']:.5f}°"
                      + (f"; estimated {estimated['position_error_mm']:.4f} mm, {estimated['angle_error_deg']:.5f}°"
                         if estimated else ""))
        return st

    def _record_motion(self) -> None:
        d = self.cell.data
        t = d.time
        self._last_record = t
        self.rec.at(t)
        self.rec.pose("cell/part", self.cell.T_world_part_true())
        travel = d.sensordata[self._leg_sensor]
        cmd = d.ctrl[self.ctl._pos]
        for k in range(6):
            self.rec.scalar(f"legs/length/leg{k + 1}", t, (self.ctl.L0[k] + travel[k]) * 1e3)
            self.rec.scalar(f"legs/command/leg{k + 1}", t, (self.ctl.L0[k] + cmd[k]) * 1e3)

    # ------------------------------------------------------------------ stages
    def global_stage(self) -> None:
        s = self.s
        aim = make_T(p=np.asarray(s.dock.aim_offset_mm) * 1e-3)
        T_target_aim = self.T_world_target @ aim
        T_standoff = T_target_aim @ make_T(p=[s.forks.stand_off_mm * 1e-3, 0.0, 0.0])
        self.plungers_retract(True)
        self.settle(0.3)
        T_est, info = self.igps_pose()
        self.add_stage("initial", self.quality(inv_T(self.T_world_target) @ T_est))
        for it in range(s.dock.global_iterations):
            T_wb = self.base_estimate(T_est)
            # phase 1: attitude, control point held
            c_world = transform_points(T_est, self.pivot_part[None])[0]
            R_goal = T_standoff[:3, :3]
            T_att = make_T(R_goal, c_world - R_goal @ self.pivot_part)
            self.move(self.platform_goal(T_wb, T_att), f"global attitude move {it + 1}")
            # phase 2: position, attitude held
            self.move(self.platform_goal(T_wb, T_standoff), f"global position move {it + 1}")
            self.settle()
            T_est, info = self.igps_pose()
        self.add_stage("stand-off", self.quality(inv_T(T_standoff) @ T_est), reference=T_standoff)
        # insertion along the forks' axis, from the base as measured at the stand-off
        T_wb = self.base_estimate(T_est)
        self.move(self.platform_goal(T_wb, T_target_aim), "insertion into the forks")
        self.settle()
        T_est, info = self.igps_pose()
        self.add_stage("global", self.quality(inv_T(self.T_world_target) @ T_est), forks=self.true_forks())

    def plungers_retract(self, retracted: bool) -> None:
        self.ins.plungers.retract(retracted)

    def local_measure(self) -> dict:
        """Plungers and cameras → per-fork α, γ, hole centres (world) → the correction."""
        s = self.s
        # the probes are read at 1 kHz; PLUNGER_READS consecutive readings are averaged
        samples = []
        for i in range(PLUNGER_READS):
            if i:
                self.cell.step()
            readings = self.ins.plungers.measure()
            bad = [r for r in readings if not r.valid]
            if bad:
                raise StopRun(f"plunger {bad[0].instrument}: {bad[0].fault}")
            samples.append([r.measured[0] for r in readings])
        travel = np.mean(samples, axis=0).reshape(3, 4)
        gap = (s.part.lug_thickness_mm + s.forks.clearance_mm) * 1e-3
        y_out = gap / 2.0 + s.forks.ear_thickness_mm * 1e-3
        rr_ = s.forks.plunger_radius_mm * 1e-3
        ang = np.pi / 4.0 + np.arange(4) * np.pi / 2.0
        mounts = np.column_stack([rr_ * np.cos(ang), np.full(4, -y_out), rr_ * np.sin(ang)])
        t_half = s.part.lug_thickness_mm * 1e-3 / 2.0
        forks = []
        design_world = transform_points(self.T_world_target, self.features.lug_holes)
        measured_world = []
        for k in range(3):
            contacts = self.ins.plungers.contact_points(mounts, travel[k])
            face = plane_angles.face_angles(contacts, nominal_offset=-t_half)
            cam = self.ins.cameras[f"fixture/fork{k + 1}_measure"]
            frame = cam.capture()
            depth = s.forks.camera_distance_mm * 1e-3 - t_half
            r_px = frame.K[0, 0] * s.part.hole_diameter_mm * 1e-3 / 2.0 / depth
            try:
                fit = find_circle(frame.image, radius_px=r_px, method="paper",
                                  radius_tolerance=s.dock.hole_radius_tolerance)
            except SolverError as exc:
                if self.rec is not None:
                    self.rec.image(f"cameras/fork{k + 1}", frame.image)
                raise StopRun(f"measurement camera of fork {k + 1}: {exc}") from None
            # the lug's near face, as the plungers see it: through (0, offset + t/2, 0), normal n2
            fork_origin = design_world[k]
            n2_world = self.R_wf @ face.normal
            plane_pt = fork_origin + self.R_wf @ np.array([0.0, face.offset + t_half, 0.0])
            near = monocular.back_project_plane(frame.K, fit.centre[None], frame.T_world_cam_calibrated,
                                                plane_pt, n2_world)[0]
            centre = near - t_half * n2_world                 # mid-plane hole centre
            measured_world.append(centre)
            delta = self.R_wf.T @ (centre - fork_origin)
            forks.append({"fork": k + 1, "alpha_deg": float(np.degrees(face.alpha)),
                          "gamma_deg": float(np.degrees(face.gamma)), "da_mm": delta[0] * 1e3,
                          "db_mm": delta[1] * 1e3, "dc_mm": delta[2] * 1e3,
                          "circle_px": [float(fit.centre[0]), float(fit.centre[1]), fit.radius],
                          "circle_rms_px": fit.rms})
            if self.rec is not None:
                self.rec.at(self.cell.data.time)
                self.rec.image(f"cameras/fork{k + 1}", frame.image, circle=(fit.centre, fit.radius))
                for j in range(4):
                    self.rec.scalar(f"plungers/fork{k + 1}_plunger{j + 1}", self.cell.data.time,
                                    travel[k, j] * 1e3)
        alpha = plane_angles.fuse(np.radians([f["alpha_deg"] for f in forks]), s.dock.angle_weights)
        gamma = plane_angles.fuse(np.radians([f["gamma_deg"] for f in forks]), s.dock.angle_weights)
        beta = None
        if s.dock.pitch_source == "igps":
            T_est, _ = self.igps_pose(sweeps=s.dock.local_igps_sweeps)
            R_err = self.R_wf.T @ T_est[:3, :3]            # part vs target, in fork axes
            beta = float(np.arctan2(R_err[0, 2], R_err[2, 2]))  # rotation about y
        to_F = self.R_wf.T
        corr = compensation.correction(alpha, gamma, np.array(measured_world) @ to_F.T,
                                       design_world @ to_F.T, np.asarray(s.dock.position_weights),
                                       solve_beta=s.dock.pitch_source == "centres", beta=beta)
        T_F = make_T(self.R_wf)
        T_corr_world = T_F @ corr.T @ inv_T(T_F)
        # what the local sensors say the part's pose is: the correction undone from the target
        T_target_part_est = inv_T(self.T_world_target) @ inv_T(T_corr_world) @ self.T_world_target
        # how far the correction moves each lug hole: what compensation can still do
        moved = transform_points(T_corr_world, np.array(measured_world)) - np.array(measured_world)
        return {"forks": forks, "alpha": alpha, "gamma": gamma, "T_corr_world": T_corr_world,
                "correction_mm": float(np.max(np.linalg.norm(moved, axis=1)) * 1e3),
                "estimated": self.quality(T_target_part_est, alpha, gamma), "beta": corr.beta}

    def local_stage(self) -> tuple[str, str | None]:
        s = self.s
        self.plungers_retract(False)
        self.settle(0.5)
        T_wb = None
        before = None
        for it in range(s.dock.max_iterations + 1):
            meas = self.local_measure()
            true_forks = self.true_forks()
            table = [{"fork": e["fork"], "estimated": e, "true": t} for e, t in zip(meas["forks"], true_forks)]
            if before is None:
                before = table
                self.forks_before = table
            self.forks_after = table
            self.add_stage(f"local {it}" if it else "local start", meas["estimated"], forks=table)
            # converged when the compensation left to do is inside tolerance: the angles and
            # the largest move of a lug hole (per-fork residuals that no rigid motion can
            # remove, e.g. from camera calibration, are reported, not chased)
            worst_angle = max(abs(np.degrees(meas["alpha"])), abs(np.degrees(meas["gamma"])))
            if worst_angle <= s.dock.tolerance_deg and meas["correction_mm"] <= s.dock.tolerance_mm:
                return DOCKED, None
            if it == s.dock.max_iterations:
                return NOT_CONVERGED, (f"local stage: {it} iterations, the correction left is still "
                                       f"{meas['correction_mm']:.4f} mm / {worst_angle:.5f}° (tolerance "
                                       f"{s.dock.tolerance_mm} mm / {s.dock.tolerance_deg}°)")
            self.iterations = it + 1
            if T_wb is None:  # the base as the global stage left it (iGPS + encoders)
                T_est, _ = self.igps_pose()
                T_wb = self.base_estimate(T_est)
            # T_bp' = T_wb⁻¹ T_corr T_wb T_bp, in B steps
            T_goal = inv_T(T_wb) @ meas["T_corr_world"] @ T_wb @ self.T_bp_cmd
            start = self.T_bp_cmd
            for b in range(1, s.dock.compensation_steps + 1):
                T_b = _interpolate(start, T_goal, b / s.dock.compensation_steps)
                self.move(T_b, f"local compensation {it + 1}, step {b}")
            self.settle()
        return NOT_CONVERGED, "unreachable"

    def close(self) -> None:
        self.ins.close()


def _interpolate(T0: np.ndarray, T1: np.ndarray, s: float) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    w = Rotation.from_matrix(T1[:3, :3] @ T0[:3, :3].T).as_rotvec()
    return make_T(Rotation.from_rotvec(s * w).as_matrix() @ T0[:3, :3], T0[:3, 3] + s * (T1[:3, 3] - T0[:3, 3]))


def run_dock(scenario, *, seed: int | None = None, out: Path | None = None, record: Path | None = None,
             spawn: bool = False, connect: str | None = None, progress=None) -> DockReport:
    """Run the docking; the report (and recording) are written even when the run stops."""
    import json

    from twin.record import Recorder

    t0 = time.perf_counter()
    seed = scenario.seed if seed is None else seed
    recorder = None
    if record is not None or spawn or connect:
        recorder = Recorder("twin_dock", seed=seed, path=record, spawn=spawn, connect=connect)
    run = DockingRun(scenario, seed=seed, recorder=recorder, progress=progress)
    walls = {}
    status, reason = STOPPED, None
    try:
        if recorder is not None:
            _record_static(run, recorder)
        t = time.perf_counter()
        run.global_stage()
        walls["global"] = time.perf_counter() - t
        t = time.perf_counter()
        status, reason = run.local_stage()
        walls["local"] = time.perf_counter() - t
    except StopRun as exc:
        status, reason = STOPPED, str(exc)
        if progress:
            progress(f"stopped: {reason}")
        run.add_stage("at stop", {})  # the truth where the run stopped
    finally:
        run.close()
        if recorder is not None:
            recorder.text("events", f"{status}: {reason or ''}", "INFO" if status == DOCKED else "WARN")
            recorder.close()
    report = DockReport(scenario.path, run.cell.seed, status, reason, run.stages, run.iterations,
                        time.perf_counter() - t0, float(run.cell.data.time), walls, run.forks_before,
                        run.forks_after, run.gross_errors, str(record) if record else None)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "report.json").write_text(json.dumps(report.as_dict(), indent=1))
    return report


def _record_static(run: DockingRun, rec) -> None:
    """The cell's fixed content: the part's box (posed over time under `cell/part`), lugs,
    forks and transmitters."""
    p = run.s.part
    rec.at(0.0)
    rec.static_box("cell/part/wing", [0.0, 0.0, p.height_m - p.wing_thickness_m / 2.0],
                   [p.span_m / 2.0, p.chord_m / 2.0, p.wing_thickness_m / 2.0], (120, 150, 200))
    f = run.features
    rec.static_points("cell/part/lugs", f.lug_holes, (200, 80, 80), radius=0.015)
    rec.static_points("cell/forks", transform_points(run.T_world_target, f.lug_holes), (90, 90, 110), radius=0.02)
    rec.static_points("cell/igps/transmitters", np.array([t.T_world_true[:3, 3] for t in run.ins.igps.transmitters]),
                      (230, 90, 30), radius=0.08)
    rec.pose("cell/part", run.cell.T_world_part_true())
