"""Variance components (twin.solvers.variance_components) recover known factors on synthetic
adjustments, say when they cannot, and make the joint estimator honest when a datasheet is
wrong (issue 27)."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

from twin.solvers import joint, variance_components as vc

sys.path.insert(0, str(Path(__file__).parent))
from test_joint import Cell  # noqa: E402  (the synthetic docking cell, observed by independent geometry)

FACTORS = (0.5, 1.0, 2.0, 4.0)
ROWS, PARAMS, DRAWS = 40, 8, 1000


def _linear(rng):
    """Four observation groups of 40 rows and a prior on each of 8 parameters, whitened."""
    J = np.vstack([rng.normal(size=(ROWS * len(FACTORS), PARAMS)), np.eye(PARAMS)])
    groups = {f"g{k}": np.arange(k * ROWS, (k + 1) * ROWS) for k in range(len(FACTORS))}
    sd = np.r_[np.repeat(np.sqrt(FACTORS), ROWS), np.ones(PARAMS)]
    return J, groups, sd


def test_known_factors_are_recovered_inside_their_intervals():
    """1000 draws with factors 0.5, 1, 2, 4: each interval holds its true factor in 95 ± 3 % of
    them — too wide an interval fails as surely as too narrow — and the mean is unbiased."""
    rng = np.random.default_rng(20261218)
    J, groups, sd = _linear(rng)
    hits, est = np.zeros(len(FACTORS)), np.zeros((DRAWS, len(FACTORS)))
    for d in range(DRAWS):
        y = rng.normal(size=len(sd)) * sd
        r = J @ np.linalg.lstsq(J, y, rcond=None)[0] - y
        comps = vc.estimate(J, r, groups)
        assert all(c.separable for c in comps)
        for k, (c, f) in enumerate(zip(comps, FACTORS)):
            hits[k] += c.interval_95[0] <= f <= c.interval_95[1]
            est[d, k] = c.factor
    assert np.all(np.abs(hits / DRAWS - 0.95) <= 0.03), hits / DRAWS
    se = est.std(axis=0) / np.sqrt(DRAWS)
    assert np.all(np.abs(est.mean(axis=0) - FACTORS) < 4 * se), est.mean(axis=0)


def test_the_global_test_rejects_at_its_level_and_flags_a_wrong_datasheet():
    rng = np.random.default_rng(5)
    J, groups, _ = _linear(rng)
    for scale, lo, hi in ((1.0, 0.02, 0.08), (1.5, 0.99, 1.0)):   # stated: 5 %; every σ 1.5×: always
        sd = np.r_[np.full(ROWS * len(FACTORS), scale), np.ones(PARAMS)]
        rejected = 0
        for _ in range(400):
            y = rng.normal(size=len(sd)) * sd
            r = J @ np.linalg.lstsq(J, y, rcond=None)[0] - y
            rejected += not vc.global_test(r, PARAMS).passed
        assert lo <= rejected / 400 <= hi, (scale, rejected)


def test_a_group_the_geometry_cannot_separate_is_reported_inseparable():
    """Rows that only fix their own parameters (no redundancy), and a group that is the exact
    copy of another's geometry and noise: neither has a factor, both say so."""
    rng = np.random.default_rng(3)
    A = rng.normal(size=(60, 4))
    J = np.zeros((60 + 3 + 4, 7))
    J[:60, :4] = A
    J[60:63, 4:7] = np.eye(3)   # three rows, three parameters of their own: nothing to compare
    J[63:, :4] = np.eye(4)
    y = rng.normal(size=len(J))
    r = y - J @ np.linalg.lstsq(J, y, rcond=None)[0]
    comps = {c.name: c for c in vc.estimate(J, r, {"many": np.arange(60), "alone": np.arange(60, 63)})}
    assert comps["many"].separable and not comps["alone"].separable
    assert comps["alone"].as_dict()["variance_factor"] is None and comps["alone"].dof < 1e-9
    # the joint cell: each camera's hole centre (2 rows) is absorbed by that camera's own
    # calibration (hand-eye, principal point), so the cameras' factor cannot be told
    cell = Cell()
    res = joint.solve(cell.observe(np.random.default_rng(1), nuisance=True), cell.design, *cell.guesses(),
                      with_components=True)
    by = {c.name: c for c in res.components}
    assert not by["cameras"].separable and not by["camera calibration"].separable
    assert all(by[f"iGPS angles, T{i}"].separable for i in range(1, 7))


def test_a_worse_igps_than_stated_widens_the_joint_prediction_and_is_named():
    """The world's iGPS angles at twice their stated 1σ (factor 4): the model's global test fails,
    without variance components good observations are named blunders, with them none is, every
    transmitter's interval holds 4, and the prediction grows by about the factor."""
    stated = Cell()
    s = stated.sigmas
    world = Cell(dataclasses.replace(s, angle_fixture=2 * s.angle_fixture, angle_part=2 * s.angle_part))
    rng = np.random.default_rng(11)
    held = 0
    for _ in range(3):
        obs = world.observe(rng, nuisance=True)
        plain = joint.solve(obs, stated.design, *stated.guesses())
        res = joint.solve(obs, stated.design, *stated.guesses(), with_components=True)
        assert not plain.global_test.passed and plain.blunders
        assert res.blunders == []
        tx = [c for c in res.components if c.name.startswith("iGPS angles")]
        held += sum(c.interval_95[0] <= 4.0 <= c.interval_95[1] for c in tx)
        assert all(c.as_dict()["worse_than_stated"] for c in tx)
        assert 2.0 < np.trace(res.cov) / np.trace(plain.cov) < 5.0
    assert held >= 16   # of 18 intervals (95 %: 17.1 expected)


def test_as_stated_the_factors_do_not_shrink_the_prediction():
    """A datasheet the readings do not question: the prediction with variance components is never
    narrower than without (a factor below 1 is reported, not applied)."""
    cell = Cell()
    res = joint.solve(cell.observe(np.random.default_rng(2), nuisance=True), cell.design, *cell.guesses(),
                      with_components=True)
    plain = joint.solve(cell.observe(np.random.default_rng(2), nuisance=True), cell.design, *cell.guesses())
    assert any(c.separable and c.factor < 1.0 for c in res.components)
    assert np.all(np.linalg.eigvalsh(res.cov - plain.cov) > -1e-12 * np.trace(plain.cov))
    assert joint.applied(res.components) == {c.name: max(c.factor, 1.0) for c in res.components if c.separable}


@pytest.mark.parametrize("bad", [{"a": np.array([0, 1])}, {}])
def test_groups_without_rows_or_none_at_all_are_fine(bad):
    rng = np.random.default_rng(0)
    J = rng.normal(size=(20, 3))
    r = rng.normal(size=20)
    comps = vc.estimate(J, r - J @ np.linalg.lstsq(J, r, rcond=None)[0], bad | {"empty": np.array([], int)})
    assert [c.name for c in comps] == [g for g in bad]
