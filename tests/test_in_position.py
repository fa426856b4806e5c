"""Holds that end in position (twin/jobs/dock/in_position.py, issue 26): the cell moves on when
its own signals say so, a hold that never gets there is a named fault, and the measurements
draw the same noise as with fixed holds (the watches read from a stream of their own)."""

from __future__ import annotations

import numpy as np

from twin.jobs.dock.report import DOCKED, STOPPED
from twin.jobs.dock.run import run_dock
from twin.scenario import load_scenario

DOCK = "scenarios/fork_lug_docking.toml"
SEED = 4


def test_in_position_holds_dock_in_less_simulated_time_with_the_same_draws():
    fixed = run_dock(load_scenario(DOCK), seed=SEED)
    signals = run_dock(load_scenario("scenarios/in_position_docking.toml"), seed=SEED)
    assert fixed.status == signals.status == DOCKED
    held = {w for w, _ in signals.holds}
    assert held == {"after parking", "after a global move", "after the plungers' release", "after a compensation"}
    # the legs are in position within their dwell after a global move; the AGV needs longer
    # than the dwell (it rocks on its wheels after parking), and less than the fixed 2.5 s
    moves = [t for w, t in signals.holds if w == "after a global move"]
    parked = [t for w, t in signals.holds if w == "after parking"][0]
    assert max(moves) < 0.2 and 0.5 < parked < 2.5
    assert signals.sim_time < fixed.sim_time - 3.0
    # the first measurement is taken at another moment but draws the same iGPS noise: its
    # estimate is the fixed run's within the part's motion in between (µm), not within the
    # noise (tens of µm)
    a, b = fixed.stages[0], signals.stages[0]
    assert a.name == b.name == "initial"
    assert abs(a.estimated["position_error_mm"] - b.estimated["position_error_mm"]) < 0.005
    assert abs(a.true["position_error_mm"] - b.true["position_error_mm"]) < 0.005
    assert fixed.holds == [] and "in_position_holds" not in fixed.as_dict()


def test_a_hold_that_never_gets_in_position_is_a_named_fault():
    s = load_scenario("scenarios/in_position_docking.toml", {"in_position.legs_window_um": 1e-6,
                                                               "in_position.timeout_s": 0.3})
    r = run_dock(s, seed=SEED)
    assert r.status == STOPPED
    assert "not in position after parking" in r.reason and "legs" in r.reason and "timeout_s" in r.reason
    assert np.isclose(r.sim_time, 0.3, atol=0.05)
