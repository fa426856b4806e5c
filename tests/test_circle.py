"""Lug-hole circle detection on area-sampled synthetic images at known sub-pixel centres."""

import numpy as np
import pytest

from twin.errors import SolverError
from twin.solvers.circle import find_circle
from twin.synthetic import hole_image

R = 160.0  # px; the real camera sees the 30 mm hole at ~240 px radius
NOISE = 3.0  # grey levels σ on a 170-level edge: a realistic 8-bit sensor


def _cases(kind, count=20, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        c = (320 + rng.uniform(-2, 2), 260 + rng.uniform(-2, 2))
        kw = {"noise": NOISE, "rng": rng}
        if kind == "arc":  # 180–240° of rim, random orientation
            a0 = rng.uniform(0, 2 * np.pi)
            kw["arc"] = (a0, a0 + np.radians(rng.uniform(180, 240)))
        elif kind == "occluder":  # a bar over ~20 % of the rim
            kw["occluder"] = (c[0] - 220, c[1] - 25, c[0] + 220, c[1] + 25)
        elif kind == "clutter":  # a second, larger circular edge in view (the fork ear's hole)
            kw["clutter_circle"] = (c[0] + rng.uniform(-8, 8), c[1] + rng.uniform(-8, 8), 205.0)
        yield np.array(c), hole_image(640, 520, c, R, **kw)


@pytest.mark.parametrize("kind", ["full", "arc", "occluder", "clutter"])
@pytest.mark.parametrize("method", ["geometric", "paper"])
def test_circle_centre_bias_and_rms(kind, method):
    errors = []
    for c, img in _cases(kind):
        fit = find_circle(img, radius_px=R, method=method)
        errors.append(fit.centre - c)
    e = np.array(errors)
    bias = np.linalg.norm(e.mean(axis=0))
    rms = np.sqrt(np.mean(np.sum(e ** 2, axis=1)))
    assert bias <= 0.05, f"bias {bias:.4f} px"
    assert rms <= 0.1, f"RMS {rms:.4f} px"


def test_circle_without_radius_hint_and_radius_accuracy():
    for c, img in _cases("full", count=5, seed=1):
        fit = find_circle(img)
        assert np.linalg.norm(fit.centre - c) < 0.05
        assert abs(fit.radius - R) < 0.1
        assert fit.coverage > np.radians(350)


def test_no_circle_is_an_error_not_a_guess():
    rng = np.random.default_rng(2)
    flat = np.clip(rng.normal(128, 3, (400, 500)), 0, 255).astype(np.uint8)
    with pytest.raises(SolverError, match="no circle found"):
        find_circle(flat, radius_px=100)
    bars = np.full((400, 500), 200, np.uint8)
    bars[:, 200:260] = 30  # straight edges only
    with pytest.raises(SolverError, match="no circle found"):
        find_circle(bars)
    with pytest.raises(SolverError, match="radius"):
        find_circle(bars, method="paper")
