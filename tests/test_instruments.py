"""Virtual instruments against the simulation's truth: noise models, limits, faults, geometry."""

import mujoco
import numpy as np
import pytest

from twin.cell import build_cell
from twin.cell.mjcf import models_dir
from twin.controllers.hexapod.controller import LegController
from twin.controllers.hexapod.drive import DriveLog, move_to, settle
from twin.instruments.cameras import Camera
from twin.instruments.encoders import Encoders
from twin.instruments.reading import ReadingLog
from twin.jobs.dock.instruments import docking_instruments
from twin.instruments.tracker import LaserTracker
from twin.solvers import rays
from twin.solvers.circle import find_circle
from twin.solvers.monocular import project
from twin.kernel.transforms import ARCSEC, inv_T, make_T, transform_points


def _within_model(err, sigma, what):
    """std within 5 % of the model, mean within 3 standard errors of zero."""
    err = np.asarray(err, float)
    print(f"{what}: n = {len(err)}, std/model = {err.std() / sigma:.4f}, "
          f"mean/SE = {err.mean() / (sigma / np.sqrt(len(err))):+.2f}")
    assert len(err) >= 2000, what
    assert abs(err.std() / sigma - 1) < 0.05, f"{what}: std {err.std():.4g} vs model {sigma:.4g}"
    assert abs(err.mean()) < 3 * sigma / np.sqrt(len(err)), f"{what}: mean {err.mean():.4g}"


def _custom_cell(scenario, edit, seed=7):
    """The docking cell with test-only additions (markers, obstacles, targets) made by `edit(spec)`."""
    return build_cell(scenario, seed=seed, edit=edit)


def _base_pose(cell, T_world_part):
    L = cell.layout
    return inv_T(L.T_world_base_true) @ T_world_part @ inv_T(L.T_platform_part)


@pytest.fixture(scope="module")
def docked(ideal_scenario):
    """The cell with the lugs driven into their forks by the legs (true geometry: the test
    harness knows where the forks are), plungers released onto the lug faces."""
    cell = build_cell(ideal_scenario)
    ins = docking_instruments(cell)
    L = cell.layout
    ctl = LegController(cell.model, cell.data, L.hexapod_true)
    log = DriveLog()
    ctl.hold(L.T_base_platform_initial)
    ins.plungers.retract(True)
    T1 = _base_pose(cell, L.T_world_part_standoff)
    move_to(cell, ctl, L.T_base_platform_initial, T1, limits=cell.scenario.hexapod, log=log)
    T2 = _base_pose(cell, L.T_world_part_target)
    move_to(cell, ctl, T1, T2, limits=cell.scenario.hexapod, log=log)
    ins.plungers.retract(False)
    settle(cell, 1.0, log=log)
    yield cell, ins, ctl, T2
    ins.close()


# --- iGPS -----------------------------------------------------------------------------

def test_igps_angle_noise_matches_model(ideal_scenario):
    cell = build_cell(ideal_scenario, seed=11)
    ins = docking_instruments(cell)
    readings = [r for _ in range(70) for r in ins.igps.measure() if r.valid]
    err = np.array([r.measured - r.true for r in readings])
    sigma = ideal_scenario.igps.angle_noise_arcsec * ARCSEC
    _within_model(err[:, 0], sigma, "azimuth")
    _within_model(err[:, 1], sigma, "elevation")


def test_igps_point_error_is_about_0_12_mm(ideal_scenario):
    """P_A3 seen by all 6 transmitters: 3-D RMS error of the ray intersection (true poses).
    (P_A1 and P_A2 are hidden from transmitter 1 by the fixture's frame wall at stand-off.)"""
    cell = build_cell(ideal_scenario, seed=12)
    ins = docking_instruments(cell)
    tx = {t.name: t.T_world_true for t in ins.igps.transmitters}
    truth = cell.data.site_xpos[cell.model.site("part/P_A3").id]
    errs = []
    for _ in range(2000):
        rs = [r for r in ins.igps.measure(["P_A3"]) if r.valid]
        assert len(rs) == 6
        M = np.array([tx[r.instrument][:3, 3] for r in rs])
        u = np.array([tx[r.instrument][:3, :3] @ rays.ray_direction(*r.measured) for r in rs])
        errs.append(rays.intersect_rays(M, u).point - truth)
    rms = np.sqrt(np.mean(np.sum(np.array(errs) ** 2, axis=1)))
    print(f"iGPS P_A3 point error (6 transmitters): {rms * 1e3:.4f} mm 3-D RMS")
    assert 0.10e-3 < rms < 0.14e-3, f"iGPS point error {rms * 1e3:.4f} mm"


def test_igps_calibrated_poses_differ_by_the_configured_error(ideal_scenario):
    cell = build_cell(ideal_scenario, seed=13)
    ins = docking_instruments(cell)
    dp = [t.T_world_calibrated[:3, 3] - t.T_world_true[:3, 3] for t in ins.igps.transmitters]
    assert 0 < np.abs(dp).max() < 6 * ideal_scenario.igps.calibration_position_error_mm * 1e-3


def test_occluded_receiver_and_smr_are_not_seen(ideal_scenario):
    """A block between transmitter 3 and P_A3, and between the tracker and one of two SMRs."""
    probe = build_cell(ideal_scenario, seed=7)
    baseline = {(r.instrument, r.target) for r in docking_instruments(probe).igps.measure() if not r.valid}
    M1 = probe.data.xpos[probe.model.body("igps3/transmitter").id].copy()
    PA1 = probe.data.site_xpos[probe.model.site("part/P_A3").id].copy()
    head = probe.data.site_xpos[probe.model.site("tracker_head").id].copy()
    smr_clear, smr_blocked = head + [-3.0, 1.0, 0.2], head + [-3.0, -1.0, 0.2]

    def edit(spec):
        wall = spec.worldbody.add_body(name="wall", pos=M1 + 0.5 * (PA1 - M1))
        wall.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.05, 0.05, 0.05], contype=0, conaffinity=0)
        spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.05, 0.05, 0.05],
                                pos=head + 0.5 * (smr_blocked - head), contype=0, conaffinity=0)
        for name, p in (("smr_clear", smr_clear), ("smr_blocked", smr_blocked)):
            b = spec.worldbody.add_body(name=name, pos=p)
            b.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.01905, 0, 0], contype=0, conaffinity=0)

    cell = _custom_cell(ideal_scenario, edit)
    ins = docking_instruments(cell)
    readings = ins.igps.measure()
    blocked = [r for r in readings if not r.valid]
    assert {(r.instrument, r.target) for r in blocked} == baseline | {("igps3", "P_A3")}
    new = next(r for r in blocked if (r.instrument, r.target) == ("igps3", "P_A3"))
    assert new.fault == "not in line of sight" and np.isnan(new.measured).all()
    tr = ins.tracker
    ok = tr.measure(cell.model.body("smr_clear").id, 0.01905)
    bad = tr.measure(cell.model.body("smr_blocked").id, 0.01905)
    assert ok.valid and np.linalg.norm(tr.to_world(ok.measured) - smr_clear) < 1e-3
    assert not bad.valid and "line of sight" in bad.fault and np.isnan(bad.measured).all()


# --- laser tracker --------------------------------------------------------------------

def test_tracker_noise_matches_mpe_model(ideal_scenario):
    def edit(spec):
        b = spec.worldbody.add_body(name="smr", pos=[0.0, 1.0, 1.2])
        b.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.01905, 0, 0], contype=0, conaffinity=0)

    cell = _custom_cell(ideal_scenario, edit, seed=14)
    tr = LaserTracker(cell.model, cell.data, ideal_scenario.tracker, cell.streams.tracker)
    smr = cell.model.body("smr").id
    rs = [tr.measure(smr, 0.01905) for _ in range(2500)]
    assert all(r.valid for r in rs)
    err = np.array([r.measured - r.true for r in rs])
    rho, _, phi = rs[0].true
    c = ideal_scenario.tracker
    s_r = (c.radial_mpe_um + c.radial_mpe_um_per_m * rho) * 1e-6 / c.mpe_coverage_k
    s_t = (c.transverse_mpe_um + c.transverse_mpe_um_per_m * rho) * 1e-6 / c.mpe_coverage_k
    _within_model(err[:, 0], s_r, "radial")
    _within_model(err[:, 1] * rho * np.cos(phi), s_t, "transverse (azimuth)")
    _within_model(err[:, 2] * rho, s_t, "transverse (elevation)")


def test_tracker_refuses_a_moving_smr_and_gantry_encoders_quantise(ideal_scenario):
    """The gantry carries the SMR (agv_gantry model, physics): moving → no reading; still → a
    reading. Gantry axis encoders over the motion: quantisation error uniform, q/√12."""
    spec = mujoco.MjSpec.from_file(str(models_dir() / "agv_gantry" / "scene.xml"))
    t = spec.worldbody.add_body(name="tracker", pos=[0.0, -3.5, 1.2])
    t.add_site(name="tracker_head")
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    tr = LaserTracker(model, data, ideal_scenario.tracker, np.random.default_rng(3))
    q = 1e-6
    enc = Encoders(model, data, ["gantry_x_encoder", "gantry_y_encoder", "gantry_z_encoder"], q)
    smr = model.body("smr").id
    ax = [model.actuator(f"gantry_{a}").id for a in "xyz"]
    # slide set-points ramp, the axes follow in physics; each axis advances a whole number of
    # encoder counts plus a golden-ratio fraction per step, so the positions it is read at
    # fall evenly over a count (what the uniform quantisation model assumes)
    rate = np.array([100.618, 80.382, -50.236]) * 1e-6 / model.opt.timestep
    moving, errors = [], []
    for i in range(3000):
        data.ctrl[ax] = [0.1003, 0.1007, -0.0501] + rate * data.time
        mujoco.mj_step(model, data)
        if i % 100 == 50:
            moving.append(tr.measure(smr, 0.01905))
        if i >= 300:  # once the axes have left their (exactly representable) start
            errors += [r.measured[0] - r.true[0] for r in enc.measure()]
    assert moving and all((not r.valid) and "moving" in r.fault for r in moving)
    for _ in range(3000):  # hold the last set-points: the SMR comes to rest
        mujoco.mj_step(model, data)
    still = tr.measure(smr, 0.01905)
    assert still.valid, still.fault
    _within_model(errors, q / np.sqrt(12), "gantry encoder quantisation")


# --- plungers -------------------------------------------------------------------------

def test_plungers_touch_and_noise_matches_model(docked, ideal_scenario):
    cell, ins, _, _ = docked
    readings = [r for _ in range(200) for r in ins.plungers.measure()]
    assert all(r.valid for r in readings), {r.fault for r in readings}
    err = np.array([r.measured[0] - r.true[0] for r in readings])
    c = ideal_scenario.plungers
    sigma = np.hypot(c.noise_um, c.resolution_um / np.sqrt(12)) * 1e-6
    _within_model(err, sigma, "plunger reading")
    # the tip sits where the design says the docked lug face is (sink < 1 µm)
    from twin.cell.compose import plunger_geometry

    travel = np.array([r.true[0] for r in readings[:12]])
    assert np.abs(travel - plunger_geometry(ideal_scenario.forks, ideal_scenario.plungers)["q_contact"]).max() < 1e-6


def test_plunger_readings_follow_a_known_lug_motion_then_fault_out_of_stroke(docked):
    cell, ins, ctl, T_docked = docked
    T_now = [T_docked]
    try:
        _plunger_motion(cell, ins, ctl, T_docked, T_now)
    finally:  # leave the cell docked for the tests after this one (tips out of the lug's way)
        ins.plungers.retract(True)
        settle(cell, 0.2, log=DriveLog())
        move_to(cell, ctl, T_now[0], T_docked, limits=cell.scenario.hexapod, log=DriveLog())
        ins.plungers.retract(False)
        settle(cell, 1.0, log=DriveLog())


def _plunger_motion(cell, ins, ctl, T_docked, T_now):
    L = cell.layout
    before = np.mean([[r.measured[0] for r in ins.plungers.measure()] for _ in range(50)], axis=0)
    T_part0 = cell.T_world_part_true()
    # move the part +40 µm along the hole axis (towards the far-ear plungers' tips moving out)
    shift = make_T(p=[0.0, 40e-6, 0.0])
    T_new = _base_pose(cell, shift @ L.T_world_part_target)
    move_to(cell, ctl, T_docked, T_new, limits=cell.scenario.hexapod, log=DriveLog())
    T_now[0] = T_new
    settle(cell, 1.0, log=DriveLog())
    after = np.mean([[r.measured[0] for r in ins.plungers.measure()] for _ in range(50)], axis=0)
    moved = (cell.T_world_part_true()[:3, 3] - T_part0[:3, 3])[1]  # the true motion along y
    assert abs(moved - 40e-6) < 1e-6
    tol = 4 * 1e-6 / np.sqrt(50) + 0.2e-6  # reading noise of the means + tip sink variation
    print(f"plunger Δreading − Δtrue: max {np.abs((after - before) - moved).max() * 1e6:.3f} µm "
          f"(tolerance {tol * 1e6:.2f} µm) for a {moved * 1e6:.3f} µm move")
    assert np.abs((after - before) - moved).max() < tol
    # back out of the fork until the lug clears all four tips (they sit 32 mm from the hole,
    # the lug reaches 40 mm beyond it): the tips extend to the end of their stroke
    T_out = _base_pose(cell, make_T(p=[0.12, 0.0, 0.0]) @ L.T_world_part_target)
    move_to(cell, ctl, T_new, T_out, limits=cell.scenario.hexapod, log=DriveLog())
    T_now[0] = T_out
    settle(cell, 0.5, log=DriveLog())
    out = ins.plungers.measure()
    assert all((not r.valid) and "out of stroke" in r.fault and np.isnan(r.measured).all() for r in out)


# --- leg encoders ---------------------------------------------------------------------

def test_leg_encoders_quantise_to_their_resolution(ideal_scenario):
    cell = build_cell(ideal_scenario, seed=15)
    ins = docking_instruments(cell)
    L = cell.layout
    ctl = LegController(cell.model, cell.data, L.hexapod_true)
    T0 = L.T_base_platform_initial
    T1 = T0 @ make_T(p=[0.0, 0.0, 0.02])
    from twin.controllers.hexapod.motion import quintic_path

    hx = ideal_scenario.hexapod
    path = quintic_path(L.hexapod_true, T0, T1, max_velocity=hx.max_velocity_mm_s * 1e-3,
                        max_acceleration=hx.max_acceleration_mm_s2 * 1e-3, max_jerk=hx.max_jerk_mm_s3 * 1e-3)
    dt = cell.model.opt.timestep
    n = int(np.ceil(path.duration / dt))
    qs, qds = ctl.plan(*path.sample(np.arange(1, n + 1) * dt))
    errors = []
    for i in range(n):
        ctl.write(qs[i], qds[i])
        cell.step()
        if i % 5 == 0:
            errors += [r.measured[0] - r.true[0] for r in ins.leg_encoders.measure()]
    q = hx.encoder_resolution_um * 1e-6
    _within_model(errors, q / np.sqrt(12), "leg encoder quantisation")


# --- cameras --------------------------------------------------------------------------

@pytest.mark.parametrize("downscale", [1.0, 0.25])
def test_camera_projection_matches_rendered_markers(ideal_scenario, downscale):
    """Thin red discs facing the measurement camera at known 3-D points: the centroid of each
    rendered disc against its projection through K and the true pose, ≤ 0.1 px."""
    import cv2

    probe = build_cell(ideal_scenario, seed=7)
    cid = probe.model.camera("fixture/fork1_measure").id
    mujoco.mj_camlight(probe.model, probe.data)
    cpos = probe.data.cam_xpos[cid].copy()
    Z = 0.07
    pts = [cpos + np.array([dx * Z, -Z, dz * Z]) for dx in (-0.3, -0.1, 0.0, 0.15, 0.3)
           for dz in (-0.2, 0.0, 0.2)]

    def edit(spec):
        # flat, unlit-looking discs: emission without specular highlight (which would skew
        # an intensity-weighted centroid)
        spec.add_material(name="marker", rgba=[1, 0, 0, 1], emission=1.0, specular=0.0,
                          shininess=0.0, reflectance=0.0)
        for i, p in enumerate(pts):
            g = spec.worldbody.add_geom(name=f"marker{i}", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                                        size=[0.001, 5e-8, 0], pos=p, material="marker",
                                        contype=0, conaffinity=0)
            g.quat = [np.cos(np.pi / 4), np.sin(np.pi / 4), 0, 0]  # disc axis along the view

    cell = _custom_cell(ideal_scenario, edit)
    cam = Camera(cell.model, cell.data, "fixture/fork1_measure", downscale=downscale, pixel_noise=0.0,
                 rng=np.random.default_rng(0), position_sigma=0.0, angle_sigma=0.0)
    frame = cam.capture()
    cam.close()
    assert frame.image.shape == (round(1940 * downscale), round(2588 * downscale), 3)
    red = np.clip(frame.image[..., 0].astype(float) - frame.image[..., 1], 0, None)
    uv = project(frame.K, transform_points(inv_T(frame.T_world_cam_true), np.array(pts)))
    n, labels = cv2.connectedComponents((red > 30).astype(np.uint8))
    assert n - 1 == len(pts)
    worst = 0.0
    for k in range(1, n):
        ys, xs = np.nonzero(labels == k)
        w = red[ys, xs]
        c = np.array([xs @ w, ys @ w]) / w.sum()
        worst = max(worst, np.linalg.norm(uv - c, axis=1).min())
    print(f"camera markers at downscale {downscale}: worst {worst:.4f} px")
    assert worst <= 0.1, f"worst marker {worst:.4f} px"


def test_camera_pixel_noise_and_the_lug_hole_is_a_rendered_edge(docked, ideal_scenario):
    cell, ins, _, _ = docked
    src = ins.cameras["fixture/fork1_measure"]
    assert src.mono  # the AVT F503B is a monochrome camera
    cam = Camera(cell.model, cell.data, src.name, downscale=0.25, pixel_noise=ideal_scenario.camera.pixel_noise,
                 rng=np.random.default_rng(9), position_sigma=0.0, angle_sigma=0.0, mono=src.mono)
    frame = cam.capture(keep_clean=True)
    cam.close()
    clean = frame.clean.astype(float)
    ok = (clean > 10) & (clean < 245)
    err = (frame.image.astype(float) - clean)[ok]
    sigma = np.sqrt(ideal_scenario.camera.pixel_noise ** 2 + 1 / 12)  # noise + 8-bit rounding
    _within_model(err, sigma, "pixel noise")
    # the lug's near face is 140 mm from the camera: its Ø30 mm hole is ~97 px in radius here
    fx = frame.K[0, 0]
    r_expected = fx * 15e-3 / (ideal_scenario.forks.camera_distance_mm * 1e-3 - 0.010)
    fit = find_circle(frame.image, radius_px=r_expected, radius_tolerance=0.04)
    # the lug hole (docked, coaxial) projects to the principal point
    T_cam_hole = inv_T(frame.T_world_cam_true) @ cell.T_world_part_true()
    hole = transform_points(T_cam_hole, cell.layout.features.lug_holes[:1] + [0, 0.01, 0])
    assert np.linalg.norm(fit.centre - project(frame.K, hole)[0]) < 0.5
    print(f"lug hole in the render: centre off its projection by "
          f"{np.linalg.norm(fit.centre - project(frame.K, hole)[0]):.3f} px, radius {fit.radius:.2f} "
          f"vs {r_expected:.2f} px")
    assert abs(fit.radius - r_expected) < 0.5


def test_an_aoi_is_the_crop_of_the_whole_sensor(docked, ideal_scenario):
    """A camera reading out a centred AOI (the as-built default's 1024 × 1024) renders only
    that window, through the lens, yet gives the whole sensor's pixels: the noise-free images
    agree within one grey level (the rasteriser's rounding), its K is the sensor's with the
    principal point moved into the window, and the lug hole is found at the same place on
    the sensor as accurately. A few pixels on triangle edges that fall exactly on a pixel centre may be
    rasterised the other way (≤ 20 of a million here). A window one pixel off, or a K not
    moved, fails."""
    cell, ins, _, _ = docked
    name = "fixture/fork1_measure"
    dist = (-0.02, 0.0, 1e-4, 1e-4)
    kw = dict(downscale=1.0, pixel_noise=0.0, rng=np.random.default_rng(3), position_sigma=0.0, angle_sigma=0.0,
              mono=True, distortion=dist)
    whole = Camera(cell.model, cell.data, name, **kw)
    window = Camera(cell.model, cell.data, name, aoi=(1024, 1024), **kw)
    f_whole, f_aoi = whole.capture(), window.capture()
    whole.close()
    window.close()
    x0, y0 = f_aoi.origin_px
    assert f_aoi.image.shape == (1024, 1024) and (x0, y0) == ((2588 - 1024) // 2, (1940 - 1024) // 2)
    crop = f_whole.image[y0:y0 + 1024, x0:x0 + 1024].astype(int)
    diff = np.abs(f_aoi.image.astype(int) - crop)
    print(f"AOI vs crop: mean {diff.mean():.5f} grey levels; {np.count_nonzero(diff)} pixels differ, "
          f"{np.count_nonzero(diff > 1)} by more than 1, of {diff.size}")
    assert np.count_nonzero(diff > 1) < 1e-4 * diff.size and diff.mean() < 0.01
    off = np.abs(f_whole.image[y0 + 1:y0 + 1025, x0:x0 + 1024].astype(int) - f_aoi.image)
    assert off.mean() > 0.3  # one row off is seen
    assert np.allclose(f_aoi.K[:2, 2], f_whole.K[:2, 2] - [x0, y0]) and np.allclose(f_aoi.K[0, 0], f_whole.K[0, 0])
    r_px = f_whole.K[0, 0] * 15e-3 / (ideal_scenario.forks.camera_distance_mm * 1e-3 - 0.010)
    fits = [find_circle(f.image, radius_px=r_px, radius_tolerance=0.04) for f in (f_whole, f_aoi)]
    shift = np.linalg.norm(fits[1].centre + [x0, y0] - fits[0].centre)
    T_cam_hole = inv_T(f_whole.T_world_cam_true) @ cell.T_world_part_true()
    hole = project(f_whole.K, transform_points(T_cam_hole, cell.layout.features.lug_holes[:1] + [0, 0.01, 0]))[0]
    errs = [np.linalg.norm(fits[0].centre - hole), np.linalg.norm(fits[1].centre + [x0, y0] - hole)]
    print(f"hole centre on the sensor: AOI − whole = {shift:.4f} px; off the pinhole projection "
          f"{errs[0]:.4f} (whole), {errs[1]:.4f} px (AOI)")
    # the fit differs only in which contour arcs its RANSAC saw (0.05 px): both are on the hole
    assert shift < 0.1 and max(errs) < 0.1
    assert f_aoi.on_sensor().shape == f_whole.image.shape


def test_readings_are_bit_identical_under_a_seed(ideal_scenario):
    def run(seed):
        cell = build_cell(ideal_scenario, seed=seed)
        ins = docking_instruments(cell)
        log = ReadingLog(cell.seed)
        log.extend(ins.igps.measure())
        log.extend(ins.plungers.measure())
        log.extend(ins.leg_encoders.measure())
        cams = {k: c.T_world_cam_calibrated for k, c in ins.cameras.items()}
        return log, cams

    a, ca = run(5)
    b, cb = run(5)
    c, _ = run(6)
    assert a.as_dict() == b.as_dict() and a.as_dict()["seed"] == 5
    assert all(np.array_equal(ca[k], cb[k]) for k in ca)
    assert a.as_dict()["readings"] != c.as_dict()["readings"]


def test_measure_command_writes_readings_and_frames(tmp_path):
    import json

    from conftest import DEFAULT
    from twin.front.cli import main

    assert main(["measure", str(DEFAULT), "--out", str(tmp_path), "--seed", "21"]) == 0
    report = json.loads((tmp_path / "readings.json").read_text())
    assert report["seed"] == 21
    assert len(list(tmp_path.glob("*.png"))) == 6
    # at the start pose the plungers are free: every one is a fault, none a number
    plungers = [r for r in report["readings"] if "plunger" in r["instrument"]]
    assert len(plungers) == 12 and not any(r["valid"] for r in plungers)
    assert all(r["measured"] == [None] for r in plungers)
    errors = [e["error_mm"] for e in report["receivers"] if e["name"].startswith("P_A")]
    assert len(errors) == 6 and max(errors) < 0.6  # 0.12 mm RMS noise + calibration error
    # the fixed side's receivers are measured too (the two low on the wall by 2 transmitters)
    fixed = {e["name"]: e for e in report["receivers"] if e["name"].startswith("P_F")}
    assert sorted(fixed) == ["P_F1", "P_F2", "P_F3", "P_F4"]
    assert all(e["transmitters"] >= 2 and e["error_mm"] < 1.0 for e in fixed.values())
