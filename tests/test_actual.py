"""Stated against actual (issue 27, item 1): the world is built at each source's stated
magnitude times its `actual.<source>` ratio, the estimation sees the stated one alone, and the
default (every ratio 1) is the scenario itself."""

import dataclasses

import numpy as np
import pytest

from conftest import DEFAULT
from twin.kernel.errors import ScenarioError
from twin.jobs.dock.actual import actual, ratios
from twin.jobs.dock.sources import SOURCES
from twin.scenario import load_scenario
from twin.scenario.dock import ActualConfig


def test_by_default_the_world_is_as_stated():
    s = load_scenario(DEFAULT)
    assert ratios(s) == {} and actual(s) is s


def test_every_magnitude_source_has_a_ratio_and_every_ratio_a_source():
    magnitudes = {src.name for src in SOURCES if any(not isinstance(v, str) for v in src.off.values())}
    assert magnitudes == {f.name for f in dataclasses.fields(ActualConfig)}


def test_the_world_draws_the_actual_magnitude_and_the_estimate_sees_the_stated_one():
    from twin.cell.layout import build_layout
    from twin.jobs.dock.design import dock_design
    from twin.kernel.seeding import streams

    s = load_scenario(DEFAULT, {"actual.igps_field": 2.0, "actual.features": 3.0, "actual.agv": 0.5,
                                "actual.hexapod": 4.0})
    world = actual(s)
    assert ratios(s) == {"igps_field": 2.0, "features": 3.0, "agv": 0.5, "hexapod": 4.0}
    assert world.igps.field_arcsec == 2.0 * s.igps.field_arcsec > 0
    assert world.as_built.feature_position_um == 3.0 * s.as_built.feature_position_um > 0
    assert world.agv.parking_error_mm == tuple(0.5 * v for v in s.agv.parking_error_mm)
    # a compliant leg errs as 1/k: four times the error is a quarter of the stiffness
    assert world.hexapod.leg_stiffness_n_per_um == pytest.approx(s.hexapod.leg_stiffness_n_per_um / 4.0)
    assert world.hexapod.anchor_error_mm == 4.0 * s.hexapod.anchor_error_mm
    # everything else is the statement's
    assert world.igps.angle_noise_arcsec == s.igps.angle_noise_arcsec and world.camera == s.camera
    # the cell as built draws its lugs 3× as far off their CAD on the same seed ...
    rng_s, rng_w = streams(7), streams(7)
    lug = lambda sc, r: build_layout(sc, r.hexapod_geometry, r.agv_stop, r.as_built, r.thermal).as_built.T_lug_dev  # noqa: E731
    off_s, off_w = lug(s, rng_s)[:, :3, 3], lug(world, rng_w)[:, :3, 3]
    assert np.allclose(off_w, 3.0 * off_s, rtol=1e-12, atol=0.0) and np.abs(off_s).max() > 1e-6
    # ... while the estimation's drawing tolerances and iGPS field stay the stated ones
    layout = build_layout(world, rng_w.hexapod_geometry, None, None)
    design = dock_design(s, layout)
    assert design.feature_tolerance[0] == pytest.approx(np.sqrt(2.0) * s.as_built.feature_position)
    assert design.igps.field_arcsec == s.igps.field_arcsec


def test_a_docking_run_builds_its_world_as_it_actually_is(tmp_path):
    from twin.jobs.dock.design import dock_design
    from twin.jobs.dock.run import DockingRun

    s = load_scenario(DEFAULT, {"actual.plungers": 3.0})
    run = DockingRun(s, seed=0)
    try:
        assert run.cell.scenario.plungers.noise_um == 3.0 * s.plungers.noise_um
        assert run.ins.plungers.config.noise_um == 3.0 * s.plungers.noise_um
        stated = load_scenario(DEFAULT)   # what the estimation knows of the plungers: their datasheet
        assert run.design.fork_sources == dock_design(stated, run.cell.layout).fork_sources
    finally:
        run.close()


def test_a_negative_ratio_is_one_clear_error():
    with pytest.raises(ScenarioError, match="actual.igps_noise"):
        load_scenario(DEFAULT, {"actual.igps_noise": -1.0})
