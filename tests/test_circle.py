"""Lug-hole circle detection on area-sampled synthetic images at known sub-pixel centres."""

import numpy as np
import pytest

from twin.kernel.errors import SolverError
from twin.solvers.circle import find_circle
from twin.kernel.synthetic import hole_image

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


def test_noise_and_shapes_that_are_not_circles_are_refused():
    """Issue 40: `twin circle` found "radius 230 px, rim covered 352°" in random noise and
    "radius 100.9 px, 274°" on a filled square. Each is refused now, naming the test it failed."""
    rng = np.random.default_rng(0)
    uniform = rng.integers(0, 256, (480, 640)).astype(np.uint8)
    gauss = np.clip(rng.normal(128, 40, (480, 640)), 0, 255).astype(np.uint8)
    for img in (uniform, gauss):
        with pytest.raises(SolverError, match="gradient is radial at only"):
            find_circle(img)
    square = np.full((480, 640), 200, np.uint8)
    square[140:340, 220:420] = 30
    with pytest.raises(SolverError, match="edge points on only 90° of the rim"):
        find_circle(square)


def test_a_held_radius_that_does_not_fit_is_a_refusal():
    """A rim of 160 px with the paper's fit told 200 px: an RMS of px, refused (issue 40: 48 px
    RMS and no warning on a real frame told 315 px)."""
    img = hole_image(640, 520, (320.3, 260.2), 160.0, rng=np.random.default_rng(1), noise=NOISE)
    with pytest.raises(SolverError, match="with the radius held at 190 px only to"):
        find_circle(img, radius_px=190.0, method="paper")
    assert find_circle(img, radius_px=160.0, method="paper").rms < 0.2


@pytest.mark.parametrize("contrast, noise", [(170, 3.0), (20, 3.0), (10, 2.0)])
def test_low_contrast_rims_are_still_found(contrast, noise):
    """The acceptance tests refuse noise, not faint edges: a full rim and a 200° arc at 20 and 10
    grey levels of contrast in sensor noise are found, to a tenth of a pixel."""
    rng = np.random.default_rng(3)
    c = np.array([320.3, 260.2])
    for kw in ({}, {"arc": (0.0, np.radians(200))}):
        img = hole_image(640, 520, tuple(c), 160.0, rng=rng, noise=noise, plate=30 + contrast, hole=30, **kw)
        fit = find_circle(img, radius_px=160.0, method="paper")
        assert np.linalg.norm(fit.centre - c) < 0.1 and fit.aligned > 0.95 and fit.contrast > 3.0
