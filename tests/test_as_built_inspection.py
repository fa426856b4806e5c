"""The as-built inspection cell (issue 12): the product registered from its tooling points,
a registration error carried into the manufacturing error as the geometry says, gantry
squareness and scale errors, and the true SMR positioning error beside the measured one."""

import numpy as np
import pytest

from conftest import ROOT
from twin.scenario import load_scenario

DEFAULT = ROOT / "scenarios" / "aileron_inspection.toml"
SOURCES = ("product_position_mm", "product_angle_deg", "tooling_point_um", "gantry_squareness_deg",
           "gantry_scale_ppm")


@pytest.fixture(scope="module")
def as_built_run():
    from twin.jobs.inspect.run import run_inspect

    return run_inspect(load_scenario(DEFAULT), seed=0)


def test_the_product_is_registered_from_its_tooling_points(as_built_run):
    from twin.cell.inspection import build_inspection_cell
    from twin.kernel.transforms import pose_error

    r = as_built_run
    cell = build_inspection_cell(load_scenario(DEFAULT), seed=0)
    placed = pose_error(cell.T_world_product, cell.T_world_product_true)
    print(f"product placed {placed[0] * 1e3:.3f} mm / {np.degrees(placed[1]):.4f}° off its design pose; "
          f"registered to {r['registration_true_error_mm']:.4f} mm / {r['registration_true_error_deg']:.5f}° "
          f"(fit RMS {r['registration_rms_mm']:.4f} mm, scale {r['registration_scale_ppm']:+.1f} ppm)")
    assert placed[0] > 0.5e-3                               # the source acts: mm off design …
    assert r["tooling_points_measured"] == 6
    assert r["registration_true_error_mm"] < 0.1            # … and the tracker takes it out
    assert 0.005 < r["registration_rms_mm"] < 0.1           # 25 µm nests + tracker noise
    assert r["status"] == "inspected" and r["points_measured"] >= 192
    # over 8 trials of the default (study seed 0) this figure spread 0.020–0.039 mm before the
    # tracker's noise was keyed per reading and 0.018–0.042 mm after (means 0.026, 0.027): one
    # run's draw, bounded on both sides by that spread (issue 40)
    assert 0.010 <= r["manufacturing_error_rms_diff_mm"] <= 0.045
    # the true positioning error stands beside the tracker's: the tracker's noise is in one,
    # not the other, so they differ, by about that noise (σ ≈ 10–25 µm here)
    assert 0.0 < abs(r["positioning_true_rms_mm"] - r["positioning_rms_mm"]) < 0.05
    assert r["positioning_true_rms_mm"] > 0.005


def test_a_registration_error_shows_up_in_the_manufacturing_error():
    """The product 0.5 mm (1σ per axis) off its design pose and not registered: each point's
    estimated manufacturing error moves by the offset's component along that point's normal."""
    from twin.cell.inspection import build_inspection_cell
    from twin.jobs.inspect.run import run_inspect
    from twin.solvers.gantry_plan import feature_line_points

    overrides = {f"as_built.{k}": 0.0 for k in SOURCES} | {"as_built.product_position_mm": 0.5,
                                                          "plan.registration": "design"}
    s = load_scenario(DEFAULT, overrides)
    r = run_inspect(s, seed=3)
    cell = build_inspection_cell(s, seed=3)
    t = cell.as_built.T_design_product[:3, 3]
    _, normals, names = feature_line_points(cell.aileron, s.plan.feature_lines, s.plan.points_per_line,
                                            s.plan.edge_margin)
    along = dict(zip(names, normals @ t * 1e3))
    rows = [p for p in r["points"] if p["estimated_error_mm"] is not None]
    moved = np.array([p["estimated_error_mm"] - p["true_error_mm"] for p in rows])
    predicted = np.array([along[p["name"]] for p in rows])
    print(f"offset {t * 1e3} mm: estimated − true {moved.mean():+.4f} mm mean, predicted {predicted.mean():+.4f}; "
          f"RMS of the difference {np.sqrt(np.mean((moved - predicted) ** 2)):.4f} mm")
    assert len(rows) >= 192 and np.abs(predicted).mean() > 0.1
    assert np.sqrt(np.mean((moved - predicted) ** 2)) < 0.03
