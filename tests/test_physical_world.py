"""Issue 13's per-source tests: each physical error source acts by the amount its model
states, and averaging, symmetry or a missing term cannot make it vanish silently."""

from pathlib import Path

import numpy as np
import pytest

from twin.cell import build_cell
from twin.instruments.suite import RECEIVERS
from twin.jobs.dock.instruments import docking_instruments
from twin.scenario import load_scenario
from twin.solvers.rays import locate_receivers

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ROOT / "scenarios" / "fork_lug_docking.toml"
#: calibration and the masts' thermal growth off, so that what is left is the sweep noise and the field
NO_CALIBRATION = {"igps.calibration_position_error_mm": 0.0, "igps.calibration_angle_error_arcsec": 0.0,
                  "thermal.drift_k_per_h": 0.0, "thermal.drift_band_k_per_h": 0.0}
#: the shop at one temperature, the one a test sets (no draw within the band)
FIXED = {"thermal.band_k": 0.0, "thermal.drift_band_k_per_h": 0.0}


def _point_errors(s, n_sweeps, seeds):
    """iGPS point errors (m) of the part's receivers: from the first sweep, and from n averaged."""
    one, many = [], []
    for seed in seeds:
        cell = build_cell(s, seed=seed)
        ins = docking_instruments(cell)
        try:
            taken = [ins.igps.measure(list(RECEIVERS)) for _ in range(n_sweeps)]
            cal = ins.igps.calibrated_poses()
            first, avg = locate_receivers(taken[:1], cal), locate_receivers(taken, cal)
            for name in RECEIVERS:
                if name in first and name in avg:
                    true = cell.data.site_xpos[cell.model.site(f"part/{name}").id]
                    one.append(first[name][0].point - true)
                    many.append(avg[name][0].point - true)
        finally:
            ins.close()
    rms = lambda e: float(np.sqrt((np.asarray(e) ** 2).sum(axis=1).mean()))  # noqa: E731
    return rms(one), rms(many)


def test_averaging_igps_sweeps_no_longer_shrinks_the_error_as_one_over_root_n():
    """With the default systematic field, 64 averaged sweeps leave most of the single-sweep
    error (white alone would leave 1/8). Two-sided: the same run with the field off does
    shrink as 1/√n, and the field's static error is the NPL order (0.13 mm 3-D RMS)."""
    n, seeds = 64, (0, 1, 2)
    s = load_scenario(DEFAULT, NO_CALIBRATION)
    one, many = _point_errors(s, n, seeds)
    white = load_scenario(DEFAULT, NO_CALIBRATION | {"igps.field_arcsec": 0.0})
    one_w, many_w = _point_errors(white, n, seeds)
    print(f"field on: 1 sweep {one * 1e3:.4f} mm, {n} sweeps {many * 1e3:.4f} mm; "
          f"field off: {one_w * 1e3:.4f} → {many_w * 1e3:.4f} mm")
    assert many / one > 0.7, "averaging removed the systematic field"
    assert many_w / one_w < 2.0 / np.sqrt(n), "with the field off, averaging should shrink the error as 1/√n"
    # the field's static error: 3.9 arcsec maps to 0.11–0.13 mm (models/mjcf/cell/README.md)
    assert 0.06e-3 < many < 0.2e-3


# --------------------------------------------------------------------------- thermal

AS_BUILT_OFF = {f"as_built.{k}": 0.0 for k in ("fixture_position_mm", "fixture_angle_deg", "feature_position_um",
                                                 "feature_angle_deg", "receiver_mount_um", "plunger_mount_um",
                                                 "plunger_zero_um")}


def _span(cell, prefix, a, b):
    m, d = cell.model, cell.data
    if prefix == "part":
        pa, pb = d.site_xpos[m.site(f"part/{a}").id], d.site_xpos[m.site(f"part/{b}").id]
    else:
        pa, pb = d.xpos[m.body(f"fixture/{a}").id], d.xpos[m.body(f"fixture/{b}").id]
    return float(np.linalg.norm(pa - pb))


@pytest.mark.parametrize("offset", [5.0, -3.0])
def test_a_warmer_shop_scales_the_lug_span_by_its_cte(offset):
    """+5 K grows the span between the outer lugs by 5 × 23 µm/m/K and the forks' by 5 × 12:
    the mismatch the docking has to absorb. Isothermal, both are the CAD's."""
    cold = build_cell(load_scenario(DEFAULT, AS_BUILT_OFF | FIXED | {"thermal.offset_k": 0.0}), seed=0)
    warm_s = load_scenario(DEFAULT, AS_BUILT_OFF | FIXED | {"thermal.offset_k": offset})
    warm = build_cell(warm_s, seed=0)
    for prefix, a, b, cte in (("part", "P_R1", "P_R3", warm_s.thermal.part_cte_per_k),
                              ("fixture", "fork1", "fork3", warm_s.thermal.fixture_cte_per_k)):
        L0, L1 = _span(cold, prefix, a, b), _span(warm, prefix, a, b)
        assert L0 == pytest.approx(1.4, abs=1e-9)  # the CAD span, |y| = 0.7 m
        assert (L1 / L0 - 1.0) == pytest.approx(offset * cte, rel=1e-6), prefix


def test_each_run_draws_its_shop_within_the_band_and_a_cold_and_a_warm_one_differ_by_the_cte():
    """The default's shop is a day drawn per run from 20 ± 2 K (drift ±0.5 K/h) on its own
    stream: a study sees cold days and warm ones, and the part's lug span follows the CTE."""
    from twin.cell.layout import build_layout
    from twin.kernel.seeding import streams

    s = load_scenario(DEFAULT, AS_BUILT_OFF)
    th = s.thermal
    days = {}
    for seed in range(16):
        rng = streams(seed)
        t = build_layout(s, rng.hexapod_geometry, rng.agv_stop, None, rng.thermal).thermal
        assert abs(t.offset - th.offset_k) <= th.band_k and abs(t.drift * 3600.0) <= th.drift_band_k_per_h
        days[seed] = t.offset
    cold, warm = min(days, key=days.get), max(days, key=days.get)
    assert days[cold] < -0.5 and days[warm] > 0.5
    spans = {seed: _span(build_cell(s, seed=seed), "part", "P_R1", "P_R3") for seed in (cold, warm)}
    predicted = (1.0 + th.part_cte_per_k * days[warm]) / (1.0 + th.part_cte_per_k * days[cold])
    assert spans[warm] / spans[cold] == pytest.approx(predicted, rel=1e-9)
    assert spans[warm] / spans[cold] - 1.0 > 20e-6     # 23 ppm/K over more than 1 K: not a no-op


def test_the_igps_network_reads_a_warmed_mast_as_a_raised_receiver():
    """Masts that have grown since the calibration (drift × age × CTE × height) put every
    receiver lower, in the network's frame, by about that rise: with the white noise, field and
    calibration off, the error of a receiver is the thermal shift alone, and none with it off."""
    quiet = NO_CALIBRATION | {"igps.angle_noise_arcsec": 0.0, "igps.field_arcsec": 0.0}
    s = load_scenario(DEFAULT, FIXED | {"thermal.drift_k_per_h": 0.5})   # the band's warmest afternoon
    th = s.thermal
    rises = [th.mast_cte_per_k * tx.position_m[2] * th.drift_k_per_s * th.igps_calibration_age_h * 3600.0
             for tx in s.igps.transmitters]
    assert min(rises) > 50e-6  # the default's masts rise 80–100 µm
    errs = {}
    for drift in (th.drift_k_per_h, 0.0):
        cell = build_cell(load_scenario(DEFAULT, quiet | FIXED | {"thermal.drift_k_per_h": drift}), seed=0)
        ins = docking_instruments(cell)
        fix = locate_receivers([ins.igps.measure(["P_A3"])], ins.igps.calibrated_poses())["P_A3"][0].point
        errs[drift] = fix - cell.data.site_xpos[cell.model.site("part/P_A3").id]
        ins.close()
    assert np.abs(errs[0.0]).max() < 1e-9
    dz = errs[th.drift_k_per_h][2]
    assert -1.3 * max(rises) < dz < -0.7 * min(rises), dz


# --------------------------------------------------------------------------- the part bends

def test_the_wing_sags_under_1_g_as_a_cantilever_of_its_stated_stiffness():
    """Carried level by the hexapod, each half of the wing box sags at its end by the
    cantilever's wL⁴/8EI + (lug load) — about 9 µm with the default box (EI = 5.7e7 N m²).
    Two-sided: the sag is there (a rigid part would give 0) and no larger than the beam says."""
    from twin.cell.wing_part import FIXTURE_HALF_WIDTH
    from twin.jobs.dock.run import DockingRun
    from twin.kernel.transforms import inv_T, make_T

    s = load_scenario(DEFAULT, AS_BUILT_OFF | FIXED | {"thermal.offset_k": 0.0})
    p = s.part
    run = DockingRun(s, seed=0)
    try:
        run.hold(1.5)
        m, d = run.cell.model, run.cell.data
        T_wp = run.cell.T_world_part_true()
        L = p.span_m / 2.0 - FIXTURE_HALF_WIDTH
        EI = p.bending_stiffness_n_m2
        g = 9.81
        w = p.wing_mass_fraction * p.mass_kg / p.span_m * g          # N/m along the span
        lug_mass = sum(m.body_mass[m.body(f"part/lug{k}").id] for k in (1, 2, 3))
        e = p.lug_reach_mm * 1e-3 - (p.span_m / 2.0 - L - FIXTURE_HALF_WIDTH)  # lugs beyond the end
        P = lug_mass * g
        beam = w * L**4 / (8 * EI) + P * L**3 / (3 * EI) + P * e * L**2 / (2 * EI)
        sags = {}
        for name, sign in (("root_half", -1.0), ("tip_half", 1.0)):
            i = m.body(f"part/{name}").id
            T_ph = inv_T(T_wp) @ make_T(d.xmat[i].reshape(3, 3), d.xpos[i])
            end = T_ph[:3, :3] @ [sign * L, 0.0, 0.0] + T_ph[:3, 3]
            sags[name] = -(end[2] - T_ph[2, 3])  # downward, relative to its hinge
        tip_beam = w * L**4 / (8 * EI)
    finally:
        run.close()
    print(f"sag at the ends: root {sags['root_half'] * 1e6:.2f} µm (beam {beam * 1e6:.2f}), "
          f"tip {sags['tip_half'] * 1e6:.2f} µm (beam {tip_beam * 1e6:.2f})")
    assert 5e-6 < tip_beam < 20e-6
    assert sags["root_half"] == pytest.approx(beam, rel=0.06)
    assert sags["tip_half"] == pytest.approx(tip_beam, rel=0.06)


def test_a_rigid_part_does_not_bend():
    s = load_scenario(DEFAULT, {"part.structure": "rigid"})
    cell = build_cell(s, seed=0)
    names = [cell.model.joint(j).name for j in range(cell.model.njnt)]
    assert not [n for n in names if "half" in n]
    beam = build_cell(load_scenario(DEFAULT), seed=0)
    assert sum("half" in beam.model.joint(j).name for j in range(beam.model.njnt)) == 6


# --------------------------------------------------------------------------- compliant legs

def test_a_load_change_moves_the_platform_by_the_legs_compliance_and_the_encoders_do_not_see_it():
    """A 5 kN vertical load added on the platform: each leg's series spring (50 N/µm) gives, and
    the platform moves by K⁻¹·W, K = Σ k aᵢaᵢᵀ over the legs' Plücker lines (~20 µm down),
    while the encoders (on the servo side) stay within a count or two. Rigid legs: no motion."""
    from twin.jobs.dock.run import DockingRun

    moved = {}
    for stiffness in (50.0, 0.0):
        s = load_scenario(DEFAULT, AS_BUILT_OFF | {"hexapod.leg_stiffness_n_per_um": stiffness,
                                                   "agv.wheel_stiffness_n_per_um": 0.0})
        run = DockingRun(s, seed=0)
        try:
            m, d, cell = run.cell.model, run.cell.data, run.cell
            run.hold(1.0)
            T0 = cell.T_world_platform_true()
            enc0 = np.array([r.measured[0] for r in run.ins.leg_encoders.measure()])
            pid = cell.platform_body
            F = np.array([0.0, 0.0, -5000.0])
            d.xfrc_applied[pid, :3] = F
            run.hold(1.0)
            T1 = cell.T_world_platform_true()
            enc1 = np.array([r.measured[0] for r in run.ins.leg_encoders.measure()])
            # the prediction from the legs' lines at this pose
            o = T0[:3, 3]
            lines = []
            for k in range(1, 7):
                base = d.xpos[m.body(f"hexapod/leg{k}").id]
                top = d.site_xpos[m.site(f"hexapod/platform_anchor{k}").id]
                u = (top - base) / np.linalg.norm(top - base)
                lines.append(np.r_[u, np.cross(top - o, u)])
            A = np.array(lines)
            wrench = np.r_[F, np.cross(d.xipos[pid] - o, F)]
            predicted = np.linalg.solve(stiffness * 1e6 * A.T @ A, wrench) if stiffness else np.zeros(6)
            moved[stiffness] = (T1[:3, 3] - T0[:3, 3], predicted[:3], np.abs(enc1 - enc0).max())
        finally:
            run.close()
    dz, pz, enc = moved[50.0][0][2], moved[50.0][1][2], moved[50.0][2]
    print(f"compliant legs: platform moved {dz * 1e6:.2f} µm (predicted {pz * 1e6:.2f}), encoders "
          f"{enc * 1e6:.2f} µm; rigid legs: {moved[0.0][0][2] * 1e6:.3f} µm")
    assert pz < -3e-6
    assert dz == pytest.approx(pz, rel=0.1)
    assert enc < 0.3e-6
    assert abs(moved[0.0][0][2]) < 0.5e-6


# --------------------------------------------------------------------------- plunger friction

@pytest.mark.parametrize("band_um", [2.0, 0.0])
def test_a_plunger_reads_a_face_pushed_in_higher_than_extended_by_its_hysteresis(band_um):
    """The same lug face read twice: once reached with the tips extending (the lug moved 30 µm
    onto the plungers and back), once with the tips pushed in (30 µm away and back). The
    readings, less the true travel, differ by the band (0 without friction), less the small
    reversal of the servo's settling after each move (a few tenths of a µm inside the play,
    which the reading does not follow). Noise off, 0.1 µm counts."""
    from test_as_built import PHYSICS_OFF, _dock_true_geometry

    from twin.controllers.hexapod.controller import LegController
    from twin.controllers.hexapod.drive import DriveLog, move_to, settle
    from twin.kernel.transforms import inv_T, make_T

    s = load_scenario(DEFAULT, AS_BUILT_OFF | PHYSICS_OFF | {"plungers.noise_um": 0.0,
                                                              "plungers.hysteresis_um": band_um})
    cell = build_cell(s, seed=1)
    ins = docking_instruments(cell)
    try:
        _dock_true_geometry(cell, ins)
        L = cell.layout
        ctl = LegController(cell.model, cell.data, L.hexapod_true)
        log = DriveLog()
        base = lambda dy: inv_T(L.T_world_base_true) @ L.T_world_fixture_true @ make_T(p=[0, dy, 0]) @ inv_T(  # noqa: E731
            L.T_platform_part)

        def lag():
            r = ins.plungers.measure()
            return np.array([x.measured[0] - x.true[0] for x in r])
        ctl.hold(base(0.0))
        settle(cell, 0.3, log=log)
        move_to(cell, ctl, base(0.0), base(-30e-6), limits=cell.scenario.hexapod, log=log)  # onto the plungers: tips pushed in
        move_to(cell, ctl, base(-30e-6), base(0.0), limits=cell.scenario.hexapod, log=log)  # back: the tips follow out
        settle(cell, 0.3, log=log)
        extended = lag()
        move_to(cell, ctl, base(0.0), base(30e-6), limits=cell.scenario.hexapod, log=log)   # away from the plungers: tips follow out
        move_to(cell, ctl, base(30e-6), base(0.0), limits=cell.scenario.hexapod, log=log)   # back: tips pushed in
        settle(cell, 0.3, log=log)
        pushed = lag()
    finally:
        ins.close()
    diff = pushed - extended
    print(f"band {band_um} µm: pushed − extended = {np.round(diff * 1e6, 2).tolist()} µm")
    assert np.all(diff > band_um * 1e-6 - 0.6e-6) and np.all(diff < band_um * 1e-6 + 0.15e-6)


# --------------------------------------------------------------------------- the AGV on its wheels

def test_the_agv_settles_on_its_wheels_under_a_load_change():
    """5 kN more on the platform: the AGV's base sinks by F / 4k (4 wheels of 5 N/µm: 0.25 mm)
    and the encoders see none of it. Welded, it does not move."""
    from twin.jobs.dock.run import DockingRun

    sunk = {}
    for k in (5.0, 0.0):
        s = load_scenario(DEFAULT, AS_BUILT_OFF | {"agv.wheel_stiffness_n_per_um": k})
        run = DockingRun(s, seed=0)
        try:
            cell = run.cell
            run.hold(1.0)
            z0 = cell.T_world_base_true()[2, 3]
            enc0 = np.array([r.measured[0] for r in run.ins.leg_encoders.measure()])
            cell.data.xfrc_applied[cell.platform_body, 2] = -5000.0
            run.hold(1.0)
            sunk[k] = z0 - cell.T_world_base_true()[2, 3]
            enc = np.abs(np.array([r.measured[0] for r in run.ins.leg_encoders.measure()]) - enc0).max()
        finally:
            run.close()
        assert enc < 1e-6  # the servo's integral still settling: a few counts, against 250 µm
    print(f"base sank {sunk[5.0] * 1e6:.1f} µm on its wheels (F/4k = 250 µm), {sunk[0.0] * 1e6:.3f} µm welded")
    assert sunk[5.0] == pytest.approx(5000.0 / (4 * 5e6), rel=0.05)
    assert abs(sunk[0.0]) < 1e-9
