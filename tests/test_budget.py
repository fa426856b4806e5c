"""`twin budget`: both methods recover the analytic shares of a synthetic linear model with
three sources of known variance, through the whole command (design, journal, analysis);
resume loses and repeats nothing; bad input is one line; one real docking budget runs."""

from __future__ import annotations

import collections
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from twin.studies import backends, budget, montecarlo as study
from twin.front.cli import main
from twin.jobs import for_scenario

DOCK = "scenarios/fork_lug_docking.toml"
#: Three of the docking sources, and three of its random streams, stand for the model's.
SOURCES = ("igps_field", "thermal", "bending")
STREAMS = ("igps", "as_built", "cameras")
SIGMA = {"igps_field": 1.0, "thermal": 2.0, "bending": 3.0, "igps": 1.0, "as_built": 2.0, "cameras": 3.0}
FLOOR = 0.5          # what stays with every source off: the control loop's own residual
METRICS = for_scenario("dock").budget().METRICS
#: The metrics whose shares are checked: every metric is the same linear model, so four check
#: the machinery, and each further one only adds a chance for a 95 % interval to miss (the
#: job's first four, the ones this test was written with; the draws of each metric do not
#: depend on how many follow it).
CHECKED = METRICS[:4]


def linear_trial(spec: study.TrialSpec) -> dict:
    """A synthetic job: each metric is |Σ σ_k z_k + FLOOR z_0| over 3-D normal draws, source k
    on unless its off keys are in the overrides (oat), z_k from its own redrawn stream (sobol)."""
    sources = {s.name: s for s in for_scenario("dock").budget().SOURCES}
    over = dict(spec.overrides)
    rng = np.random.default_rng(spec.seed)
    redraw = dict(spec.redraw)
    row = {"point": spec.point, "index": spec.index, "seed": spec.seed, "ok": True, "status": "docked"}
    for m, metric in enumerate(METRICS):
        v = FLOOR * rng.normal(size=3)
        if redraw:
            for k in STREAMS:
                v = v + SIGMA[k] * np.random.default_rng([redraw[k], m]).normal(size=3)
            row[metric] = float(v[0])   # sobol: a linear scalar (the indices of a variance)
        else:
            for k in SOURCES:
                z = rng.normal(size=3)
                if not all(key in over for key in sources[k].off):
                    v = v + SIGMA[k] * z
            row[metric] = float(np.linalg.norm(v))
    return row


@pytest.fixture
def synthetic(monkeypatch):
    monkeypatch.setattr(backends, "run_trial", linear_trial)   # where the local backend calls it


def _close(r: dict, key: str, truth: float) -> None:
    """The estimate's interval holds the truth, and is tight enough to tell the sources apart
    (the test fails if a source silently vanished or the interval became useless)."""
    lo, hi = r[f"{key}_ci"]
    assert lo <= truth <= hi, (r["source"], key, lo, truth, hi)
    assert hi - lo < 0.12, (r["source"], key, lo, hi)


#: The 95th percentile of the norm of a standard 3-D normal: √(χ²₃ at 0.95) = √7.8147.
CHI3_P95 = 2.79548


def _rms_p95(r: dict, which: str, variance: float) -> None:
    """The norm of a 3-D normal of this per-axis variance: RMS σ√3, p95 σ·CHI3_P95. Within 10 %
    (at 600 trials the p95's own standard error is 2.5 %, the RMS's 2 %); the settings differ by
    ≥ 20 % in σ, so the figure of a wrong setting fails."""
    sigma = math.sqrt(variance)
    assert r[f"rms_{which}"] == pytest.approx(sigma * math.sqrt(3), rel=0.1), (r["source"], which)
    assert r[f"p95_{which}"] == pytest.approx(sigma * CHI3_P95, rel=0.1), (r["source"], which)


def test_oat_recovers_the_shares_of_a_linear_model(synthetic, tmp_path):
    res = budget.run_budget(DOCK, method="oat", trials=600, seed=3, out=tmp_path, sources=list(SOURCES))
    total = sum(SIGMA[k] ** 2 for k in SOURCES)
    assert set(res["metrics"]) == set(METRICS)
    for metric in CHECKED:
        b = res["metrics"][metric]
        assert [r["source"] for r in b["sources"]] == ["bending", "thermal", "igps_field"]   # ranked
        for r in b["sources"]:
            _close(r, "share", SIGMA[r["source"]] ** 2 / total)
            _close(r, "total_share", SIGMA[r["source"]] ** 2 / total)
        # the floor and the whole: RMS of a 3-D normal is σ√3
        assert b["rms_none"] == pytest.approx(FLOOR * np.sqrt(3), rel=0.1)
        assert b["rms_all"] == pytest.approx(np.sqrt(3 * (total + FLOOR ** 2)), rel=0.1)
        for r in b["sources"]:   # what removing a source leaves, and what it alone gives
            _rms_p95(r, "without", total - SIGMA[r["source"]] ** 2 + FLOOR ** 2)
            _rms_p95(r, "only", SIGMA[r["source"]] ** 2 + FLOOR ** 2)
    assert all(res["metrics"][m]["adequate"] for m in CHECKED)
    assert (tmp_path / "budget.png").stat().st_size > 10_000
    lines = (tmp_path / "budget.csv").read_text().splitlines()
    assert len(lines) == 1 + len(METRICS) * len(SOURCES)


def test_sobol_recovers_the_shares_of_a_linear_model(synthetic, tmp_path):
    res = budget.run_budget(DOCK, method="sobol", trials=1024, seed=5, out=tmp_path, sources=list(STREAMS))
    total = sum(SIGMA[k] ** 2 for k in STREAMS) + FLOOR ** 2   # the floor is drawn per base sample
    for metric in METRICS:
        for r in res["metrics"][metric]["sources"]:
            truth = SIGMA[r["source"]] ** 2 / total
            # SALib's interval is a ±1.96σ bootstrap: the truth within two of them
            for key in ("share", "total_share"):
                lo, hi = r[f"{key}_ci"]
                assert abs(r[key] - truth) <= (hi - lo), (r["source"], key, r[key], truth, lo, hi)
                assert hi - lo < 0.15
    assert res["trials"] == 1024 and len((tmp_path / "trials.jsonl").read_text().splitlines()) == 1024 * 5
    assert all(b["adequate"] for b in res["metrics"].values())


def test_without_is_the_removal_half_of_oat(synthetic, tmp_path, capsys):
    """`--method without` runs all on, all off and each source alone off: 2 + k settings, not
    2 + 2k. Its settings are oat's, so with the same seed its totals, their intervals and what
    removing each source leaves equal oat's to the bit; it has no share alone, and ranks by
    the total."""
    oat = budget.run_budget(DOCK, method="oat", trials=40, seed=3, out=tmp_path / "oat", sources=list(SOURCES))
    assert main(["budget", DOCK, "--method", "without", "--trials", "40", "--sources", ",".join(SOURCES),
                 "--out", str(tmp_path / "w"), "--seed", "3"]) == 0
    res = json.loads((tmp_path / "w" / "budget.json").read_text())
    assert len((tmp_path / "w" / "trials.jsonl").read_text().splitlines()) == 40 * (2 + len(SOURCES))
    labels = [s["label"] for s in res["settings"]]
    assert labels[:2] == ["all", "none"] and sorted(labels[2:]) == sorted(f"without {k}" for k in SOURCES)
    for m in METRICS:
        theirs = {r["source"]: r for r in oat["metrics"][m]["sources"]}
        rows = res["metrics"][m]["sources"]
        assert [r["total_share"] for r in rows] == sorted((r["total_share"] for r in rows), reverse=True)
        for r in rows:
            assert r["share"] is None and r["share_ci"] is None and r["p95_only"] is None
            for k in ("total_share", "total_share_ci", "rms_without", "p95_without"):
                assert r[k] == theirs[r["source"]][k], (m, r["source"], k)
        assert res["metrics"][m]["rms_all"] == oat["metrics"][m]["rms_all"]
    out = capsys.readouterr().out
    assert "— without (oat's removal half), seed 3, 40 trials per setting, 5 settings" in out
    assert "p95 without" in out and "share %" not in out and "p95 alone" not in out
    lines = (tmp_path / "w" / "budget.csv").read_text().splitlines()
    assert len(lines) == 1 + len(METRICS) * len(SOURCES) and ",,," in lines[1]   # no share alone
    assert (tmp_path / "w" / "budget.png").stat().st_size > 10_000


def test_a_sobol_budget_too_small_to_mean_anything_says_so(synthetic, tmp_path, capsys):
    """At 4 base samples the indices' intervals span more than the shares themselves: the budget
    says so and names a base count (the rule's lower bound: 4 samples cannot say more); at 64
    it extrapolates from its intervals to a count that 1024, above, shows is enough."""
    assert main(["budget", DOCK, "--method", "sobol", "--trials", "4", "--sources", ",".join(STREAMS),
                 "--out", str(tmp_path), "--seed", "5"]) == 0
    res = json.loads((tmp_path / "budget.json").read_text())
    for b in res["metrics"].values():
        assert not b["adequate"] and b["widest_half_width"] > 0.1
        assert b["base_needed"] == budget.SOBOL_RULE_BASE and b["base_needed_is"] == "at least"
    assert "too few base samples for these intervals" in capsys.readouterr().out
    # at 64 the intervals are narrower and the N needed follows from them (1024 was enough above)
    res = budget.run_budget(DOCK, method="sobol", trials=64, seed=5, out=tmp_path / "b", sources=list(STREAMS))
    for b in res["metrics"].values():
        assert b["base_needed_is"] == "about" and 64 < b["base_needed"] <= 1024, b


def test_an_oat_budget_too_small_to_mean_anything_says_so(synthetic, tmp_path, capsys):
    """2 trials give a bootstrap of 3 distinct resamples, not an interval: the budget says so
    and names the least count with one (8); at 40 it extrapolates from its own widest interval
    to a count between 40 and the 600 that ranks the sources above."""
    assert math.comb(2 * 7 - 1, 7) < budget.RESAMPLES <= math.comb(2 * 8 - 1, 8) and budget.OAT_BOOTSTRAP_FROM == 8
    assert main(["budget", DOCK, "--method", "oat", "--trials", "2", "--sources", ",".join(SOURCES),
                 "--out", str(tmp_path), "--seed", "3"]) == 0
    res = json.loads((tmp_path / "budget.json").read_text())
    for b in res["metrics"].values():
        assert not b["adequate"] and b["base_needed"] == 8 and b["base_needed_is"] == "at least"
    out = capsys.readouterr().out
    assert "too few trials a setting for these intervals to rank anything" in out
    # each metric's figures at its unit's resolution (0.1 µm, 1e-5°), not to 4 significant digits
    heads = [line for line in out.splitlines() if ": RMS all on " in line]
    assert len(heads) == len(METRICS)
    for line in heads:
        d = 4 if line.split(":")[0].endswith("_mm") else 5
        assert re.fullmatch(rf"\S+: RMS all on \d+\.\d{{{d}}}, all off \d+\.\d{{{d}}}; p95 all on \d+\.\d{{{d}}}", line), line
    assert "at least --trials 8 reach ±10 (2 trials give a bootstrap of 3 distinct resamples)" in out
    res = budget.run_budget(DOCK, method="oat", trials=40, seed=3, out=tmp_path / "b", sources=list(SOURCES))
    for m in CHECKED:
        b = res["metrics"][m]
        assert not b["adequate"] and b["base_needed_is"] == "about" and 40 < b["base_needed"] <= 600, b


def test_a_killed_budget_resumes_without_loss_or_duplicates(synthetic, tmp_path):
    whole = budget.run_budget(DOCK, method="oat", trials=20, seed=7, out=tmp_path / "a", sources=list(SOURCES))
    journal = (tmp_path / "a" / "trials.jsonl").read_text().splitlines()
    cut = tmp_path / "b"
    cut.mkdir()
    (cut / "study.json").write_text((tmp_path / "a" / "study.json").read_text())
    # killed after 50 trials, in the middle of writing the 51st
    (cut / "trials.jsonl").write_text("\n".join(journal[:50]) + "\n" + journal[50][:17])
    resumed = budget.run_budget(DOCK, method="oat", trials=20, seed=7, out=cut, sources=list(SOURCES), resume=True)
    rows = [json.loads(x) for x in (cut / "trials.jsonl").read_text().splitlines()]
    assert len(rows) == len(journal) == 8 * 20
    assert len({(r["point"], r["index"]) for r in rows}) == len(rows)
    assert resumed["metrics"] == whole["metrics"]
    # more trials on resume: only the new indices run, the first 20 are kept
    more = budget.run_budget(DOCK, method="oat", trials=30, seed=7, out=cut, sources=list(SOURCES), resume=True)
    assert len((cut / "trials.jsonl").read_text().splitlines()) == 8 * 30 and more["metrics"] != whole["metrics"]
    with pytest.raises(budget.TwinError, match="different study"):
        budget.run_budget(DOCK, method="oat", trials=20, seed=8, out=cut, sources=list(SOURCES), resume=True)


@pytest.mark.parametrize("argv, message", [
    (["--trials", "1"], "--trials 1 is not valid"),
    (["--method", "sobol", "--trials", "6"], "power of 2"),
    (["--trials", "4", "--sources", "igps_field,gremlins"], "no source named 'gremlins'"),
    (["--trials", "4", "--method", "sobol", "--sources", "bending"], "needs at least one random stream"),
])
def test_bad_input_is_one_line(argv, message, tmp_path, capsys):
    assert main(["budget", DOCK, "--out", str(tmp_path), *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert not (tmp_path / "trials.jsonl").exists()   # nothing ran


def test_an_unknown_method_is_refused(tmp_path):
    assert main(["budget", DOCK, "--trials", "4", "--method", "morris", "--out", str(tmp_path)]) == 2


def test_a_docking_budget_runs_on_the_twin(tmp_path, capsys):
    """Two sources, 2 trials per setting, the real docking: the budget's settings really switch
    their sources (all off differs from all on) and the table names both."""
    code = main(["budget", DOCK, "--trials", "2", "--workers", "2", "--sources", "igps_field,receiver_nests",
                 "--out", str(tmp_path), "--seed", "2"])
    assert code == 0
    res = json.loads((tmp_path / "budget.json").read_text())
    rows = [json.loads(x) for x in (tmp_path / "trials.jsonl").read_text().splitlines()]
    assert len(rows) == 6 * 2 and all(r["ok"] for r in rows), [r.get("reason") for r in rows]
    for metric in ("global.true.position_error_mm", "final.true.position_error_mm"):
        b = res["metrics"][metric]
        assert b["rms_none"] < b["rms_all"]          # switched off, the two sources leave less error
        assert b["sources"][0]["source"] == "igps_field"   # the field outweighs the nests (0.13 vs 0.025 mm)
    out = capsys.readouterr().out
    assert "igps_field" in out and "receiver_nests" in out


def test_a_budget_with_a_bad_instrument_reports_its_failures(tmp_path, capsys):
    """The iGPS sweep noise at 40″: the collision watch stops every insertion where the noise is
    on. The budget says so per setting, with the reason, ranks the noise first by the failures
    it causes, and gives each metric over the trials that docked, labelled conditional — not a
    silent null."""
    bad = tmp_path / "noisy_igps.toml"
    bad.write_text(f'base = "{Path(DOCK).resolve()}"\n[igps]\nangle_noise_arcsec = 40.0\n')
    out = tmp_path / "b"
    assert main(["budget", str(bad), "--trials", "2", "--workers", "2", "--sources", "igps_noise,receiver_nests",
                 "--out", str(out), "--seed", "2"]) == 0
    res = json.loads((out / "budget.json").read_text())
    o = res["settings_outcome"]
    noisy = ("all", "only igps_noise", "without receiver_nests")
    for label in noisy:
        assert o[label]["failure_rate"] == 1.0 and "collision watch" in next(iter(o[label]["reasons"]))
    for label in ("none", "only receiver_nests", "without igps_noise"):
        assert o[label]["failure_rate"] == 0.0
        c = o[label]["conditional_on_docking"]["final.true.position_error_mm"]
        assert c["trials"] == 2 and 0.0 < c["p95"] < 1.0
    assert [r["source"] for r in res["failure_ranking"]] == ["igps_noise", "receiver_nests"]
    assert res["failure_ranking"][0]["failure_share_alone"] == 1.0
    assert res["paired_trials"] == 0 and all(v is None for v in res["metrics"].values())
    text = capsys.readouterr().out
    assert "failures per setting" in text and "conditional on docking" in text and "no shares" in text
    # each reason's first trial, named to be run again: the budget's setting is its --point
    only = o["only igps_noise"]
    assert sorted(only["first_failed"]) == sorted(only["reasons"]) and min(only["first_failed"].values()) == 0
    first = only["first_failed"][next(iter(only["reasons"]))]   # of the reason the table names
    assert f"(first: trial {first} --point {only['point']})" in text
    assert main(["trial", str(out), str(first), "--point", str(only["point"]), "--no-record"]) == 3
    again = capsys.readouterr().out
    assert "only igps_noise" in again and "collision watch" in again and "bit for bit" in again, again


def test_the_removal_half_ranks_failures_by_their_total():
    """Without the "only" settings a source's failure share alone is not known (None, not 0),
    and the ranking and the table go by the total: all on less without it."""
    from twin.reports.budget import _failures

    Source = collections.namedtuple("Source", "name")
    ok, bad = {"ok": True}, {"ok": False, "reason": "the collision watch stopped the run"}
    by = {"all": [bad, bad], "none": [ok, ok], "without a": [bad, ok], "without b": [ok, ok]}
    ranking = budget.failure_ranking([Source("a"), Source("b")], by)
    assert [(r["source"], r["failure_share_alone"], r["failure_share_total"]) for r in ranking] == [
        ("b", None, 1.0), ("a", None, 0.5)]
    lines = _failures({"failure_ranking": ranking}, {})
    assert lines[-2:] == ["  b                  total +100.0 %", "  a                  total  +50.0 %"]


def test_with_every_source_off_the_docking_is_exact():
    """The budget's "none" setting: every source off, the docking still runs (no predicted
    uncertainty: the instruments are stated perfect) and lands within a micrometre — a source
    left on by its switch would show here."""
    import twin.jobs.dock as dock
    from twin.scenario import load_scenario

    none = budget.oat_settings(for_scenario("dock").budget().SOURCES)[1]
    assert none.label == "none"
    row = dock.trial(load_scenario(DOCK, dict(none.overrides)), 5)
    assert row["ok"], row["reason"]
    assert row["final.true.position_error_mm"] < 1e-3 and row["global.true.position_error_mm"] < 1e-3
    assert row["final.true.rotation_deg"] < 1e-4
    assert "final.predicted.position_error_95_mm" not in row


def test_list_names_every_source_with_its_description(capsys):
    assert main(["budget", DOCK, "--list"]) == 0
    out = capsys.readouterr().out
    for s in for_scenario("dock").budget().SOURCES:
        assert f"{s.name:<18} {s.description}" in out
    assert "igps_field" in out.split("random streams")[1]
    assert main(["budget", DOCK]) == 2
    assert "--trials is required" in capsys.readouterr().err
