"""The joint estimator in the closed loop (`dock.estimator = "joint"`, scenarios/joint_docking.toml)."""

from __future__ import annotations

import json

from scipy.stats import chi2

from conftest import ROOT
from twin.front.cli import main

JOINT = ROOT / "scenarios" / "joint_docking.toml"


def test_the_joint_estimate_docks_with_a_consistent_covariance(tmp_path):
    """Seed 0 docks; every local stage carries the joint's own covariance, and the estimate's
    actual error (from MuJoCo's truth) is consistent with it: NEES below χ²₆'s 99.9 % point,
    and above its 0.1 % point — a covariance grown to hide an error fails as well."""
    out = tmp_path / "joint"
    assert main(["dock", str(JOINT), "--seed", "0", "--out", str(out), "--no-record"]) == 0
    r = json.loads((out / "report.json").read_text())
    local = [st for st in r["stages"] if st["name"].startswith("local")]
    assert r["status"] == "docked" and len(local) >= 2
    lo, hi = chi2.ppf([0.001, 0.999], 6)
    for st in local:
        assert lo < st["estimate_error"]["nees"] < hi, (st["name"], st["estimate_error"])
        assert st["predicted"]["position_error_95_mm"] > st["predicted"]["position_error_1sigma_mm"] > 0


def test_the_joint_estimate_needs_the_measured_fixture(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(f'base = "{JOINT}"\nname = "bad"\n[dock]\nfixture_reference = "design"\n')
    assert main(["info", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "dock.estimator" in err and "fixture_reference" in err


def test_after_a_move_the_correction_is_tested_against_twice_the_repeatability(tmp_path):
    """Trial 17 of the seed-13 joint study: after each compensation the pose carries the last
    measurement's noise and the new measurement adds its own, so the correction left scatters
    with twice the measurement's repeatability; tested against once, it looked significant
    (d² 13–25) for 5 iterations while never shrinking, and the run ended unconverged."""
    out = tmp_path / "twice"
    assert main(["dock", str(JOINT), "--seed", "2309068628802121443", "--out", str(out), "--no-record"]) == 0
    r = json.loads((out / "report.json").read_text())
    assert r["status"] == "docked" and "twice the measurement's repeatability" in r["reason"], r["reason"]


def test_the_loop_stops_when_the_correction_left_is_its_own_noise(tmp_path):
    """Trial 9 of the seed-14 study: the joint's pose repeats to ~15 µm, above the 10 µm
    tolerance, so the loop would chase its noise to the iteration limit; it stops once the
    correction left is not significant against what a new measurement redraws."""
    import re

    out = tmp_path / "noise"
    assert main(["dock", str(JOINT), "--seed", "4713589133701513242", "--out", str(out), "--no-record"]) == 0
    r = json.loads((out / "report.json").read_text())
    m = re.search(r"the correction left, ([\d.]+) mm / [\d.]+°, is inside (twice )?the measurement's repeatability"
                  r"(, after a move)? \(d² = ([\d.]+) ≤ 12.6\)", r["reason"] or "")
    assert r["status"] == "docked" and m, r["reason"]
    assert float(m.group(1)) > 0.01 and float(m.group(4)) <= chi2.ppf(0.95, 6)
