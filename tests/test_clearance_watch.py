"""The collision watch's schedule (issue 42): it looks only when the planned motion could have
closed a share of the believed clearance's excess over the stop margin, so it must stop every
motion at the same check as a watch that looks at every check, and record a smallest clearance
within 4/3 of its excess over the margin."""

from __future__ import annotations

import types
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from twin.cell import build_cell
from twin.jobs.dock import clearance
from twin.scenario import load_scenario

DEFAULT = Path(__file__).resolve().parents[1] / "scenarios" / "fork_lug_docking.toml"


class Line:
    """A part pose path relative to the docked pose, from the offset `d0` [m]: a translation `d`
    [m] and a rotation `w` [rad] at constant rate over `duration` [s]."""

    def __init__(self, d, w, duration, d0=(0.0, 0.0, 0.0)):
        self.d, self.w, self.duration = np.asarray(d, float), np.asarray(w, float), duration
        self.d0 = np.asarray(d0, float)

    def sample(self, times):
        s = np.clip(np.asarray(times) / self.duration, 0.0, 1.0)
        return Rotation.from_rotvec(s[:, None] * self.w).as_matrix(), self.d0 + s[:, None] * self.d, None


@pytest.fixture(scope="module")
def cell():
    return build_cell(load_scenario(DEFAULT), seed=3)


def watch_along(cell, path, share, monkeypatch):
    """The watch over `path`, the part believed exactly on it (the forks' frame = world, the
    base and the platform at identity): (stop index or None, looks, closest)."""
    monkeypatch.setattr(clearance, "CLOSE_SHARE", share)
    data = types.SimpleNamespace(time=0.0)
    run = types.SimpleNamespace(cell=types.SimpleNamespace(scenario=cell.scenario, layout=cell.layout, data=data),
                                T_wb_est=np.eye(4), target=np.eye(4), T_bp_cmd=np.eye(4),
                                design=types.SimpleNamespace(T_platform_part=np.eye(4)))
    w = clearance.ClearanceWatch(run, margin=1e-4, latency=0.1)
    looks = []
    shadow_clearance = w.shadow.clearance
    w.shadow.clearance = lambda T: looks.append(1) or shadow_clearance(T)
    w.start(path)
    for i in range(int(path.duration / clearance.PERIOD) + 1):
        data.time = i * clearance.PERIOD
        if w.fault():
            return i, len(looks), w.closest
    return None, len(looks), w.closest


DIRECTIONS = [(d, w) for d in np.vstack([np.eye(3), -np.eye(3)]) * 2e-3 for w in ((0, 0, 0), (0, 0, 2e-3))]


@pytest.mark.parametrize("d, w", DIRECTIONS)
def test_the_scheduled_watch_stops_where_a_watch_looking_always_does(cell, d, w, monkeypatch):
    path = Line(d, w, 2.0)
    dense = watch_along(cell, path, 0.0, monkeypatch)
    scheduled = watch_along(cell, path, 0.25, monkeypatch)
    assert scheduled[0] == dense[0]
    assert scheduled[1] <= dense[1]
    # the smallest clearance it records: never below what it saw; within 4/3 of the excess over
    # the margin, or, stopped, the stop's (both looked at the check that stopped)
    assert dense[2] <= scheduled[2] <= 1e-4 + 4 / 3 * max(dense[2] - 1e-4, 0.0) + 1e-9


@pytest.mark.parametrize("out, end, stops, share", [
    ((0.25, 0, 0), (0, 0, 0), False, 1 / 2),         # in along x into the slot: 0.25 mm a side
    ((0, 0, -0.25), (0, 0, 0), False, 1 / 2),        # in along z
    ((0.25, 3e-3, 0), (0, 3e-3, 0), True, 1 / 10),   # 3 mm off the slot: onto an ear's face
])
def test_the_schedule_looks_less_often_on_an_approach(cell, out, end, stops, share, monkeypatch):
    """From 0.25 m out to the docked pose: the lugs fly most of the way unlooked at, and the
    watch looks at every check only where the clearance is within reach of the margin."""
    still = watch_along(cell, Line((0, 0, 0), (0, 0, 0), 1.0), 0.25, monkeypatch)
    assert still[0] is None and still[1] == 1   # standing still: one look
    approach = Line(np.subtract(end, out), (0, 0, 0), 10.0, d0=out)
    dense = watch_along(cell, approach, 0.0, monkeypatch)
    scheduled = watch_along(cell, approach, 0.25, monkeypatch)
    assert scheduled[0] == dense[0] and (dense[0] is not None) == stops
    assert scheduled[1] < share * dense[1]
