"""`twin calibrate` (issue 43): the factors a cell's run logs observe, recovered with intervals
that cover (simulation-based calibration on synthetic logs of known truth), a planted bug that
the same check catches, a world off its datasheets recovered in full physics, and the refusals."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from twin.kernel.errors import DataError, TwinError
from twin.kernel.transforms import ARCSEC
from twin.scenario import load_scenario
from twin.studies.calibrate.posterior import PRIOR, factor
from twin.studies.calibrate.repeats import scatter

DEFAULT = Path(__file__).resolve().parents[1] / "scenarios" / "fork_lug_docking.toml"
SIGMA = 2.0 * ARCSEC   # the default's stated iGPS angle noise


def synthetic_log(rng, f: float, sets: int = 8, repeats: int = 20) -> list[dict]:
    """Records as a docking logs them: sets of iGPS sweeps 25 ms apart of a part held still (a
    fixed direction per transmitter and receiver, its field included), a move between sets, and
    single readings elsewhere that repeat nothing; the white noise is f × the stated 1σ."""
    out, t = [], 0.0
    for k in range(sets):
        base = rng.uniform(-1, 1, (4, 6, 2))   # each pair's direction (with its fixed field)
        for _ in range(repeats):
            for tx in range(4):
                for rx in range(6):
                    out.append({"record": "reading", "t_s": t, "instrument": f"igps{tx + 1}", "target": f"P_A{rx + 1}",
                                "quantities": ["azimuth_rad", "elevation_rad"],
                                "value": list(base[tx, rx] + rng.normal(0.0, f * SIGMA, 2)), "fault": None})
            t += 0.025
        out.append({"record": "command", "t_s": t, "kind": "move"})
        out.append({"record": "reading", "t_s": t + 1.0, "instrument": "igps1", "target": "P_A1",
                    "quantities": ["azimuth_rad", "elevation_rad"], "value": [0.3, 0.1], "fault": None})
        t += 5.0
    return out


def pit(told_sigma: float, worlds: int = 300, seed: int = 7) -> np.ndarray:
    """Each hidden world's true factor (drawn from the prior) under its posterior's CDF."""
    rng = np.random.default_rng(seed)
    u = np.empty(worlds)
    for w in range(worlds):
        f = float(np.exp(rng.uniform(*np.log(PRIOR))))
        u[w] = factor(scatter(synthetic_log(rng, f, sets=2), r"igps\d+", 0.03), told_sigma).at(f)
    return u


def test_the_factor_is_calibrated_over_worlds_drawn_from_its_prior():
    """SBC (Talts et al. 2018): the true factor's posterior CDF value is uniform; the 95 %
    intervals cover 95 ± 3 % (too narrow or too wide fails)."""
    u = pit(SIGMA)
    assert stats.kstest(u, "uniform").pvalue > 0.01
    covered = np.mean((u > 0.025) & (u < 0.975))
    assert 0.92 <= covered <= 0.98


def test_a_calibration_told_the_wrong_stated_magnitude_fails_the_same_check():
    u = pit(1.1 * SIGMA)   # the datasheet it is told is 10 % off the one the world was drawn at
    assert stats.kstest(u, "uniform").pvalue < 1e-6


def test_sets_end_at_a_move_a_gap_and_a_fault_and_lose_their_drift():
    """Three equally spaced repeats x1, x2, x3 leave (x1 − 2 x2 + x3)² / 6 about their line."""
    rec = lambda t, v, who="igps1": {"record": "reading", "t_s": t, "instrument": who,  # noqa: E731
                                     "target": "P_A1", "quantities": ["azimuth_rad"],
                                     "value": None if v is None else [v], "fault": None}
    records = [rec(0.0, 1.0), rec(0.025, 4.0), rec(0.05, 4.0), {"record": "command", "t_s": 0.06, "kind": "move"},
               rec(0.1, 10.0), rec(0.125, 11.0), rec(0.15, 12.0),                   # a pure drift: nothing left
               rec(0.3, 50.0), rec(0.31, 0.0, "igps2"), rec(0.325, 52.0), rec(0.35, 51.0),  # another's reading
               rec(0.375, None), rec(0.4, 0.0), rec(0.425, 9.0)]   # a fault ends the set; two: no scatter
    s = scatter(records, r"igps\d+", 0.03)
    assert (s.sets, s.dof) == (3, 3)
    assert s.squares == pytest.approx(9.0 / 6 + 0.0 + 9.0 / 6)
    assert scatter(records, r"igps\d+", 0.03, min_repeats=4).dof == 0   # reads broken off: none counted
    assert scatter(records, r"fork\d+_plunger\d+", 0.03).dof == 0


@pytest.fixture(scope="module")
def off_datasheet(tmp_path_factory):
    """A docking in a world whose iGPS noise is twice, and plungers half, their datasheets'."""
    from twin.jobs.dock.run import run_dock

    tmp = tmp_path_factory.mktemp("calibrate")
    world = tmp / "world.toml"
    world.write_text(f'name = "world"\nbase = "{DEFAULT}"\n\n[actual]\nigps_noise = 2.0\nplungers = 0.5\n')
    run_dock(load_scenario(world), seed=3, log=tmp / "runlog.jsonl")
    return tmp


def test_a_world_off_its_datasheet_is_learned_from_one_run_log(off_datasheet):
    from twin.studies.calibrate.run import calibrate

    from twin.jobs.dock.actual import actual

    world = off_datasheet / "world.toml"
    r = calibrate(str(world), [str(off_datasheet / "runlog.jsonl")], off_datasheet / "out")
    noise, plungers = r["learned"]["igps_noise"]["factor"], r["learned"]["plungers"]["factor"]
    assert noise["lo95"] < 2.0 < noise["hi95"] and noise["lo95"] > 1.5
    assert plungers["lo95"] < 0.5 < plungers["hi95"] and plungers["hi95"] < 0.8
    assert "igps_field" in {n["source"] for n in r["not_learned"]}
    over = load_scenario(off_datasheet / "out" / "calibrated.toml")
    assert over.igps.angle_noise_arcsec == pytest.approx(2.0 * noise["median"])
    assert over.plungers.noise_um == pytest.approx(plungers["median"])
    # the twin's hidden world stays the one the log came from: its ratio rescaled
    assert over.actual.igps_noise == pytest.approx(2.0 / noise["median"])
    assert actual(over).igps.angle_noise_arcsec == pytest.approx(actual(load_scenario(world)).igps.angle_noise_arcsec)
    assert actual(over).plungers.noise_um == pytest.approx(0.5)
    assert (off_datasheet / "out" / "report.md").read_text().count("| igps_noise |") == 1
    assert (off_datasheet / "out" / "factors.png").stat().st_size > 10_000


def test_logs_of_another_cell_or_a_bad_log_are_refused(off_datasheet, tmp_path, capsys):
    from twin.front.cli import main
    from twin.studies.calibrate.run import calibrate

    other = DEFAULT.with_name("ideal.toml")
    with pytest.raises(TwinError, match="not of .*ideal.toml.*calibrated from its own logs"):
        calibrate(str(other), [str(off_datasheet / "runlog.jsonl")])
    with pytest.raises(TwinError, match="not of .*fork_lug_docking.toml"):   # its world's file, not its base
        calibrate(str(DEFAULT), [str(off_datasheet / "runlog.jsonl")])
    bad = tmp_path / "cut.jsonl"
    lines = (off_datasheet / "runlog.jsonl").read_text().splitlines()
    bad.write_text("\n".join([lines[0], lines[1][: len(lines[1]) // 2]]) + "\n")
    world = str(off_datasheet / "world.toml")
    with pytest.raises(DataError, match="row 2: not a JSON object"):
        calibrate(world, [str(bad)])
    assert main(["calibrate", world, str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cut.jsonl, row 2" in err[0]
