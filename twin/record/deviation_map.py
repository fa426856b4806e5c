"""The inspection's deviation map, as in the gantry paper's Fig. 10: the measured manufacturing
error at each point on the CAD surface (plan view), colour-mapped, beside the true field on the
same colour scale (issue 16). An image of known geometry, so that a pixel can be traced back to
a point: `Layout.pixel`."""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np
from matplotlib import colormaps

#: Pixels per metre of the plan view, the margin around each panel, a point's disc radius [px].
PX_PER_M, MARGIN, DISC = 700.0, 40, 7
#: A diverging map: blue below the CAD, red above, white on it.
COLORMAP = "RdBu_r"
BACKGROUND, OUTLINE = (255, 255, 255), (190, 190, 190)


@dataclasses.dataclass(frozen=True)
class Layout:
    x0: float            # plan-view coordinates of a panel's left edge and top edge [m]
    y1: float
    width: int           # one panel's width [px]
    height: int
    vmax_mm: float       # the colour scale runs from −vmax to +vmax

    def pixel(self, panel: int, x: float, y: float) -> tuple[int, int]:
        """(column, row) of plan-view point (x, y) [m] in panel 0 (measured) or 1 (true)."""
        return (int(round(panel * self.width + MARGIN + (x - self.x0) * PX_PER_M)),
                int(round(MARGIN + (self.y1 - y) * PX_PER_M)))

    def geometry(self, T_world_product: np.ndarray) -> dict:
        """The image's geometry, for DIR/deviation_map.json: panel 0's pixel of plan-view
        point (x, y) is (margin + (x − x0)·px_per_m, margin + (y1 − y)·px_per_m); panel 1 is
        `width` to the right; the plan view is the product frame of `T_world_product`."""
        return {"x0_m": self.x0, "y1_m": self.y1, "px_per_m": PX_PER_M, "margin_px": MARGIN,
                "panel_width_px": self.width, "panel_height_px": self.height, "vmax_mm": self.vmax_mm,
                "colormap": COLORMAP, "T_world_product": np.asarray(T_world_product).tolist()}

    def colour(self, value_mm: float) -> tuple[int, int, int]:
        """The map's RGB for a value."""
        rgba = colormaps[COLORMAP](0.5 + 0.5 * np.clip(value_mm / self.vmax_mm, -1.0, 1.0))
        return tuple(int(round(255 * c)) for c in rgba[:3])


def render(outline: np.ndarray, points_xy: np.ndarray, measured_mm: np.ndarray, true_field) -> tuple[np.ndarray, Layout]:
    """RGB image: left the measured errors as discs at their points, right `true_field(x, y)`
    [mm] over the outline (a plan-view polygon of the CAD surface, (n, 2) [m]); a colour bar
    below. The scale is symmetric, to the largest measured or true magnitude."""
    lo, hi = outline.min(axis=0), outline.max(axis=0)
    w = int(np.ceil((hi[0] - lo[0]) * PX_PER_M)) + 2 * MARGIN
    h = int(np.ceil((hi[1] - lo[1]) * PX_PER_M)) + 2 * MARGIN
    bar = 60
    # the true field on every pixel of the panel
    cols, rows = np.meshgrid(np.arange(w), np.arange(h))
    X = lo[0] + (cols - MARGIN) / PX_PER_M
    Y = hi[1] - (rows - MARGIN) / PX_PER_M
    field = np.asarray(true_field(X.ravel(), Y.ravel()), float).reshape(h, w)
    vmax = float(max(np.max(np.abs(measured_mm)) if len(measured_mm) else 0.0, 1e-6))
    mask = np.zeros((h, w), np.uint8)
    layout0 = Layout(lo[0], hi[1], w, h, 1.0)
    poly = np.array([layout0.pixel(0, x, y) for x, y in outline], np.int32)
    cv2.fillPoly(mask, [poly], 1)
    vmax = max(vmax, float(np.max(np.abs(field[mask > 0]))))
    layout = Layout(lo[0], hi[1], w, h, vmax)
    img = np.full((h + bar, 2 * w, 3), BACKGROUND, np.uint8)
    lut = (colormaps[COLORMAP](0.5 + 0.5 * np.clip(field / vmax, -1.0, 1.0))[..., :3] * 255).round().astype(np.uint8)
    right = img[:h, w:]
    right[mask > 0] = lut[mask > 0]
    cv2.polylines(img, [poly], True, OUTLINE, 1, cv2.LINE_AA)
    cv2.polylines(img, [poly + [w, 0]], True, OUTLINE, 1, cv2.LINE_AA)
    for (x, y), v in zip(points_xy, measured_mm):
        cv2.circle(img, layout.pixel(0, x, y), DISC, layout.colour(v), -1, cv2.LINE_8)
    # the colour bar and its scale
    x_a, x_b = MARGIN, 2 * w - MARGIN
    for c in range(x_a, x_b):
        img[h + 10:h + 30, c] = layout.colour((2.0 * (c - x_a) / (x_b - x_a) - 1.0) * vmax)
    for frac, text in ((0.0, f"-{vmax:.3f} mm"), (0.5, "0"), (1.0, f"+{vmax:.3f} mm")):
        cx = int(x_a + frac * (x_b - x_a))
        cv2.putText(img, text, (max(cx - 40, 0), h + 50), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (40, 40, 40), 1, cv2.LINE_AA)
    for panel, title in ((0, "measured manufacturing error"), (1, "true manufacturing error")):
        cv2.putText(img, title, (panel * w + MARGIN, 25), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (40, 40, 40), 1, cv2.LINE_AA)
    return img, layout
