"""The hexapod calibrated as the docking paper's was (§4: "forward and inverse error models",
4.5 / 3.3 / 4.7 µm and 0.0040 / 0.0030 / 0.0046° after): the machine is driven, through its
legs, to poses over its workspace; at each the laser tracker reads SMR nests on the platform
and on the base, and the legs' encoders are read; the 42 kinematic parameters are identified
from those (`solvers/hexapod_calibration`), and the controller runs on the identified
geometry. Nothing here reads the true machine: the poses are the tracker's, the lengths the
encoders'.

The nests (an assumption, not in the paper): eight on the platform's rim 30 mm under its top
face and eight on the base's rim 30 mm above it, each read where the tracker's beam reaches it
(MuJoCo's ray casts); a pose is used where at least three of each plate's are read: the base
is read at every pose too, for it stands on the AGV's wheels and tilts as the load moves. The
machine ends where it started.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.kernel.errors import SolverError, TwinError
from twin.controllers.hexapod.drive import move_to, settle
from twin.kernel.hexapod_geometry import check_workspace
from twin.solvers.hexapod_calibration import Calibration, identify
from twin.solvers.registration import fit_transform
from twin.kernel.transforms import T_from_pose_vector, inv_T, transform_points

#: SMR radius: a 1.5" ball, as the inspection's (scenarios/aileron_inspection.toml) [m].
SMR_RADIUS = 0.01905
NESTS = 8
#: The nests' rim radii as a share of the anchor circles', and their height off the plates [m].
PLATFORM_NESTS = (1.1, -0.03)
BASE_NESTS = (1.13, 0.03)
#: Readings averaged per nest (the tracker's own averaging is in each).
READS = 3


@dataclasses.dataclass(frozen=True)
class CalibrationRun:
    calibration: Calibration
    poses_measured: int
    poses_skipped: int
    base_nests_read: int


def nests(radius: float, height: float) -> np.ndarray:
    """(NESTS, 3) design positions on a circle of `radius` at `height`, in the plate's frame."""
    t = np.arange(NESTS) * 2.0 * np.pi / NESTS + np.pi / NESTS
    return np.c_[radius * np.cos(t), radius * np.sin(t), np.full(NESTS, height)]


def _read(tracker, design: np.ndarray, T_world_plate: np.ndarray, name: str) -> tuple[np.ndarray, np.ndarray]:
    """The nests of one plate the tracker reads: (their design positions, their measured world
    positions averaged over READS readings). The nests sit on the plate as built: where the
    world puts them is the plate's true pose, which only the tracker's readings report."""
    where = transform_points(T_world_plate, design)
    seen, measured = [], []
    for i, p in enumerate(where):
        rs = [tracker.measure_point(p, SMR_RADIUS, f"{name}_nest{i + 1}") for _ in range(READS)]
        if all(r.valid for r in rs):
            seen.append(i)
            measured.append(np.mean([tracker.to_world(r.measured) for r in rs], axis=0))
    return design[seen], np.array(measured).reshape(-1, 3)


#: The calibration poses' reach about the start, per axis [m, rad]: in the docking cell the part
#: on the platform meets the fixture beyond about this.
REACH = (0.05, np.radians(2.0))


def calibrate(cell, controller, tracker, legs, rng: np.random.Generator, poses: int, *, start: np.ndarray,
              reach: tuple[float, float] = REACH, log=None) -> CalibrationRun:
    """With the machine holding `start` (base frame), settled: drive `poses` random poses within
    ±reach (m, rad per axis) of it on the controller's (nominal) geometry, read them, identify
    the machine, and drive back to `start`. The controller keeps its geometry (the caller gives
    it the identified one)."""
    given = controller.geometry
    T_home = np.asarray(start, float)
    r_b = float(np.linalg.norm(given.base_anchors[:, :2], axis=1).mean())
    r_p = float(np.linalg.norm(given.platform_anchors[:, :2], axis=1).mean())
    base_design = nests(BASE_NESTS[0] * r_b, BASE_NESTS[1])
    plat_design = nests(PLATFORM_NESTS[0] * r_p, PLATFORM_NESTS[1])
    d_base, _ = _read(tracker, base_design, cell.T_world_base_true(), "base")
    if len(d_base) < 3:
        raise TwinError(f"hexapod calibration: the tracker reads {len(d_base)} of the base's {NESTS} nests; "
                        "3 are needed to register the base (move tracker.position_m)")
    T_meas, q, skipped, T_prev, drawn = [], [], 0, T_home, 0
    while len(T_meas) + skipped < poses:
        drawn += 1
        if drawn > 100 * poses:
            raise TwinError(f"hexapod calibration: {drawn - 1} poses drawn within ±{reach[0] * 1e3:g} mm / "
                            f"±{np.degrees(reach[1]):g}° and too few inside the machine's workspace")
        T_cmd = T_home @ T_from_pose_vector(np.r_[rng.uniform(-reach[0], reach[0], 3),
                                                  rng.uniform(-reach[1], reach[1], 3)])
        try:
            check_workspace(given, T_cmd, "calibration pose")
        except TwinError:
            continue   # drawn outside the machine's reach: draw again (the drawing says so)
        move_to(cell, controller, T_prev, T_cmd, limits=cell.scenario.hexapod, log=log)
        settle(cell, cell.scenario.sim.settle_s, log=log)
        T_prev = T_cmd
        # the base is read again at every pose: it stands on the AGV's wheels, which give as the
        # platform's load moves (a tilt of some 1e-5 rad per 50 mm, tens of µm at the platform)
        d_b, m_b = _read(tracker, base_design, cell.T_world_base_true(), "base")
        d_p, m_p = _read(tracker, plat_design, cell.T_world_platform_true(), "platform")
        if len(d_p) < 3 or len(d_b) < 3:
            skipped += 1
            continue
        T_meas.append(inv_T(fit_transform(d_b, m_b).T) @ fit_transform(d_p, m_p).T)
        q.append(legs.values())
    move_to(cell, controller, T_prev, T_home, limits=cell.scenario.hexapod, log=log)   # back to the start, on the geometry it moved with
    settle(cell, cell.scenario.sim.settle_s, log=log)
    try:
        cal = identify(given, np.array(T_meas), np.array(q))
    except SolverError as exc:
        raise TwinError(f"hexapod calibration: {exc} ({skipped} poses had fewer than 3 nests in view)") from None
    return CalibrationRun(cal, len(T_meas), skipped, len(d_base))


#: ... and before a docking, about its start pose, 150 mm short of the forks: at REACH one trial
#: in eight touched a fork with a lug while calibrating.
DOCKING_REACH = (0.025, np.radians(1.0))


def before_docking(run) -> None:
    """The machine calibrated before it docks, as the paper's was (§4): poses about the start,
    read by the laser tracker, the 42 parameters identified, the controller on the result."""
    hx = run.cell.scenario.hexapod
    run.settle(run.cell.scenario.sim.settle_s)
    run.calibration = calibrate(run.cell, run.ctl, run.ins.tracker, run.ins.leg_encoders,
                                run.cell.streams.hexapod_calibration, hx.calibration_poses, start=run.T_bp_cmd,
                                reach=DOCKING_REACH, log=run.log)
    run.ctl.use(run.calibration.calibration.geometry)
    run.ctl.hold(run.T_bp_cmd)
    c = run.calibration.calibration
    run.notes.append(f"the hexapod calibrated before docking on {run.calibration.poses_measured} poses read by the "
                     f"laser tracker: leg residual RMS {c.residual_rms * 1e3:.4f} mm, {int(c.separated.sum())} of 42 "
                     f"parameters separated, {len(c.unseparated)} directions kept at the drawing's values")
