"""The bore probe (issue 44): the instrument that reads a joint's coaxiality itself. Its geometry
recovers a known lug pose; in physics a perfect probe reads the true coaxiality, the stated one
within its U; a lug beyond its reach is named, not read."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import DEFAULT
from twin.instruments.bore_probe import ANGLES, ray_to_bore
from twin.solvers import bore_probe
from twin.kernel.transforms import inv_T, make_T, rotvec_to_matrix


def test_the_solver_recovers_a_known_lug_offset_and_tilt_at_its_faces():
    """A lug bore (R 15 mm, 20 mm thick) offset by (40, −25) µm and tilted 0.3 mrad about both axes:
    gaps made by the instrument's own ray geometry, read back to its face offsets."""
    t, R = 0.020, 0.015
    T_fork_lug = make_T(rotvec_to_matrix(np.array([-3e-4, 0.0, 3e-4])), np.array([40e-6, 0.3e-3, -25e-6]))
    T_lug_fork = inv_T(T_fork_lug)
    stations = np.array([-0.007, 0.007])
    gaps = np.empty((2, 4))
    for i, y in enumerate(stations):
        c = T_lug_fork[:3, :3] @ np.array([0.0, y, 0.0]) + T_lug_fork[:3, 3]
        for j, phi in enumerate(ANGLES):
            gaps[i, j] = ray_to_bore(c, T_lug_fork[:3, :3] @ np.array([np.cos(phi), 0.0, np.sin(phi)]), R) - R
    faces = bore_probe.face_offsets(gaps, stations, t)
    for k, y in enumerate((-t / 2, t / 2)):   # the lug's axis where it crosses the plane y of each face
        n = T_fork_lug[:3, 1]
        p = T_fork_lug[:3, 3] + (y - T_fork_lug[1, 3]) / n[1] * n
        assert faces[k] == pytest.approx(p[[0, 2]], abs=2e-9), (faces[k], p)
    assert bore_probe.coaxiality_95(stations, t, 0.0, 0.0, 0.0) == 0.0
    # noise through the extrapolation: the faces lie beyond the stations, so U grows past the readings'
    u = bore_probe.coaxiality_95(stations, t, 1e-6, 0.0, 0.0)
    assert 2.447746830680816 * np.sqrt(0.5) * 1e-6 < u < 2.447746830680816 * 1e-6


def _probed(tmp_path, **probe):
    from twin.jobs.dock.run import run_dock
    from twin.scenario import load_scenario

    keys = "\n".join(f"{k} = {v}" for k, v in {"enabled": "true", **probe}.items())
    sc = tmp_path / "probe.toml"
    sc.write_text(f'base = "{DEFAULT}"\n\n[bore_probe]\n{keys}\n')
    return run_dock(load_scenario(sc), seed=4)


def test_in_physics_a_perfect_probe_reads_the_truth_and_the_stated_one_within_its_u(tmp_path):
    perfect = _probed(tmp_path, noise_um=0.0, resolution_um=0.0, centring_um=0.0)
    for f in perfect.forks_after:
        p = f["probe"]
        assert abs(p["worst_coaxiality_mm"] - p["true_worst_coaxiality_mm"]) < 2e-4, p   # 0.2 µm
        assert p["coaxiality_95_mm"] == 0.0
    stated = _probed(tmp_path)
    errors = [abs(f["probe"]["worst_coaxiality_mm"] - f["probe"]["true_worst_coaxiality_mm"]) for f in stated.forks_after]
    u = stated.forks_after[0]["probe"]["coaxiality_95_mm"]
    assert 0.004 < u < 0.007                      # √(2² + 1.52 · 1² / 2) µm per axis, ×2.45
    assert all(e <= u for e in errors) and max(errors) > 2e-4, errors   # within U, and not the truth itself
    b = stated.headline_figures()["believed"]
    assert b["probe_coaxiality_proven_in"] == sum(f["probe"]["proven_coaxiality"] for f in stated.forks_after)
    # a study's row: each joint as the probe reads it, and whether it reads them all in (outcome's RAISED)
    from twin.jobs.dock import trial
    from twin.scenario import load_scenario

    row = trial(load_scenario(tmp_path / "probe.toml"), 4)
    read = [row[f"final.joint{k}.probe_coaxiality_mm"] for k in (1, 2, 3)]
    assert read == pytest.approx([f["probe"]["worst_coaxiality_mm"] for f in stated.forks_after], abs=1e-12)
    assert row["final.joints.probe_all_in"] == all(v <= row["final.joints.requirement_mm"] for v in read)


def test_a_lug_beyond_the_mandrels_reach_is_named_not_read(tmp_path):
    run = _probed(tmp_path, reach_mm=0.001)
    for f in run.forks_after:
        assert "does not pass the lug bore" in f["probe"]["fault"], f["probe"]
    assert "probe_coaxiality_proven_in" not in run.headline_figures()["believed"]
