"""`twin dock` end to end: the default docking, its report and recording, and the safety stops."""

import json
import re

import numpy as np
import pytest

from conftest import DEFAULT, IDEAL, ROOT
import golden_io
from twin.front.cli import main

FAULTS = ROOT / "scenarios" / "faults"


@pytest.mark.parametrize("seed", range(5))
def test_dock_reports_equal_the_golden_ones(ideal_runs, seed):
    """Behaviour pinned (test_golden.py): the ideal scenario's seeds 0–4 as the perfect world
    docked before the layout change and before the as-built sources came."""
    _, out = ideal_runs.get(seed)
    assert golden_io.diff(golden_io.load(f"dock_seed{seed}"), golden_io.dock_report(out),
                          new_keys_allowed=True) is None


@pytest.fixture(scope="module")
def docked_run(ideal_runs):
    """Seed 3 of the shared ideal runs (recorded): its report as written, and the output directory."""
    return ideal_runs.read(3)


def test_the_perfect_world_meets_every_requirement_at_a_floor_of_zero(docked_run):
    """Every as-built source off: the best these parts allow is the design itself (floor 0),
    the docking puts every pin in and every KC in tolerance, and what it leaves at the KCs is
    all its own (the instruments' noise is still on: not zero either)."""
    _, report, _ = docked_run
    so, f = report["sign_off"], report["floor"]
    assert so["joints_in"] == so["joints"] == 3 and so["kc"]["in_tolerance"]
    assert f["hole_on_hole"]["kc_worst_mm"] < 1e-6 and f["best_kcs"]["kc_worst_mm"] < 1e-6
    assert f["hole_on_hole"]["worst_coaxiality_mm"] < 1e-6
    assert 1e-3 < so["kc"]["worst_mm"] < report["requirement"]["kc_tolerance_mm"]
    assert so["floor"]["excess_kc_mm"] == pytest.approx(so["kc"]["worst_mm"], abs=1e-6)
    assert so["worst_joint"]["worst_coaxiality_mm"] > 1e-3   # the docking is not perfect either
    # what the cell believes of the same joints and KCs, with its 95 %
    b = so["believed"]
    assert b["worst_coaxiality_bound_95_mm"] > b["worst_coaxiality_mm"] > 0.0
    # every pin in, yet no reading can prove one: the cameras' stated 15 µm circle-centre
    # accuracy and hand-eye calibration give a 95 % of coaxiality near 0.05 mm, above the 0.020
    # mm of the H8/f7 fit (ISO 14253-1); a lost source would bring it below
    assert b["joints_proven_in"] == 0
    assert 0.04 < b["least_coaxiality_95_mm"] < 0.07 and report["requirement"]["coaxiality_mm"] == pytest.approx(0.020, abs=1e-9)


def test_ideal_docking_reaches_the_papers_accuracy(docked_run):
    rc, report, out = docked_run
    assert rc == 0 and report["status"] == "docked", report["reason"]
    stages = {s["name"]: s for s in report["stages"]}
    g = stages["global"]["true"]
    final = report["stages"][-1]["true"]
    # the global stage is not perfect (instrument and hexapod errors)…
    assert 0.03 < g["position_error_mm"] < 0.3
    # …and the local stage reaches the paper's 0.058 mm / 0.009°
    assert final["position_error_mm"] <= 0.058 and final["angle_error_deg"] <= 0.009
    # the lugs end coaxial with their forks
    assert all(f["true"]["coaxiality_mm"] < 0.05 for f in report["forks_after"])


def test_dock_report_json_has_estimate_and_truth(docked_run):
    _, data, out = docked_run
    assert data["seed"] == 3 and data["status"] == "docked" and data["software"]["mujoco"]
    for st in data["stages"]:
        for kind in ("true", "estimated"):
            assert {"position_error_mm", "angle_error_deg", "dP_A_mm", "d_eta_deg"} <= set(st[kind])
    assert len(data["forks_before"]) == 3
    assert {"alpha_deg", "gamma_deg", "da_mm", "db_mm", "dc_mm"} <= set(data["forks_after"][0]["true"])
    # the estimate after the global stage tracks the truth within the iGPS's reach
    g = next(s for s in data["stages"] if s["name"] == "global")
    assert abs(g["estimated"]["position_error_mm"] - g["true"]["position_error_mm"]) < 0.15


def test_recording_reads_back_with_rerun(docked_run):
    from rerun.chunk import RrdReader

    _, _, out = docked_run
    rows: dict[str, int] = {}
    for chunk in RrdReader(out / "dock.rrd").stream():
        rows[str(chunk.entity_path)] = rows.get(str(chunk.entity_path), 0) + chunk.num_rows
    for entity in ("/cell/ghosts/true", "/cell/ghosts/estimated", "/cell/ghosts/true/wing", "/cell/igps/rays",
                   "/cell/igps/measured", "/errors/global/true/position_um", "/errors/local/estimated/rotation_mdeg",
                   "/forks/before/true/da_um", "/forks/after/estimated/alpha_mdeg", "/legs/length/leg1",
                   "/plungers/fork2_plunger3"):
        assert rows.get(entity, 0) > 0, f"{entity} missing from the recording"
    assert rows["/cell/ghosts/true"] > 100  # the true part over simulated time
    assert rows["/legs/length/leg1"] > 100
    # the whole model: ≥ 30 entities of cell geometry under MuJoCo's body tree, the part's
    # bodies and the hexapod's legs posed over time, the measurement images at their cameras
    cell = [e for e in rows if e.startswith("/cell/world/")]
    assert len(cell) >= 30, len(cell)
    assert any(e.endswith("/part_part") and rows[e] > 100 for e in cell)
    assert sum(1 for e in cell if "leg" in e.rsplit("/", 1)[1] and rows[e] > 100) >= 6
    for k in (1, 2, 3):
        assert any(e.endswith(f"fork{k}_measure") and rows[e] >= 2 for e in cell)  # pinhole + image


@pytest.mark.parametrize("scenario,reason", [
    ("lug_into_ear.toml", "collision watch: lug"),
    ("blocked_receivers.toml", "too few iGPS receivers in view"),
    ("plunger_out_of_stroke.toml", "out of stroke"),
    ("camera_no_hole.toml", "no circle found"),
])
def test_faults_stop_the_run_and_keep_what_was_measured(tmp_path, capsys, scenario, reason):
    rc = main(["dock", str(FAULTS / scenario), "--out", str(tmp_path), "--no-record"])
    assert rc == 3
    assert reason in capsys.readouterr().out
    data = json.loads((tmp_path / "report.json").read_text())
    assert data["status"] == "stopped" and reason in data["reason"]
    assert data["stages"], "the stages measured before the stop are in the report"
    # its report.md names only figures that were drawn, draws none with nothing to show (the
    # stages past the first estimate), and keeps the frame a camera found no circle in
    doc = (tmp_path / "report.md").read_text()
    named = set(re.findall(r"!\[([^\]]+)\]", doc))
    assert all((tmp_path / f).is_file() for f in named), named
    drawn = any(s["estimated"] and s["name"] != "initial" for s in data["stages"])
    assert ("errors.png" in named) == drawn and (tmp_path / "errors.png").is_file() == drawn
    failed = {f for f in named if f.endswith("_no_circle.jpg")}
    assert len(failed) == (scenario == "camera_no_hole.toml"), failed
    if scenario == "lug_into_ear.toml":
        assert "no true contact" in doc and "0.0 µm" not in doc
        # the real watch (clearance on the estimated pose, 100 ms ahead) stopped the lug before
        # it touched: the truth beside it says so
        w = data["watch"]
        assert w["deepest_true_contact_um"] == 0.0 and w["first_true_touch_s"] is None
        assert 0.0 < w["true_clearance_at_end_mm"] < 3.0
        assert w["closest_estimated_clearance_mm"] < 0.1


def test_the_contact_oracle_stops_a_lug_aimed_into_an_ear_at_the_first_touch(tmp_path, capsys):
    """`dock.watch = "contacts"`: MuJoCo's own contacts stop the run — at a touch, not before."""
    from twin.front.cli import main as cli

    s = tmp_path / "oracle.toml"
    s.write_text(f'base = "{FAULTS / "lug_into_ear.toml"}"\n[dock]\nwatch = "contacts"\n')
    assert cli(["dock", str(s), "--out", str(tmp_path / "out"), "--no-record"]) == 3
    data = json.loads((tmp_path / "out" / "report.json").read_text())
    assert "unplanned contact between part/lug" in data["reason"]
    depth_mm = float(data["reason"].split("(")[-1].split(" mm deep")[0])
    assert 0.0 < depth_mm < 0.1


def test_ruckig_pose_path_respects_the_leg_limits(default_scenario):
    from scipy.spatial.transform import Rotation

    from twin.cell.layout import build_layout
    from twin.kernel.hexapod_geometry import leg_vectors_along
    from twin.controllers.hexapod.motion import ruckig_path
    from twin.kernel.transforms import make_T

    geo = build_layout(default_scenario, np.random.default_rng(0)).hexapod_nominal
    T0 = geo.T_base_home
    T1 = T0 @ make_T(Rotation.from_euler("xyz", [0.2, -0.1, 0.3], degrees=True).as_matrix(), [0.03, -0.02, 0.01])
    pivot = np.array([-2.1, 0.0, 1.3])
    path = ruckig_path(geo, T0, T1, max_velocity=0.01, max_acceleration=0.02, max_jerk=0.1, pivot=pivot)
    t = np.arange(0.0, path.duration + 1e-3, 1e-3)
    R, p, twist = path.sample(t)
    assert np.allclose(R[-1], T1[:3, :3], atol=1e-12) and np.allclose(p[-1], T1[:3, 3], atol=1e-12)
    L = np.linalg.norm(leg_vectors_along(geo, R, p), axis=2)
    assert np.abs(np.diff(L, axis=0)).max() / 1e-3 <= 0.01 * 1.002
    # the control point moves on a straight line
    c = np.einsum("nij,j->ni", R, pivot) + p
    d = (c - c[0]) @ (c[-1] - c[0]) / np.linalg.norm(c[-1] - c[0]) ** 2
    off = c - c[0] - d[:, None] * (c[-1] - c[0])
    assert np.abs(off).max() < 1e-9
    # the feed-forward twist is the derivative of the sampled poses
    v_num = np.gradient(p, 1e-3, axis=0)
    assert np.abs(v_num[5:-5] - twist[5:-5, :3]).max() < 1e-5


def test_commands_refuse_the_other_jobs_scenario(capsys):
    assert main(["dock", str(ROOT / "scenarios" / "aileron_inspection.toml"), "--no-record"]) == 2
    assert main(["inspect", str(DEFAULT), "--no-record"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(e.startswith("twin: error:") and "needs job" in e for e in err)


def test_every_igps_stage_carries_its_predicted_uncertainty_beside_its_actual_error(ideal_runs, dock_runs):
    """Issue 14: the initial, stand-off and global stages give the predicted 1σ and 95 % of ΔP
    and |θ| and, from the truth, the estimate's actual error and NEES. In the ideal scenario the
    estimator's noise model is the simulated one (white angles, calibration), so over 5 seeds
    the mean NEES is near 6; in the default the field is correlated across receivers, which the
    prediction treats as independent: conservative (NEES below 6) but not by more than ~3×.
    The local stages' prediction (the paper's pipeline propagated through the joint model)
    needs the measured fixture: the default has it, the ideal (fixture at design) not."""
    for runs, seeds, lo, hi in ((ideal_runs, range(5), 2.5, 12.0), (dock_runs, range(3), 1.0, 8.0)):
        scores = []
        for seed in seeds:
            _, r, _ = runs.read(seed)
            stages = {st["name"]: st for st in r["stages"]}
            for name in ("initial", "stand-off", "global"):
                p, e = stages[name]["predicted"], stages[name]["estimate_error"]
                assert 0 < p["position_error_1sigma_mm"] < p["position_error_95_mm"] < 2.0
                assert 0 < p["rotation_1sigma_deg"] < p["rotation_95_deg"]
                scores.append(e["nees"])
            assert ("predicted" in stages["local 1"]) == (runs is dock_runs)
        print(f"mean NEES {np.mean(scores):.2f} over {len(scores)} stages")
        assert lo < np.mean(scores) < hi


def test_the_local_stages_predicted_uncertainty_is_neither_too_small_nor_too_large(dock_runs):
    """The default's local stages: the paper's estimate against the forks, its error's
    covariance by linear propagation of every instrument's and drawing's 1σ. Over 3 seeds
    the mean NEES (6 if right) lies within a factor 2.5 — an error source lost from the
    prediction (the thermal scale, say: NEES 25 without it) or doubled fails."""
    scores = []
    for seed in range(3):
        _, r, _ = dock_runs.read(seed)
        for st in r["stages"]:
            if st["name"].startswith("local"):
                p, e = st["predicted"], st["estimate_error"]
                assert 0 < p["position_error_1sigma_mm"] < p["position_error_95_mm"]
                scores.append(e["nees"])
    assert 6.0 / 2.5 < np.mean(scores) < 6.0 * 2.5, scores


def test_each_forks_estimate_is_judged_against_the_truth_it_read(ideal_runs):
    """Each fork's α, γ, Δa, Δb, Δc against the truth at the instant its plungers and camera
    read, in units of its predicted 1σ: over the 5 ideal seeds, before and after (30 a
    component), the mean square lies within 3× of 1 either way. Judged against the truth half a
    second later, after the iGPS sweeps, Δb's was 20 (the part still settles from the
    plungers' preload by up to 0.7 µm, seven of Δb's 1σ here): too large; an estimate that read the
    truth would be near 0: too small."""
    z2: dict[str, list[float]] = {}
    for seed in range(5):
        _, r, _ = ideal_runs.read(seed)
        for f in r["forks_before"] + r["forks_after"]:
            e, t, sd = f["estimated"], f["true"], f["estimated"]["predicted_1sigma"]
            for k in ("alpha_deg", "gamma_deg", "da_mm", "db_mm", "dc_mm"):
                z2.setdefault(k, []).append(((e[k] - t[k]) / sd[k]) ** 2)
        assert all(f["moved_after_reading_um"] < 5.0 for f in r["forks_after"])
    means = {k: float(np.mean(v)) for k, v in z2.items()}
    assert all(len(v) == 30 for v in z2.values())
    assert all(1 / 3 < m < 3 for m in means.values()), means


def test_pose_paths_sample_ruckig_bit_for_bit():
    """The vectorised sampling of a ruckig trajectory returns what ruckig's own `at_time`
    returns, to the bit, at every millisecond and at the end (where it holds the final state),
    for phase-synchronised 6-DOF moves of many sizes; a braking start goes through `at_time`."""
    from ruckig import InputParameter, Ruckig, Synchronization, Trajectory

    from twin.controllers.hexapod.motion import states_at

    rng = np.random.default_rng(7)
    for _ in range(12):
        inp = InputParameter(6)
        start = rng.normal(size=6)
        inp.current_position = start.tolist()
        inp.target_position = (start + rng.normal(size=6) * rng.uniform(1e-6, 0.1)).tolist()
        inp.max_velocity, inp.max_acceleration = rng.uniform(0.01, 1, 6).tolist(), rng.uniform(0.01, 1, 6).tolist()
        inp.max_jerk = rng.uniform(0.1, 5, 6).tolist()
        inp.synchronization = Synchronization.Phase
        traj = Trajectory(6)
        Ruckig(6).calculate(inp, traj)
        t = np.clip(np.append(np.arange(0.0, traj.duration + 1e-3, 1e-3), traj.duration), 0.0, traj.duration)
        ref = np.array([traj.at_time(x)[:2] for x in t.tolist()])
        pos, vel = states_at(traj, t)
        assert np.array_equal(pos, ref[:, 0]) and np.array_equal(vel, ref[:, 1])
    inp.current_velocity = (10 * np.array(inp.max_velocity)).tolist()   # beyond its limit: ruckig brakes first
    Ruckig(6).calculate(inp, traj)
    assert traj.profiles[0][0].brake.duration > 0
    t = np.linspace(0.0, traj.duration, 500)
    pos, vel = states_at(traj, t)
    assert np.array_equal(pos, np.array([traj.at_time(x)[0] for x in t.tolist()]))


def test_the_papers_re_measurement_recovers_the_truth_through_a_perfect_igps(docked_run):
    """The paper's evaluation after the local stage infers the evaluation and reference points
    (which carry no receivers) from the design model fitted to the part's receivers. With the
    iGPS perfect and the part as rigid as designed, that inference is the truth itself, to
    1e-9 mm, though the docking is not (the lugs as machined, the hexapod, the AGV, the
    plungers and cameras stay on); with the instruments' noise on (the ideal runs) it is not."""
    from twin.jobs import for_scenario
    from twin.jobs.dock.run import run_dock
    from twin.scenario import load_scenario

    sources = {s.name: s for s in for_scenario("dock").budget().SOURCES}
    off = {k: v for name in ("igps_noise", "igps_field", "igps_calibration", "receiver_nests", "thermal", "bending")
           for k, v in sources[name].off.items()}
    r = run_dock(load_scenario(DEFAULT, off), seed=5)
    assert r.status == "docked", r.reason
    true, rm = r.stages[-1].true, r.stages[-1].remeasured
    assert true["position_error_mm"] > 0.05   # a docking with errors of its own
    for key in ("position_error_mm", "dP_A_mm", "dP_E_mm", "dP_R_mm", "deviation_range_mm"):
        assert rm[key] == pytest.approx(true[key], abs=1e-9), key
    assert rm["angle_error_deg"] == pytest.approx(true["angle_error_deg"], abs=1e-9)
    _, report, _ = docked_run
    final = report["stages"][-1]
    assert abs(final["remeasured"]["position_error_mm"] - final["true"]["position_error_mm"]) > 1e-3
    # the points measured each carry the iGPS's errors too (two-sided with the perfect-iGPS test)
    assert abs(final["remeasured_points"]["position_error_mm"] - final["true"]["position_error_mm"]) > 1e-3


def test_the_first_line_is_the_verdict(dock_runs):
    """Issue 40: report.md said "status: docked" below its tables while its headline said no pin
    would go in. Its first line now says both, as the terminal's does, in one short sentence
    each; the verdict is the truth's (every pin in and every KC in tolerance) and agrees with
    the report's own figures."""
    _, r, out = dock_runs.read(0)
    so = r["sign_off"]
    md = (out / "report.md").read_text().splitlines()
    first = md[2].strip("*")
    accepted = so["joints_in"] == so["joints"] and so["kc"]["in_tolerance"]
    assert first.startswith("Docked. Sign-off: " + ("accepted" if accepted else "rejected"))
    assert f"{so['joints_in']} of {so['joints']} pins would go in" in first
    assert f"worst KC {so['kc']['worst_mm']:.3f} mm" in first
    assert len(first) <= 160 and first.count(". ") <= 2


def test_one_unit_family_for_lengths_and_angles(dock_runs):
    """Issue 40: units changed from table to figure to command (mm and ° in tables, µm and m°
    in the figures, µm and µrad in `hexapod-check`) and a zero requirement read "gap ≥ 0.000
    mm". report.md now gives every length in mm and every angle in degrees (report.json's
    keys name their own), and a requirement of no contact says so."""
    _, r, out = dock_runs.read(0)
    md = (out / "report.md").read_text()
    for other in ("µm", "µrad", "m°"):
        assert other not in md, other
    assert r["requirement"]["gap_mm"] == 0.0 and "gap ≥ 0.000" not in r["requirement"]["text"]
    assert "clear of its ear" in r["requirement"]["text"]


def test_the_evaluation_points_measured_as_the_paper_measures_them(tmp_path):
    """Issue 41: the paper re-measures the reference and the evaluation points (§4); the twin
    extrapolated a fit of the 0.4 m receiver cluster up to 4 m. With the iGPS perfect (no
    noise, no field, calibrated exactly) the points measured each give the truth's ΔP and Δθ
    (the same points, where the part is), and both kinds of figure are written, labelled."""
    from twin.front.cli import main as cli

    s = tmp_path / "perfect_igps.toml"
    s.write_text(f'base = "{IDEAL}"\n[igps]\nangle_noise_arcsec = 0.0\nfield_arcsec = 0.0\n'
                 'calibration_position_error_mm = 0.0\ncalibration_angle_error_arcsec = 0.0\n')
    assert cli(["dock", str(s), "--out", str(tmp_path / "out"), "--no-record"]) == 0
    r = json.loads((tmp_path / "out" / "report.json").read_text())
    last = r["stages"][-1]
    points, true = last["remeasured_points"], last["true"]
    assert points["sweeps"] == 1 and "remeasured" in last
    assert points["position_error_mm"] == pytest.approx(true["position_error_mm"], abs=2e-3)
    assert points["dP_E_mm"] == pytest.approx(true["dP_E_mm"], abs=2e-3)
    assert points["d_lambda_deg"] == pytest.approx(true["d_lambda_deg"], abs=2e-4)
    doc = (tmp_path / "out" / "report.md").read_text()
    assert "each point measured" in doc and "extrapolated (not the paper's)" in doc
