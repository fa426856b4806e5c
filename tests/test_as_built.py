"""The as-built docking cell (issue 12): each source, switched on alone, changes what it should
by the amount it should and nothing else; and the default scenario's errors stay as large as
its sources imply (a linearised prediction), so a test fails if a source silently stops
acting — or if the twin becomes too good."""

import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from conftest import DEFAULT
from twin.cell import build_cell
from twin.scenario import load_scenario
from twin.kernel.transforms import inv_T, pose_error

SOURCES = ("fixture_position_mm", "fixture_angle_deg", "feature_position_um", "feature_angle_deg",
           "receiver_mount_um", "plunger_mount_um", "plunger_zero_um", "plunger_tilt_deg")


#: the physical world's other sources (issue 13), off in these per-source tests: the shop
#: isothermal, the iGPS noise white, the part and the legs rigid, the plungers frictionless,
#: the AGV welded
PHYSICS_OFF = {"thermal.offset_k": 0.0, "thermal.drift_k_per_h": 0.0, "thermal.band_k": 0.0,
               "thermal.drift_band_k_per_h": 0.0, "igps.field_arcsec": 0.0,
               "part.structure": "rigid", "hexapod.leg_stiffness_n_per_um": 0.0, "plungers.hysteresis_um": 0.0,
               "agv.wheel_stiffness_n_per_um": 0.0}


def _only(**on):
    """The default scenario with every as-built source off but the ones given (and the
    physical world's sources off: `PHYSICS_OFF`)."""
    return load_scenario(DEFAULT, {f"as_built.{k}": on.get(k, 0.0) for k in SOURCES} | PHYSICS_OFF)


def _local(cell, body):
    """A body's pose in its parent's frame, from MuJoCo (as built)."""
    m, d = cell.model, cell.data
    i = m.body(body).id
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = d.xmat[i].reshape(3, 3), d.xpos[i]
    p = m.body_parentid[i]
    Tp = np.eye(4)
    Tp[:3, :3], Tp[:3, 3] = d.xmat[p].reshape(3, 3), d.xpos[p]
    return inv_T(Tp) @ T


def test_receiver_mounts_move_only_the_receivers():
    cell = build_cell(_only(receiver_mount_um=25.0), seed=4)
    ideal = build_cell(_only(), seed=4)
    ab = cell.layout.as_built
    T = cell.T_world_part_true()
    for i, d in enumerate(ab.receivers, start=1):
        x = cell.data.site_xpos[cell.model.site(f"part/P_A{i}").id]
        design = cell.layout.features.named()[f"P_A{i}"]
        assert np.allclose(inv_T(T)[:3, :3] @ x + inv_T(T)[:3, 3] - design, d, atol=1e-12)
    assert 5e-6 < np.abs(ab.receivers).max() < 125e-6          # drawn at 25 µm 1σ
    for name in ("part/lug1", "part/lug3", "fixture/fork2"):    # nothing else moved
        assert max(pose_error(_local(ideal, name), _local(cell, name))) < 1e-12


def test_a_fixture_offset_shows_up_in_the_measured_fixture_pose_within_its_noise():
    """The fixture displaced by ~0.5 mm / 0.05°: its receivers measure it, so the estimate's
    error is the same iGPS noise as for the fixture at its design pose, whatever the offset."""
    from twin.jobs.dock.global_stage import fixture_pose
    from twin.jobs.dock.run import DockingRun

    errors = []
    for scenario in (_only(fixture_position_mm=0.5, fixture_angle_deg=0.05), _only()):
        assert scenario.dock.fixture_reference == "measured"
        run = DockingRun(scenario, seed=9)
        try:
            T_true = run.cell.layout.T_world_fixture_true
            moved = pose_error(run.design.T_world_target, T_true)
            errors.append((pose_error(T_true, fixture_pose(run)), moved))
        finally:
            run.close()
    (err_off, moved), (err_0, none) = errors
    print(f"fixture moved {moved[0] * 1e3:.3f} mm / {np.degrees(moved[1]):.4f}°; estimate off by "
          f"{err_off[0] * 1e3:.4f} mm / {np.degrees(err_off[1]):.5f}° (at design: {err_0[0] * 1e3:.4f} mm)")
    assert none == (0.0, 0.0) and moved[0] > 0.3e-3 and np.degrees(moved[1]) > 0.03
    assert err_off[0] < 0.3e-3 and np.degrees(err_off[1]) < 0.02      # the offset is measured …
    assert abs(err_off[0] - err_0[0]) < 10e-6                          # … to the same noise


def _dock_true_geometry(cell, ins):
    """Drive the lugs into their forks with the true geometry (the harness knows where the
    forks are), release the plungers."""
    from twin.controllers.hexapod.controller import LegController
    from twin.controllers.hexapod.drive import DriveLog, move_to, settle

    L = cell.layout
    ctl = LegController(cell.model, cell.data, L.hexapod_true)
    log = DriveLog()
    ctl.hold(L.T_base_platform_initial)
    ins.plungers.retract(True)
    base = lambda T: inv_T(L.T_world_base_true) @ T @ inv_T(L.T_platform_part)  # noqa: E731
    T1 = base(L.T_world_fixture_true @ inv_T(L.T_world_part_target) @ L.T_world_part_standoff)
    move_to(cell, ctl, L.T_base_platform_initial, T1, limits=cell.scenario.hexapod, log=log)
    move_to(cell, ctl, T1, base(L.T_world_fixture_true), limits=cell.scenario.hexapod, log=log)
    ins.plungers.retract(False)
    settle(cell, 1.0, log=log)


def test_lug_and_fork_face_tilts_show_up_in_that_forks_plunger_angles():
    from twin.cell.compose import plunger_mounts
    from twin.jobs.dock.instruments import docking_instruments
    from twin.jobs.dock.design import dock_design
    from twin.jobs.dock.local_stage import PLUNGER_AXIS, plunger_travels
    from twin.jobs.dock.truth import Truth
    from twin.solvers import plane_angles

    scenario = _only(feature_angle_deg=0.02)
    cell = build_cell(scenario, seed=2)
    ins = docking_instruments(cell)
    try:
        _dock_true_geometry(cell, ins)

        class Run:  # what plunger_travels reads
            pass
        run = Run()
        run.cell, run.ins = cell, ins
        travel = plunger_travels(run)
        design = dock_design(scenario, cell.layout)
        truth = Truth(cell).forks()
        measured = []
        for k in range(3):
            pts = plane_angles.contact_points(plunger_mounts(scenario.part, scenario.forks), PLUNGER_AXIS, design.plunger_zero_reach,
                                              travel[k])
            f = plane_angles.face_angles(pts)
            measured.append((np.degrees(f.alpha), np.degrees(f.gamma)))
        measured = np.array(measured)
        true = np.array([(t["alpha_deg"], t["gamma_deg"]) for t in truth])
    finally:
        ins.close()
    print("per fork α, γ measured:", measured.round(5).tolist(), "true:", true.round(5).tolist())
    # each fork's plungers see its own lug-against-fork tilt (1 µm noise averaged 20×)
    assert np.abs(measured - true).max() < 0.001
    # … and the forks differ: the tilts are each fitting's own (0.02° 1σ per axis)
    assert np.ptp(true, axis=0).max() > 0.01


@pytest.mark.parametrize("seed", range(3))
def test_default_final_attitude_is_the_one_its_as_built_faces_imply(dock_runs, seed):
    """The local stage zeroes the fused plunger angles, so the part ends turned by the mean,
    over the forks, of the fork-face tilt less the lug-face tilt, less the tilt the plungers'
    zero errors fake (linearised). The run must land there: not better (a source gone), not
    worse (an unexplained error)."""
    from twin.cell.compose import plunger_mounts
    from twin.solvers import plane_angles

    _, out = dock_runs.get(seed)
    r = json.loads((out / "report.json").read_text())
    s = load_scenario(DEFAULT)
    ab = build_cell(s, seed=seed).layout.as_built
    rotvecs = lambda Ts: np.array([Rotation.from_matrix(T[:3, :3]).as_rotvec() for T in Ts])  # noqa: E731
    w = rotvecs(ab.T_fork_dev) - rotvecs(ab.T_lug_dev)
    mounts, axis = plunger_mounts(s.part, s.forks), np.array([0.0, 1.0, 0.0])

    def tilt(q):
        f = plane_angles.face_angles(plane_angles.contact_points(mounts, axis, 0.02, q))
        return np.array([f.alpha, f.gamma])
    fake = np.array([tilt(-ab.plungers[k, :, 1]) - tilt(np.zeros(4)) for k in range(3)])
    predicted = np.degrees(w.mean(axis=0)[[0, 2]] - fake.mean(axis=0))
    final = r["stages"][-1]["true"]
    got = np.array([final["d_alpha_deg"], final["d_gamma_deg"]])
    print(f"seed {seed}: final α, γ {got.round(5)} predicted {predicted.round(5)}")
    assert r["status"] == "docked"
    assert np.abs(got - predicted).max() < 0.001
    assert np.abs(predicted).max() > 0.003  # the sources act at the size they were given
    # before compensation the forks' lugs sit differently tilted: the paper's Table 2 spread
    before = np.array([(f["true"]["alpha_deg"], f["true"]["gamma_deg"]) for f in r["forks_before"]])
    assert np.ptp(before, axis=0).max() >= 0.002


def test_k1_moves_rendered_points_by_the_distortion_formula(ideal_scenario):
    """Thin discs near the image corners, rendered through a lens with k1 = −0.05: each disc's
    centroid is where OpenCV's Brown–Conrady formula puts it (≤ 0.15 px), several pixels from
    where the pinhole would (the lens acts, and acts as the formula says)."""
    import cv2
    import mujoco

    from twin.instruments.cameras import Camera
    from twin.solvers.monocular import project, undistort_points

    probe = build_cell(ideal_scenario, seed=7)
    cid = probe.model.camera("fixture/fork1_measure").id
    mujoco.mj_camlight(probe.model, probe.data)
    cpos = probe.data.cam_xpos[cid].copy()
    Z = 0.07
    pts = [cpos + np.array([dx * Z, -Z, dz * Z]) for dx in (-0.3, 0.3) for dz in (-0.22, 0.22)]

    def edit(spec):
        spec.add_material(name="marker", rgba=[1, 0, 0, 1], emission=1.0, specular=0.0, shininess=0.0,
                          reflectance=0.0)
        for i, p in enumerate(pts):
            g = spec.worldbody.add_geom(name=f"marker{i}", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                                        size=[0.001, 5e-8, 0], pos=p, material="marker", contype=0, conaffinity=0)
            g.quat = [np.cos(np.pi / 4), np.sin(np.pi / 4), 0, 0]

    cell = build_cell(ideal_scenario, seed=7, edit=edit)
    dist = np.array([-0.05, 0.0, 0.0, 0.0])
    cam = Camera(cell.model, cell.data, "fixture/fork1_measure", downscale=0.5, pixel_noise=0.0,
                 rng=np.random.default_rng(0), position_sigma=0.0, angle_sigma=0.0, distortion=dist)
    frame = cam.capture()
    cam.close()
    np.testing.assert_array_equal(frame.dist, dist)      # no calibration error asked for
    red = np.clip(frame.image[..., 0].astype(float) - frame.image[..., 1], 0, None)
    P = np.array(pts) @ inv_T(frame.T_world_cam_true)[:3, :3].T + inv_T(frame.T_world_cam_true)[:3, 3]
    pinhole = project(frame.K, P)
    formula, _ = cv2.projectPoints(P, np.zeros(3), np.zeros(3), frame.K, dist)
    formula = formula.reshape(-1, 2)
    n, labels = cv2.connectedComponents((red > 30).astype(np.uint8))
    assert n - 1 == len(pts)
    worst, moved = 0.0, []
    for k in range(1, n):
        ys, xs = np.nonzero(labels == k)
        w = red[ys, xs]
        c = np.array([xs @ w, ys @ w]) / w.sum()
        i = int(np.argmin(np.linalg.norm(formula - c, axis=1)))
        worst = max(worst, float(np.linalg.norm(formula[i] - c)))
        moved.append(float(np.linalg.norm(pinhole[i] - c)))
    print(f"k1 = −0.05 at 1/2 resolution: centroids {worst:.3f} px from the formula, "
          f"{min(moved):.2f}–{max(moved):.2f} px from the pinhole projection")
    assert worst <= 0.15 and min(moved) > 3.0
    # and the solver's undistortion takes the rendered points back onto the pinhole projection
    assert np.abs(undistort_points(formula, frame.K, dist) - pinhole).max() < 1e-6


def test_receiver_mounts_bias_the_global_stage_by_the_rigid_fit_they_imply():
    """With the iGPS noise-free and the hexapod's true geometry, the only error left in the
    global stage is what the receivers' mount offsets (0.2 mm here) do to the two
    registrations: the part lands where B_F · B_A⁻¹ puts it, B the rigid fit of each body's
    CAD receiver points onto the offset ones. The run must land there."""
    from twin.jobs.dock.global_stage import global_stage
    from twin.jobs.dock.run import DockingRun
    from twin.solvers.registration import fit_transform
    from twin.kernel.transforms import make_T

    s = load_scenario(DEFAULT, {f"as_built.{k}": 0.0 for k in SOURCES} | PHYSICS_OFF | {
        "as_built.receiver_mount_um": 200.0, "igps.angle_noise_arcsec": 0.0,
        "igps.calibration_position_error_mm": 0.0, "igps.calibration_angle_error_arcsec": 0.0,
        "hexapod.controller_geometry": "true"})
    run = DockingRun(s, seed=6)
    try:
        global_stage(run)
        true = next(st.true for st in run.stages if st.name == "global")
        L, design = run.cell.layout, run.design
        bias = []
        for pts, offsets in ((design.features.fixture_receivers, L.as_built.fixture_receivers),
                             (design.features.attitude, L.as_built.receivers)):
            f = fit_transform(pts, pts + offsets)
            bias.append(make_T(f.R, f.t))
        predicted = design.quality(bias[0] @ inv_T(bias[1]))
    finally:
        run.close()
    print(f"global stage: true {true['position_error_mm']:.4f} mm / {true['angle_error_deg']:.5f}°, "
          f"predicted {predicted['position_error_mm']:.4f} mm / {predicted['angle_error_deg']:.5f}°")
    assert predicted["position_error_mm"] > 0.05                      # the source acts …
    assert abs(true["position_error_mm"] - predicted["position_error_mm"]) < 0.01   # … as implied
    assert abs(true["angle_error_deg"] - predicted["angle_error_deg"]) < 0.0005


def _pose_from_readings(sweeps, cal, design_by_name, names):
    from twin.solvers import registration
    from twin.solvers.rays import locate_receivers
    from twin.kernel.transforms import make_T

    fixes = locate_receivers(sweeps, cal)
    seen = [n for n in names if n in fixes]
    fit = registration.fit_transform(np.array([design_by_name[n] for n in seen]),
                                     np.array([fixes[n][0].point for n in seen]))
    return make_T(fit.R, fit.t)


def test_the_global_measurement_is_as_uncertain_as_its_sources_imply():
    """Issue 12's two-sided check of the global stage, by its sources: the relative pose of the
    part to the fixture, measured by the real instruments (1 sweep of P_A1..6, 20 of P_F1..4)
    on 8 seeds, has the ΔP that its sources imply — predicted by drawing them afresh on the same
    geometry (white noise /√n, the field as independent per-ray errors, the transmitters'
    calibration, the masts' rise, the receivers' nests) through the same solvers. Too small
    (a source silently gone) or too large (an unexplained error) fails: the mean square must lie
    within the χ² bounds of 8 seeds, widened for the field's correlation [0.4, 2.5]."""
    from twin.instruments.calibration import calibrated_pose
    from twin.instruments.suite import FIXTURE_RECEIVERS, RECEIVERS
    from twin.jobs.dock.instruments import docking_instruments
    from twin.jobs.dock.design import dock_design
    from twin.solvers.rays import azimuth_elevation
    from twin.kernel.transforms import transform_points

    s = load_scenario(DEFAULT)
    ig, th = s.igps, None
    rng = np.random.default_rng(12)
    emp, pred = [], []
    for seed in range(8):
        cell = build_cell(s, seed=seed)
        ins = docking_instruments(cell)
        try:
            design = dock_design(s, cell.layout)
            th = cell.layout.thermal
            bodies = {"fixture": (list(FIXTURE_RECEIVERS), design.features.fixture_named(),
                                  cell.layout.T_world_fixture_true, s.dock.fixture_igps_sweeps),
                      "part": (list(RECEIVERS), design.features.named(), cell.T_world_part_true(), 1)}
            est, pairs = {}, {}
            for name, (names, dsg, _, n) in bodies.items():
                sweeps = [ins.igps.measure(names) for _ in range(n)]
                est[name] = _pose_from_readings(sweeps, ins.igps.calibrated_poses(), dsg, names)
                pairs[name] = [(r.instrument, r.target) for r in sweeps[0] if r.valid]
            rel_true = inv_T(bodies["fixture"][2]) @ bodies["part"][2]
            E = inv_T(rel_true) @ inv_T(est["fixture"]) @ est["part"]
            emp.append(design.quality(E)["position_error_mm"] ** 2)
            # the prediction: the same geometry, the sources drawn afresh
            tx_true = {t.name: t.T_world_true for t in ins.igps.transmitters}
            height = {f"igps{k}": tx.position_m[2] for k, tx in enumerate(s.igps.transmitters, start=1)}
            for _ in range(150):
                cal = {}
                for t, T in tx_true.items():
                    T0 = T.copy()
                    T0[2, 3] -= th.mast_rise_at_start(height[t])
                    cal[t] = calibrated_pose(T0, rng, ig.calibration_position_error, ig.calibration_angle_error_rad)
                sample = {}
                for name, (names, dsg, T_true, n) in bodies.items():
                    sigma = np.hypot(ig.angle_noise_rad / np.sqrt(n), ig.field_rad)
                    pts = {r: transform_points(T_true, (dsg[r] + rng.normal(0, s.as_built.receiver_mount, 3))[None])[0]
                           for r in names}
                    readings = []
                    for t, r in pairs[name]:
                        local = transform_points(inv_T(tx_true[t]), pts[r][None])[0]
                        a, e = azimuth_elevation(local)
                        readings.append(type("R", (), {"valid": True, "target": r, "instrument": t,
                                                       "measured": np.array([a, e]) + rng.normal(0, sigma, 2)}))
                    sample[name] = _pose_from_readings([readings], cal, dsg, names)
                Ep = inv_T(rel_true) @ inv_T(sample["fixture"]) @ sample["part"]
                pred.append(design.quality(Ep)["position_error_mm"] ** 2)
        finally:
            ins.close()
    ratio = np.mean(emp) / np.mean(pred)
    print(f"relative-pose ΔP of the global measurement: RMS {np.sqrt(np.mean(emp)):.4f} mm over 8 seeds, "
          f"predicted from the sources {np.sqrt(np.mean(pred)):.4f} mm (mean-square ratio {ratio:.2f})")
    assert 0.4 < ratio < 2.5
