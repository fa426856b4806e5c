"""Lug-hole circle in a camera image (docking paper eq. 11, SPEC §4.5).

The paper's chain, step by step, each with OpenCV where OpenCV has the tool:

1. **Contours** of the Otsu-binarised image (`cv2.findContours`), both polarities (a dark
   hole in a bright lug, or a bright hole), image-border points dropped.
2. **Arcs**: each contour is cut into pieces of about 35° of the expected circle (or
   120 px), and every piece is **pre-fitted** with an algebraic (Kåsa) circle.
3. **Useful arcs**: pieces whose pre-fit radius is plausible (within `radius_tolerance` of
   the expected radius if one is given); straight clutter has a huge radius and drops out.
4. **RANSAC screening**: the pre-fits and random 3-point circles through the useful points
   are scored by their inliers; the best and its inliers survive (an occluding bar or a
   second edge in view does not pull the fit).
5. **Sub-pixel edges**: every surviving contour point is moved along the image gradient to
   where the intensity crosses the mid-level between the local dark and bright levels
   (linear interpolation of bilinear samples; an anti-aliased edge crosses its mid-level at
   the true boundary).
6. **Least squares**: ``method="paper"`` fits the centre with the radius held at the known
   r_k (eq. 11's constraint); ``method="geometric"`` fits centre and radius freely (the
   geometric fit; better when r_k is uncertain, e.g. from an uncertain working distance).
   Points beyond 4 robust σ of the fit are screened and the fit repeated once.
7. **Acceptance** (issue 40: a fit found in noise, or on a square, was an answer): the fit is
   a circle only if its edge is one — the image's intensity gradient at its points is radial
   (`MIN_ALIGNED` of them within `ALIGN_DEG`; noise gives about a quarter), the points
   support `MIN_COVERAGE` of the rim in `SUPPORT_BIN_DEG` bins (a square's sides touch its
   inscribed circle over about 90°), their RMS residual is at most `MAX_RMS_PX` (a held
   radius that does not fit leaves tens of px) and the edge's step stands `MIN_CONTRAST`
   times above the image's own noise. Each refusal says which test failed, with its figure.

Pixel convention: OpenCV's, the centre of the top-left pixel is (0, 0), u right, v down.
RANSAC draws from its own seeded generator, so a result depends only on the image.
"""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np
from scipy.optimize import least_squares

from twin.kernel.errors import SolverError

METHODS = ("geometric", "paper")
#: RANSAC inlier band on integer contour points [px] (they lie within ~0.7 px of the edge).
PIXEL_BAND = 1.5
#: Half-length of the intensity profile sampled across the edge [px].
PROFILE_HALF = 3.0
#: Fewest edge points and smallest arc coverage of an accepted circle.
MIN_POINTS = 30
MIN_COVERAGE = np.radians(120.0)
#: The acceptance tests (step 7), with what they were set against (issue 40, measured on the
#: docking's 1024 px frames, synthetic rims at contrast 170, 20 and 5 grey levels, uniform and
#: Gaussian noise, a filled square): real and synthetic rims have every point's gradient radial
#: and an RMS of 0.06–0.41 px, step/noise 3.4–62; noise 23–27 % radial, RMS 1.1–1.2 px, step/noise
#: 0.6–0.7; the square RMS 0.72 px and 90° of support; a wrong held radius RMS 48 px. A CAD cell's
#: real frame fits to 0.76 px (tests/test_cad_cell.py): the RMS bound is 1 px, and the square is
#: refused by its support, noise by its gradients.
ALIGN_DEG = 20.0
MIN_ALIGNED = 0.9
SUPPORT_BIN_DEG = 3.0
MAX_RMS_PX = 1.0
MIN_CONTRAST = 3.0


@dataclasses.dataclass(frozen=True)
class CircleFit:
    centre: np.ndarray       # (u, v) [px]
    radius: float            # [px]
    inliers: int             # sub-pixel edge points used in the final fit
    rms: float               # RMS of their radial residuals [px]
    coverage: float          # angle of the rim covered by the inliers [rad]
    method: str
    points: np.ndarray       # (n, 2) the inlier edge points [px]
    support: float = float("nan")     # the rim's share with edge points, in SUPPORT_BIN_DEG bins [rad]
    aligned: float = float("nan")     # share of the points whose gradient is radial within ALIGN_DEG
    contrast: float = float("nan")    # the edge's median step over the image's noise σ


def to_gray(image: np.ndarray) -> np.ndarray:
    """float32 grayscale from a gray or RGB image of any numeric type."""
    img = np.asarray(image)
    if img.ndim == 3:
        if img.shape[2] not in (3, 4):
            raise SolverError(f"an image must be gray or RGB, got {img.shape[2]} channels")
        img = img[..., :3].astype(np.float32) @ np.array([0.299, 0.587, 0.114], np.float32)
    elif img.ndim != 2:
        raise SolverError(f"an image must be 2-D (gray) or 3-D (RGB), got shape {img.shape}")
    return np.ascontiguousarray(img, dtype=np.float32)


def kasa(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Algebraic circle fit (Kåsa): linear least squares of x² + y² + D x + E y + F = 0."""
    x, y = points[:, 0], points[:, 1]
    m = points.mean(axis=0)
    xs, ys = x - m[0], y - m[1]
    A = np.column_stack([xs, ys, np.ones_like(xs)])
    sol, *_ = np.linalg.lstsq(A, -(xs * xs + ys * ys), rcond=None)
    c = np.array([-sol[0] / 2.0, -sol[1] / 2.0])
    r2 = c @ c - sol[2]
    return c + m, float(np.sqrt(r2)) if r2 > 0 else np.inf


def fit_circle(points: np.ndarray, radius: float | None = None) -> tuple[np.ndarray, float]:
    """Geometric least squares Σ(|p − c| − r)²; with `radius`, r is held fixed (eq. 11)."""
    c0, r0 = kasa(points)
    if not np.isfinite(r0):
        raise SolverError("edge points are collinear: no circle")
    if radius is None:
        res = least_squares(lambda q: np.hypot(*(points - q[:2]).T) - q[2],
                            np.array([*c0, r0]), method="lm", xtol=1e-12, ftol=1e-12)
        return res.x[:2], float(res.x[2])
    res = least_squares(lambda q: np.hypot(*(points - q).T) - radius, c0, method="lm",
                        xtol=1e-12, ftol=1e-12)
    return res.x, float(radius)


def _contour_arcs(gray: np.ndarray, arc_px: float) -> list[np.ndarray]:
    """Contour pieces (each (m, 2) float) of both polarities, border points removed."""
    g8 = cv2.normalize(gray, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)
    _, binary = cv2.threshold(cv2.GaussianBlur(g8, (5, 5), 1.0), 0, 255,
                              cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    contours, _ = cv2.findContours(binary, cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
    h, w = gray.shape
    arcs = []
    for c in contours:
        p = c[:, 0, :].astype(float)
        inside = (p[:, 0] > 2) & (p[:, 0] < w - 3) & (p[:, 1] > 2) & (p[:, 1] < h - 3)
        # split where the contour runs along the border, then into pieces of ~arc_px
        breaks = np.flatnonzero(np.diff(inside.astype(int)) != 0) + 1
        for run in np.split(np.arange(len(p)), breaks):
            if not inside[run[0]] or len(run) < 12:
                continue
            pieces = max(1, int(round(len(run) / arc_px)))
            arcs.extend(p[idx] for idx in np.array_split(run, pieces) if len(idx) >= 12)
    return arcs


def _circles_from_triples(p: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Circumcircles of point triples p[idx] (K, 3): centres (K, 2), radii (K,)."""
    a, b, c = p[idx[:, 0]], p[idx[:, 1]], p[idx[:, 2]]
    d = 2.0 * (a[:, 0] * (b[:, 1] - c[:, 1]) + b[:, 0] * (c[:, 1] - a[:, 1]) + c[:, 0] * (a[:, 1] - b[:, 1]))
    ok = np.abs(d) > 1e-9
    d = np.where(ok, d, 1.0)
    sa, sb, sc = (a * a).sum(1), (b * b).sum(1), (c * c).sum(1)
    ux = (sa * (b[:, 1] - c[:, 1]) + sb * (c[:, 1] - a[:, 1]) + sc * (a[:, 1] - b[:, 1])) / d
    uy = (sa * (c[:, 0] - b[:, 0]) + sb * (a[:, 0] - c[:, 0]) + sc * (b[:, 0] - a[:, 0])) / d
    centres = np.column_stack([ux, uy])
    radii = np.where(ok, np.hypot(*(a - centres).T), np.inf)
    return centres, radii


def _gradients(gray: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The image's intensity gradient (x, y) after a 1 px blur: where its edges face."""
    smooth = cv2.GaussianBlur(gray, (0, 0), 1.0)
    return cv2.Sobel(smooth, cv2.CV_32F, 1, 0, ksize=3), cv2.Sobel(smooth, cv2.CV_32F, 0, 1, ksize=3)


def _subpixel(gray: np.ndarray, points: np.ndarray, gx: np.ndarray, gy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Move integer edge points along the gradient (`_gradients`) to the mid-level crossing.
    Returns the refined points and a mask of those where a crossing was found."""
    xi, yi = points[:, 0].astype(int), points[:, 1].astype(int)
    g = np.column_stack([gx[yi, xi], gy[yi, xi]]).astype(float)
    norm = np.hypot(g[:, 0], g[:, 1])
    ok = norm > 1e-6
    n = g / np.where(ok, norm, 1.0)[:, None]
    t = np.arange(-PROFILE_HALF, PROFILE_HALF + 1e-9, 0.25)
    sx = (points[:, 0:1] + t[None, :] * n[:, 0:1]).astype(np.float32)
    sy = (points[:, 1:2] + t[None, :] * n[:, 1:2]).astype(np.float32)
    prof = cv2.remap(gray, sx, sy, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE).astype(float)
    lo, hi = prof[:, :3].mean(axis=1), prof[:, -3:].mean(axis=1)
    ok &= (hi - lo) > 1e-3 * max(float(gray.max() - gray.min()), 1e-12)
    f = prof - ((lo + hi) / 2.0)[:, None]          # rising along the gradient
    s = np.sign(f)
    cross = (s[:, :-1] <= 0) & (s[:, 1:] > 0)
    centre = len(t) // 2
    # the crossing nearest the contour point
    dist = np.where(cross, np.abs(np.arange(len(t) - 1) + 0.5 - centre), np.inf)
    j = np.argmin(dist, axis=1)
    ok &= np.isfinite(dist[np.arange(len(j)), j])
    f0, f1 = f[np.arange(len(j)), j], f[np.arange(len(j)), j + 1]
    frac = np.where(np.abs(f1 - f0) > 0, -f0 / np.where(np.abs(f1 - f0) > 0, f1 - f0, 1.0), 0.5)
    tc = t[j] + frac * (t[1] - t[0])
    return points + tc[:, None] * n, ok


def _coverage(points: np.ndarray, centre: np.ndarray) -> float:
    ang = np.sort(np.arctan2(points[:, 1] - centre[1], points[:, 0] - centre[0]))
    gaps = np.diff(np.concatenate([ang, [ang[0] + 2 * np.pi]]))
    return float(2 * np.pi - gaps.max())


def _noise_sigma(gray: np.ndarray) -> float:
    """The image's pixel noise σ [grey levels]: the robust spread of what a 2 px blur takes
    out (edges are too few to move a median), over every second pixel of every second row (the
    medians of a full 1024 px frame cost 30 ms; a quarter of its pixels leave the estimate's own
    spread at 0.2 %); never below a quantisation step's."""
    hf = (gray - cv2.GaussianBlur(gray, (0, 0), 2.0))[::2, ::2]
    return max(float(1.4826 * np.median(np.abs(hf - np.median(hf)))), 0.3)


def _edge_evidence(gray: np.ndarray, points: np.ndarray, centre: np.ndarray, gx: np.ndarray,
                   gy: np.ndarray) -> tuple[float, float, float]:
    """(support [rad], share aligned, contrast) of edge points on a circle about `centre`."""
    h, w = gray.shape
    xi = np.clip(np.round(points[:, 0]).astype(int), 0, w - 1)
    yi = np.clip(np.round(points[:, 1]).astype(int), 0, h - 1)
    g = np.column_stack([gx[yi, xi], gy[yi, xi]]).astype(float)
    n = g / np.maximum(np.hypot(g[:, 0], g[:, 1]), 1e-9)[:, None]
    radial = points - centre
    radial /= np.maximum(np.hypot(radial[:, 0], radial[:, 1]), 1e-9)[:, None]
    aligned = float(np.mean(np.abs(np.sum(n * radial, axis=1)) >= np.cos(np.radians(ALIGN_DEG))))
    bins = np.floor((np.arctan2(radial[:, 1], radial[:, 0]) + np.pi) / np.radians(SUPPORT_BIN_DEG))
    support = float(len(np.unique(bins)) * np.radians(SUPPORT_BIN_DEG))
    across = [cv2.remap(gray, (points[:, 0:1] + t * n[:, 0:1]).astype(np.float32),
                        (points[:, 1:2] + t * n[:, 1:2]).astype(np.float32), cv2.INTER_LINEAR,
                        borderMode=cv2.BORDER_REPLICATE).ravel() for t in (-PROFILE_HALF, PROFILE_HALF)]
    contrast = float(np.median(np.abs(across[1] - across[0]))) / _noise_sigma(gray)
    return min(support, 2 * np.pi), aligned, contrast


def find_circle(image: np.ndarray, radius_px: float | None = None, method: str = "geometric",
                radius_tolerance: float = 0.15, ransac_iterations: int = 400, undistort=None) -> CircleFit:
    """The hole edge in `image`: centre, radius, inliers, RMS. `SolverError` if none is found.
    `undistort(points) → points`, if given, maps the sub-pixel edge points out of the lens's
    distortion before the final fit: the circle is then the pinhole camera's."""
    if method not in METHODS:
        raise SolverError(f"unknown circle method {method!r}; choose one of {', '.join(METHODS)}")
    if method == "paper" and radius_px is None:
        raise SolverError("the paper's radius-constrained fit needs the expected radius (--radius-px)")
    if radius_px is not None and not (np.isfinite(radius_px) and radius_px > 2):
        raise SolverError(f"expected radius must be > 2 px, got {radius_px}")
    gray = to_gray(image)
    if min(gray.shape) < 16 or not np.isfinite(gray).all():
        raise SolverError(f"image of shape {gray.shape} is too small or not finite")
    arc_px = 0.6 * radius_px if radius_px else 120.0
    arcs = _contour_arcs(gray, arc_px)
    r_lo, r_hi = ((1 - radius_tolerance) * radius_px, (1 + radius_tolerance) * radius_px) \
        if radius_px else (5.0, 0.75 * max(gray.shape))
    hyps, useful = [], []
    for arc in arcs:                                   # pre-fit, keep the useful arcs
        c, r = kasa(arc)
        sagitta_ok = np.ptp(arc, axis=0).max() > 8
        # a short piece's radius is poorly determined: accept it on the band widened by 50 %
        if sagitta_ok and 0.67 * r_lo < r < 1.5 * r_hi:
            useful.append(arc)
            if r_lo <= r <= r_hi:
                hyps.append((c, r))
    if not useful:
        raise SolverError("no circle found: no contour arc of a plausible radius")
    pts = np.concatenate(useful)
    rng = np.random.default_rng(0)
    idx = rng.integers(0, len(pts), size=(ransac_iterations, 3))
    cs, rs = _circles_from_triples(pts, idx)
    keep = (rs >= r_lo) & (rs <= r_hi)
    centres = np.concatenate([np.array([h[0] for h in hyps]).reshape(-1, 2), cs[keep]])
    radii = np.concatenate([np.array([h[1] for h in hyps]), rs[keep]])
    if len(centres) == 0:
        raise SolverError("no circle found: no hypothesis of a plausible radius")
    best_count, best = -1, None
    for start in range(0, len(centres), 256):          # score in blocks to bound memory
        c, r = centres[start:start + 256], radii[start:start + 256]
        d = np.abs(np.hypot(pts[None, :, 0] - c[:, None, 0], pts[None, :, 1] - c[:, None, 1]) - r[:, None])
        counts = (d < PIXEL_BAND).sum(axis=1)
        k = int(np.argmax(counts))
        if counts[k] > best_count:
            best_count, best = int(counts[k]), (c[k], r[k])
    c, r = best
    for _ in range(2):                                 # polish the consensus on pixel points
        inl = pts[np.abs(np.hypot(*(pts - c).T) - r) < PIXEL_BAND]
        if len(inl) < MIN_POINTS:
            break
        c, r = fit_circle(inl)
    inl = pts[np.abs(np.hypot(*(pts - c).T) - r) < PIXEL_BAND]
    if len(inl) < MIN_POINTS:
        raise SolverError(f"no circle found: only {len(inl)} edge points agree on one circle")
    gx, gy = _gradients(gray)
    sub, ok = _subpixel(gray, inl, gx, gy)
    sub = sub[ok]
    on_image = sub   # the edge as the image has it: the acceptance tests read the image there
    if undistort is not None:
        sub = undistort(sub)
    if len(sub) < MIN_POINTS:
        raise SolverError("no circle found: the edge has no usable intensity profile")
    fixed = radius_px if method == "paper" else None
    c, r = fit_circle(sub, fixed)
    for _ in range(2):                                 # screen sub-pixel outliers, refit
        res = np.hypot(*(sub - c).T) - r
        sigma = 1.4826 * np.median(np.abs(res - np.median(res)))
        keep = np.abs(res) <= max(4.0 * sigma, 0.02)
        if keep.all() or keep.sum() < MIN_POINTS:
            break
        sub = sub[keep]
        c, r = fit_circle(sub, fixed)
    res = np.hypot(*(sub - c).T) - r
    rms = float(np.sqrt(np.mean(res ** 2)))
    coverage = _coverage(sub, c)   # reported; the test of the rim's extent is the binned support's
    support, aligned, contrast = _edge_evidence(gray, on_image, c if undistort is None else fit_circle(on_image)[0], gx, gy)
    if aligned < MIN_ALIGNED:
        raise SolverError(f"no circle found: the image's gradient is radial at only {aligned * 100:.0f} % of the "
                          f"edge points (a circle's edge: ≥ {MIN_ALIGNED * 100:.0f} %)")
    if support < MIN_COVERAGE:
        raise SolverError(f"no circle found: edge points on only {np.degrees(support):.0f}° of the rim "
                          f"(≥ {np.degrees(MIN_COVERAGE):.0f}° needed)")
    if rms > MAX_RMS_PX:
        held = f" with the radius held at {radius_px:g} px" if fixed is not None else ""
        raise SolverError(f"no circle found: the edge points fit a circle{held} only to {rms:.2f} px RMS "
                          f"(a circle's edge: ≤ {MAX_RMS_PX:g} px)")
    if contrast < MIN_CONTRAST:
        raise SolverError(f"no circle found: the edge stands only {contrast:.1f}× above the image's noise "
                          f"(≥ {MIN_CONTRAST:g}× needed)")
    return CircleFit(centre=np.asarray(c, float), radius=float(r), inliers=len(sub), rms=rms, coverage=coverage,
                     method=method, points=sub, support=support, aligned=aligned, contrast=contrast)
