"""`twin design` (issue 25): the chain's prediction against the world it linearises, drawn and
run nonlinearly; the search against an exhaustive one; infeasible layouts refused with their
reason; a design overlay that re-loads and docks."""

import itertools

import numpy as np
import pytest

from conftest import DEFAULT, IDEAL
from twin.kernel.errors import TwinError
from twin.scenario import load_scenario, parse_scenario


@pytest.fixture(scope="module")
def chain_setup(default_scenario):
    """The default cell's chain as `predict` builds it, with everything needed to redo it by hand."""
    from twin.jobs.dock import predict
    from twin.jobs.dock.design import dock_design
    from twin.jobs.dock.local_stage import paper_estimator
    from twin.solvers import chain

    s = default_scenario
    v = predict.view(s)
    dd = dock_design(s, v.layout)
    jd = dd.joint_design(v.tx, v.Ks, v.T_world_cams)
    X = dd.T_world_target
    obs = chain.nominal_observations(jd, v.seen, X, np.eye(4))
    est = paper_estimator(jd, dd, s.dock)
    ch = chain.linearise(est, jd, obs, X, dd.lug, dd.requirement)
    return dict(dd=dd, jd=jd, X=X, obs=obs, est=est, ch=ch, pred=chain.predict(ch, dd.features.evaluation))


def test_the_predicted_p95s_are_those_of_the_world_the_chain_linearises(chain_setup):
    """300 draws of every source the joint model holds, the observations its forward model makes
    of them (exact, not linearised), the paper's estimator run on them, the part moved by its
    estimate's inverse, the lugs in their forks and the floor's hole-on-hole fit solved anew: the
    sample p95s bracket the chain's prediction (within the p95's order-statistics interval), both
    ways — a source lost from the chain, or a sign wrong (the lugs' machining enters both the
    readings and the joints), would put it outside."""
    from twin.solvers import floor, joints, plane_angles
    from twin.solvers.joint import observation_vector, observations_from
    from twin.solvers.joint_model import Problem
    from twin.solvers.uncertainty import pose_log
    from twin.studies.montecarlo import percentile_ci
    from twin.kernel.transforms import inv_T, make_T, transform_points

    c = chain_setup
    dd, jd, pred = c["dd"], c["jd"], c["pred"]
    pb = Problem(c["obs"], jd, c["X"], np.eye(4))
    y0, sig, _ = observation_vector(pb)
    rng = np.random.default_rng(7)
    kc = dd.features.evaluation
    T_forks = np.array([make_T(p=o) for o in pb.origins])
    worst, worst_floor, kcs = [], [], []
    for _ in range(300):
        z = np.zeros(pb.n)
        z[12:][pb.free_prior] = rng.standard_normal(int(pb.free_prior.sum())) * pb.prior_sigma[pb.free_prior]
        y = y0 + sig * pb.residuals(z)[:pb.n_obs_rows] + sig * rng.standard_normal(len(y0))
        E_final = inv_T(c["est"](observations_from(pb, y)))       # the stage undoes its estimate
        z[6:12] = pose_log(E_final)
        R, cen = pb.lugs_in_forks(z[None])
        figs = [joints.figures(cen[0, k], *plane_angles.normal_angles(R[0, k]), dd.lug) for k in range(3)]
        worst.append(max(max(f["coaxiality"]) for f in figs))
        lugs = np.array([Tf @ make_T(R[0, k], cen[0, k]) for k, Tf in enumerate(T_forks)])
        hole = floor.hole_on_hole(floor.Setting(np.eye(4), lugs, T_forks, kc, kc, dd.lug, dd.requirement))[1]
        worst_floor.append(max(max(j["coaxiality"]) for j in hole.joints))
        kcs.append(np.linalg.norm(transform_points(E_final, kc) - kc, axis=1).max())
    for samples, predicted in ((worst, pred.worst_coaxiality), (worst_floor, pred.floor_worst_coaxiality),
                               (kcs, pred.worst_kc)):
        lo, hi = percentile_ci(np.array(samples), 0.95)
        assert lo <= predicted <= hi, (lo, predicted, hi)


def test_the_tilt_from_the_centres_is_predicted_to_halve_the_worst_coaxiality(default_scenario):
    """The prediction sees the lever the issue names: the faces' 0.007° over the outer lugs'
    0.7 m. (The simulated gain, 0.204 → 0.091 mm over 40 common-seed trials, is in the note.)"""
    from twin.jobs.dock.predict import predict

    faces = predict(default_scenario).predicted
    centres = predict(load_scenario(DEFAULT, {"dock.tilt_source": "centres"})).predicted
    assert centres.worst_coaxiality < 0.6 * faces.worst_coaxiality
    # the floor is the parts': the docking that reaches it does not move it (up to the finite differences)
    assert centres.floor_worst_coaxiality == pytest.approx(faces.floor_worst_coaxiality, rel=1e-4)
    assert centres.worst_coaxiality > centres.floor_worst_coaxiality   # the cameras still cost something


def test_the_search_finds_the_best_of_a_small_discrete_set():
    """16 layouts (one of them infeasible: the camera's window cannot hold the rim at 130 mm),
    scored exhaustively; differential evolution over the same choices returns the best."""
    from twin.studies.design.search import INFEASIBLE, Objective, optimise
    from twin.studies.design.variables import parse

    vary = ["dock.tilt_source=faces,centres", "dock.pitch_source=igps,centres",
            "forks.camera_distance_mm=130,150,170,190"]
    variables = parse(vary, str(DEFAULT))
    f = Objective(str(DEFAULT), variables, "worst_coaxiality", 2)
    scores = {}
    for combo in itertools.product(*(v.choices for v in variables)):
        e = f.evaluate(dict(zip([v.key for v in variables], combo)))
        scores[combo] = e.objective
        if combo[2] == 130.0:
            assert e.objective >= INFEASIBLE and "camera" in e.violations[0]
    best = min(scores, key=scores.get)
    res = optimise(f, 60, np.random.default_rng(3))
    assert tuple(f.values(res["x"]).values()) == best
    assert res["fun"] == pytest.approx(scores[best])


# the second transmitter 90 m away, out of its 40 m range: every receiver has one at most
ONE_TRANSMITTER = f'''base = "{DEFAULT}"
[igps]
[[igps.transmitters]]
position_m = [-5.5, -4.5, 4.0]
yaw_deg = 30.0
[[igps.transmitters]]
position_m = [90.0, 0.0, 4.0]
yaw_deg = 180.0
'''


def test_a_receiver_seen_by_one_transmitter_is_refused_with_the_reason(tmp_path):
    from twin.front.cli import main
    from twin.jobs.dock.predict import predict

    path = tmp_path / "one_transmitter.toml"
    path.write_text(ONE_TRANSMITTER)
    p = predict(load_scenario(path))
    assert p.predicted is None
    assert any("seen by 1 transmitter(s) (igps1), fewer than 2" in v or "seen by 0" in v for v in p.violations)
    with pytest.raises(TwinError, match="infeasible: receiver P_"):
        from twin.studies.design.run import run_design
        run_design(str(path), vary=["dock.tilt_source=faces,centres"], out=tmp_path / "d", evaluations=5)
    assert main(["design", str(path), "--vary", "dock.tilt_source=faces,centres", "--out", str(tmp_path / "d")]) == 2


def test_line_of_sight_is_cast_in_the_composed_model(default_scenario):
    """A wall between the cell and the two western transmitters takes exactly those two out of
    every receiver's set, and keeps the others."""
    from twin.jobs.dock.predict import view

    base = view(default_scenario).seen
    text = f'''base = "{DEFAULT}"
[[obstacles]]
name = "wall"
position_m = [-4.5, 0.0, 3.0]
half_size_m = [0.05, 6.0, 3.0]
'''
    walled = view(parse_scenario(text, source=str(DEFAULT.parent / "walled.toml"))).seen
    for body in ("fixture", "part"):
        for r, txs in base[body].items():
            assert set(walled[body][r]) == set(txs) - {"igps1", "igps2"}, r
    assert any({"igps1", "igps2"} & set(t) for t in base["part"].values())


def test_bad_variables_are_one_clear_line(tmp_path):
    from conftest import ROOT
    from twin.studies.design.run import run_design
    from twin.studies.design.variables import parse

    with pytest.raises(TwinError, match="not a docking scenario"):
        run_design(str(ROOT / "scenarios" / "aileron_inspection.toml"), vary=["x=1:2"], out=tmp_path)

    for spec, match in (("dock.tilt_source", "expected KEY=LO:HI"), ("dock.nothing=1:2", "no such key"),
                        ("forks.camera_distance_mm=200:80", "LO must be below HI"),
                        ("dock.local_igps_sweeps=1.5:9", "integer bounds"), ("part.lug_yz_m=0:1", "an array"),
                        ("forks.receivers_m[2]=[1,2,3]|[1,2]", "at least two arrays of 3"),
                        ("dock.pitch_source=igps", "at least two choices")):
        with pytest.raises(TwinError, match=match):
            parse([spec], str(DEFAULT))


def test_indexed_scenario_keys_set_one_number_of_an_array():
    s = load_scenario(DEFAULT, {"igps.transmitters[2].position_m[2]": 5.0, "part.lug_yz_m[1][1]": 1.45})
    assert s.igps.transmitters[2].position_m[2] == 5.0 and s.igps.transmitters[1].position_m[2] == 4.2
    assert s.part.lug_yz_m[1][1] == 1.45 and s.part.lug_yz_m[0][1] == 1.2
    for key in ("igps.transmitters[9].position_m[2]", "part.lug_yz_m[1][5]", "dock[0]"):
        with pytest.raises(TwinError, match="cannot set"):
            load_scenario(DEFAULT, {key: 1.0})


def test_a_design_overlay_reloads_and_docks(tmp_path):
    """Only the changed keys, `base =` relative to where it is written; it loads to the design's
    values and docks."""
    import tomllib

    from twin.studies.design.overlay import overlay
    from twin.jobs.dock.run import run_dock

    values = {"dock.tilt_source": "centres", "forks.camera_distance_mm": 160.0}
    (tmp_path / "d").mkdir()
    path = tmp_path / "d" / "design.toml"
    path.write_text(overlay(str(DEFAULT), values, path.parent, "designed", "a test"))
    raw = tomllib.loads(path.read_text())
    assert set(raw) == {"name", "base", "dock", "forks"} and raw["dock"] == {"tilt_source": "centres"}
    s = load_scenario(path)
    assert s.dock.tilt_source == "centres" and s.forks.camera_distance_mm == 160.0
    report = run_dock(s, seed=13)
    assert report.status == "docked", report.reason


def test_the_committed_design_keeps_its_predicted_gain(default_scenario):
    """scenarios/designed_cell.toml (the part unchanged) is predicted to halve the worst joint's
    coaxiality at least and not to worsen the worst KC, as it was designed (`--hold worst_kc`)."""
    from conftest import ROOT
    from twin.jobs.dock.predict import predict

    base = predict(default_scenario).predicted
    s = load_scenario(ROOT / "scenarios" / "designed_cell.toml")
    assert s.part == default_scenario.part      # the part unchanged
    d = predict(s).predicted
    assert d.worst_coaxiality < 0.5 * base.worst_coaxiality
    assert d.worst_kc <= base.worst_kc


def test_a_gain_without_an_interval_is_untested_not_outside():
    """Too few paired trials for a bootstrap interval of a p95's difference: the prediction is
    neither inside nor outside; with enough trials it is judged against the interval."""
    from twin.studies.design.run import gains
    from twin.studies.design.validate import METRICS

    key = METRICS["worst_coaxiality_p95_mm"]
    rng = np.random.default_rng(3)
    rows = lambda n, v: [{"index": i, "status": "docked", key: v + 0.001 * i + rng.normal(0.0, 0.005),  # noqa: E731
                          METRICS["worst_kc_p95_mm"]: v} for i in range(n)]
    pred = lambda c: {"prediction": {"worst_coaxiality_p95_mm": c, "worst_kc_p95_mm": 0.5}}  # noqa: E731
    result = {"base": pred(0.20), "design": pred(0.10)}
    few = gains({"base": rows(6, 0.2), "design": rows(6, 0.1)}, result, 1)
    assert [g["inside"] for g in few] == [None, None]
    many = gains({"base": rows(40, 0.2), "design": rows(40, 0.1)}, result, 1)
    coax = next(g for g in many if g["figure"] == "worst joint's coaxiality")
    assert coax["ci95"][0] < -0.1 < coax["ci95"][1] and coax["inside"] is True


def test_a_layout_that_changed_gets_a_validation_study_of_its_own(tmp_path):
    """A design run again into the same directory resumes the study of a layout it already
    studied, and a design.toml that now says something else is not resumed into it (its trials
    would mix two layouts): it gets its own, and the first one stays as measured."""
    from twin.studies.design.validate import study

    layout, studies = tmp_path / "design.toml", tmp_path / "studies"
    first = f'base = "{IDEAL}"\n'
    layout.write_text(first)
    assert len(study(layout, 1, 0, studies, "design", 1)) == 1
    layout.write_text(first + "[dock]\nmax_iterations = 4\n")
    assert len(study(layout, 1, 0, studies, "design", 1)) == 1
    dirs = sorted(p.name for p in studies.iterdir())
    assert len(dirs) == 2 and all(d.startswith("design-") for d in dirs)
    layout.write_text(first)
    assert len(study(layout, 1, 0, studies, "design", 1)) == 1     # resumed: nothing ran again
    assert sorted(p.name for p in studies.iterdir()) == dirs
    assert all(len((studies / d / "trials.jsonl").read_text().splitlines()) == 1 for d in dirs)
