"""Behaviour pinned across refactors: the reports of `twin dock` (seeds 0–4), `twin inspect`
(seeds 0–1) and a 4-trial `twin montecarlo` must equal, bit for bit, the golden reports
saved before the package layout changed (issue 11). Only wall times, paths and software
versions are left out (`golden_io.VOLATILE`).

A difference here means behaviour moved: a stream re-ordered, an expression re-associated,
a solver changed. If that is intended, say which numbers moved and why in the change, and
regenerate with `python tests/golden_io.py` from a tree whose behaviour you have checked.
"""

import pytest

import golden_io
from conftest import DEFAULT


def _diff(a, b, where="") -> str | None:
    """The first place where two JSON trees differ, for a readable failure."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                return f"{where}.{k}: only in {'golden' if k in a else 'run'}"
            d = _diff(a[k], b[k], f"{where}.{k}")
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{where}: {len(a)} entries in golden, {len(b)} in run"
        for i, (x, y) in enumerate(zip(a, b)):
            d = _diff(x, y, f"{where}[{i}]")
            if d:
                return d
        return None
    return None if a == b and type(a) is type(b) else f"{where}: golden {a!r}, run {b!r}"


@pytest.mark.parametrize("seed", range(5))
def test_dock_reports_equal_the_golden_ones(dock_runs, seed):
    _, out = dock_runs.get(seed)
    assert _diff(golden_io.load(f"dock_seed{seed}"), golden_io.dock_report(out)) is None


@pytest.mark.parametrize("seed", range(2))
def test_inspect_reports_equal_the_golden_ones(inspect_runs, seed):
    _, out = inspect_runs.get(seed)
    assert _diff(golden_io.load(f"inspect_seed{seed}"), golden_io.inspect_report(out)) is None


def test_montecarlo_outputs_equal_the_golden_ones(tmp_path):
    from twin.study import run_study

    run_study(str(DEFAULT), trials=4, seed=0, out=tmp_path, workers=2)
    assert _diff(golden_io.load("montecarlo_4"), golden_io.study_outputs(tmp_path)) is None


def test_the_comparison_sees_a_one_ulp_change():
    import numpy as np

    golden = golden_io.load("dock_seed0")
    moved = golden_io.load("dock_seed0")
    v = moved["stages"][-1]["true"]["position_error_mm"]
    moved["stages"][-1]["true"]["position_error_mm"] = float(np.nextafter(v, np.inf))
    assert _diff(golden, moved) is not None and _diff(golden, golden_io.load("dock_seed0")) is None
