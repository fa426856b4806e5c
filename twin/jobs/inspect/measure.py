"""Measuring at a station (gantry paper §3.3–3.4): the gantry frame from reference points
(Bursa–Wolf, eq. 5–12), then each point — fast to the stand-off point u0 above the target,
closed on the tracker until within `loop_tolerance_um`, a slow work feed along the normal
until the SMR touches the true surface (detected from the contact, physically), the
tracker reading once the SMR is still, a fast retreat."""

from __future__ import annotations

import numpy as np

from twin.kernel.errors import SolverError
from twin.solvers import helmert
from twin.kernel.transforms import make_T

#: Fixed reference pattern of the gantry frame (fractions of the X and Y strokes); beyond
#: these, further references are drawn from a fixed-seed stream: a calibration routine.
REFERENCE_PATTERN = [(0.05, 0.05), (0.95, 0.05), (0.95, 0.95), (0.05, 0.95), (0.5, 0.5), (0.25, 0.75)]
REFERENCE_SEED = 7


def track(run, name: str, require_still=True, wait=0.5):
    """A tracker reading of the SMR centre (world) or (None, fault); waits up to `wait`
    seconds for the SMR to come to rest when a still reading is required. `name`: what the
    reading is of (its noise is that name's own)."""
    t_end = run.cell.data.time + wait
    while True:
        r = run.tracker.measure(run.cell.smr_body, run.r, name, require_still=require_still)
        if r.valid:
            p = run.tracker.to_world(r.measured)
            if run.rec is not None:
                run.rec.at(run.cell.data.time)
                run.rec.rays("cell/tracker/beam", run.tracker.T_world_head[:3, 3][None], p[None], (255, 60, 60))
            return p, None
        if "moving" not in r.fault or run.cell.data.time >= t_end:
            return None, r.fault
        run.step(10)


def register_product(run) -> tuple[np.ndarray, dict]:
    """The product's pose in the tracker frame from its tooling reference points (SPEC §5.5):
    each nest's SMR read once by the tracker, Bursa–Wolf from the points' CAD coordinates to
    the readings. The rotation and translation are the registration; the scale is reported
    (a part's scale is its own, not the registration's)."""
    c = run.cell
    design = run.tooling_design
    seen, measured, faults = [], [], []
    for i, site in enumerate(c.tooling_sites):
        r = run.tracker.measure_point(c.data.site_xpos[site], run.r, f"tooling{i + 1}")
        if not r.valid:  # the registration's own faults, apart from the points'
            faults.append(f"tooling point {i + 1}: {r.fault}")
            continue
        seen.append(i)
        measured.append(run.tracker.to_world(r.measured))
    if len(seen) < 4:
        raise SolverError(f"only {len(seen)} of {len(design)} tooling points measured; the registration needs 4")
    bw = helmert.fit_bursa_wolf(design[seen], np.array(measured))
    T = make_T(bw.R, bw.translation)
    return T, {"tooling_points_measured": len(seen), "tooling_faults": faults,
               "registration_rms_mm": bw.rms * 1e3, "registration_scale_ppm": bw.scale * 1e6}


def encoder_axes(run) -> np.ndarray:
    return np.array([r.measured[0] for r in run.encoders.measure()])


def gantry_frame(run) -> helmert.BursaWolf:
    """Bursa–Wolf from gantry axis coordinates (encoders) to world (tracker), from the SMR
    at reference positions spread over the work volume, high above the product."""
    g = run.s.gantry
    lo, hi = run.cell.axis_range[:, 0], run.cell.axis_range[:, 1]
    rng = np.random.default_rng(REFERENCE_SEED)
    refs = []
    for k in range(g.reference_points):
        fx, fy = REFERENCE_PATTERN[k] if k < len(REFERENCE_PATTERN) else rng.uniform(0.05, 0.95, 2)
        fz = 0.95 if k % 2 == 0 else 0.75
        refs.append(lo + np.array([fx, fy, fz]) * (hi - lo))
    axes, world = [], []
    for k, ref in enumerate(refs):
        run.axes.move(ref, g.fast_speed, g.fast_acceleration)
        run.step(int(run.s.sim.settle_s / run.cell.model.opt.timestep))
        p, fault = track(run, f"gantry reference {k + 1}")
        if p is None:
            run.faults.append(f"gantry frame reference skipped: {fault}")
            continue
        axes.append(encoder_axes(run))
        world.append(p)
    if len(axes) < 4:
        raise SolverError(f"only {len(axes)} gantry reference points measured; Bursa–Wolf needs 4")
    return helmert.fit_bursa_wolf(np.array(axes), np.array(world))


def measure_point(run, pt, bw: helmert.BursaWolf) -> None:
    """Measure one planned point; a fault is written into `pt`, never a made-up value."""
    g, c, axes = run.s.gantry, run.cell, run.axes
    fast, acc = g.fast_speed, g.fast_acceleration
    S = pt.target + g.stand_off * pt.normal
    gS = bw.inverse(S[None])[0]
    n_axes = bw.R.T @ pt.normal
    feed_end = bw.inverse((pt.target - g.feed_stroke * pt.normal)[None])[0]
    if not (axes.in_reach(gS) and axes.in_reach(feed_end)):
        pt.fault = "outside the gantry's reach"
        return
    # fast to the stand-off point, then the closed tracker loop
    axes.move(gS, fast, acc)
    goal = gS.copy()
    P_S = None
    for _ in range(g.loop_iterations):
        run.step(int(0.05 / c.model.opt.timestep))
        P_S, fault = track(run, f"{pt.name} stand-off")
        if P_S is None:
            pt.fault = f"tracker: {fault}"
            return
        err = S - P_S
        if np.linalg.norm(err) <= g.loop_tolerance:
            break
        goal = goal + bw.R.T @ err / (1.0 + bw.scale)
        axes.move(goal, fast, acc)
    pt.standoff_error = S - P_S
    pt.standoff_true_error = S - c.data.xpos[c.smr_body]  # truth, for the report
    # slow work feed along −n until contact
    feed = g.feed_speed * c.model.opt.timestep
    steps = int(np.ceil((g.stand_off + g.feed_stroke) / feed))
    touched = False
    for _ in range(steps):
        goal = goal - n_axes * feed
        axes.command(goal)
        run.step()
        if c.smr_touching():
            touched = True
            break
    if not touched:
        pt.fault = "no contact within the work-feed stroke"
        axes.cmd = goal
        axes.move(gS, fast, acc)
        return
    # hold where it touched, read once still
    axes.cmd = encoder_axes(run)
    axes.command(axes.cmd)
    P, fault = track(run, pt.name, wait=0.5)
    pt.true_centre = c.data.xpos[c.smr_body].copy()  # truth, for the report
    pt.time = float(c.data.time)
    if P is None:
        pt.fault = f"tracker: {fault}"
    else:
        pt.measured = P
    axes.move(gS, fast, acc)
