"""Synthetic measurement data with a known truth, for tests and benchmarks of the solvers.

Hole images are area-sampled: every pixel's value is the fraction of its square covered by
the plate (the hole removed), computed by 16 × 16 supersampling of the pixels near an
edge. That is what an ideal sensor integrates, so the mid-level crossing is unbiased and
any bias a fit shows is the fit's.
"""

from __future__ import annotations

import numpy as np

SUPERSAMPLE = 16


def hole_image(width: int, height: int, centre: tuple[float, float], radius: float,
               rng: np.random.Generator | None = None, noise: float = 0.0,
               plate: float = 200.0, hole: float = 30.0, occluder: tuple | None = None,
               clutter_circle: tuple | None = None, arc: tuple[float, float] | None = None) -> np.ndarray:
    """uint8 image of a dark hole of `radius` [px] at `centre` (u, v) (pixel-centre convention)
    in a bright plate, with Gaussian pixel noise of σ = `noise` grey levels.

    `occluder` (u0, v0, u1, v1): a bright bar rectangle drawn over the rim (clutter with
    straight edges). `clutter_circle` (u, v, r): a second, concentric-or-not bright ring edge
    (e.g. the fork ear's hole behind the lug). `arc` (a0, a1) [rad]: only the rim between
    these angles is a hole edge; elsewhere the hole is filled by a dark blob shaped so
    that no other circular edge is visible (a partial arc)."""
    u = np.arange(width)
    v = np.arange(height)
    U, V = np.meshgrid(u, v)

    def covered(fn):
        # coarse value at pixel centres, supersampled near the boundary
        val = fn(U.astype(float), V.astype(float)).astype(float)
        near = np.abs(_signed(fn, U, V)) < 1.5
        ys, xs = np.nonzero(near)
        s = (np.arange(SUPERSAMPLE) + 0.5) / SUPERSAMPLE - 0.5
        sx = xs[:, None, None] + s[None, None, :]
        sy = ys[:, None, None] + s[None, :, None]
        val[ys, xs] = fn(np.broadcast_to(sx, (len(xs), SUPERSAMPLE, SUPERSAMPLE)),
                         np.broadcast_to(sy, (len(xs), SUPERSAMPLE, SUPERSAMPLE))).mean(axis=(1, 2))
        return val

    cu, cv = centre

    def in_hole(x, y):
        inside = (x - cu) ** 2 + (y - cv) ** 2 < radius ** 2
        if arc is not None:
            ang = np.arctan2(y - cv, x - cu)
            a0, a1 = arc
            in_arc = ((ang - a0) % (2 * np.pi)) <= ((a1 - a0) % (2 * np.pi))
            # outside the arc the dark region extends to a large square: no circular edge
            big = (np.abs(x - cu) < 2.5 * radius) & (np.abs(y - cv) < 2.5 * radius)
            return np.where(in_arc, inside, big)
        return inside

    hole_frac = covered(in_hole)
    img = plate + (hole - plate) * hole_frac
    if clutter_circle is not None:
        qu, qv, qr = clutter_circle
        ring = covered(lambda x, y: (x - qu) ** 2 + (y - qv) ** 2 > qr ** 2)
        img = img * (1 - 0.3 * ring)
    if occluder is not None:
        u0, v0, u1, v1 = occluder
        bar = covered(lambda x, y: (x >= u0) & (x <= u1) & (y >= v0) & (y <= v1))
        img = img + (235.0 - img) * bar
    if noise > 0:
        img = img + rng.normal(0.0, noise, img.shape)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def _signed(fn, U, V):
    """Distance-like proxy to the boundary of fn: 0 at pixels whose 3×3 neighbourhood
    straddles it, large elsewhere."""
    b = fn(U.astype(float), V.astype(float))
    edge = np.zeros_like(b, dtype=bool)
    for du in (-1, 0, 1):
        for dv in (-1, 0, 1):
            edge |= np.roll(np.roll(b, du, axis=1), dv, axis=0) != b
    return np.where(edge, 0.0, 10.0)
