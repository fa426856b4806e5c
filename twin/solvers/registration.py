"""Point-set registration by SVD, per-point residuals and gross-error detection (SPEC §4.2).

`fit_transform` is Kabsch (rigid) or Umeyama (similarity) with the reflection guard: the
least-squares R, t (and scale s) with ``to ≈ s R from + t``. `robust_fit` adds what a
metrology engineer expects from a best-fit: every residual shown, and points whose residual
is incompatible with the others named as gross errors and left out of the final fit.

Gross-error detection: least median of squares over 3-point subsets finds a clean core
(it survives up to ⌊(n−3)/2⌋ bad points, where an ordinary fit spreads one bad point over
all residuals), then a forward search re-admits every point whose residual from the core
fit is within a χ²(3) bound of the noise σ, estimated from the core (or given).
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
from scipy.stats import chi2

from twin.errors import SolverError

MODELS = ("rigid", "similarity")
#: Collinearity test: the smallest singular value of the centred points relative to the largest.
COLLINEAR_RATIO = 1e-9
#: Probability level of the χ²(3) bound on a good point's squared residual / σ².
GROSS_ERROR_LEVEL = 0.999
#: Largest number of 3-point subsets tried (all of them for n ≤ 22 points).
MAX_SUBSETS = 1500


@dataclasses.dataclass(frozen=True)
class Fit:
    R: np.ndarray            # (3, 3)
    t: np.ndarray            # (3,)
    scale: float             # 1.0 for rigid
    residuals: np.ndarray    # (n, 3): to − (s R from + t), for every input point
    used: np.ndarray         # (n,) bool: points the transform was fitted to

    @property
    def T(self) -> np.ndarray:
        """4×4 with the scale folded into the rotation block (a pure rigid T when scale = 1)."""
        T = np.eye(4)
        T[:3, :3] = self.scale * self.R
        T[:3, 3] = self.t
        return T

    @property
    def norms(self) -> np.ndarray:
        return np.linalg.norm(self.residuals, axis=1)

    @property
    def rms(self) -> float:
        """RMS of the 3-D residual norms over the points used in the fit."""
        return float(np.sqrt(np.mean(self.norms[self.used] ** 2)))

    def apply(self, points: np.ndarray) -> np.ndarray:
        return self.scale * np.asarray(points, float) @ self.R.T + self.t


@dataclasses.dataclass(frozen=True)
class RobustFit:
    fit: Fit                   # the fit without the gross errors
    fit_all: Fit               # the plain fit to every point
    gross_errors: np.ndarray   # indices of the points judged to be gross errors
    sigma: float               # per-axis noise σ used for the test [m]
    threshold: float           # residual norm above which a point is a gross error [m]


def check_points(from_pts: np.ndarray, to_pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Validated float (n, 3) arrays: same length, ≥ 3 points, finite, not collinear."""
    a = np.asarray(from_pts, float)
    b = np.asarray(to_pts, float)
    if a.ndim != 2 or a.shape[1] != 3 or a.shape != b.shape:
        raise SolverError(f"point sets must both be (n, 3), got {a.shape} and {b.shape}")
    if len(a) < 3:
        raise SolverError(f"a 3-D fit needs at least 3 matched points, got {len(a)}")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise SolverError("point coordinates must be finite")
    for name, pts in (("FROM", a), ("TO", b)):
        sv = np.linalg.svd(pts - pts.mean(axis=0), compute_uv=False)
        if sv[0] == 0.0 or sv[1] < COLLINEAR_RATIO * sv[0]:
            raise SolverError(f"the {name} points are collinear (or coincident): the rotation "
                              "about their line is undetermined")
    return a, b


def fit_transform(from_pts: np.ndarray, to_pts: np.ndarray, model: str = "rigid",
                  weights: np.ndarray | None = None) -> Fit:
    """Least-squares ``to ≈ s R from + t`` (Kabsch/Umeyama with the reflection guard)."""
    if model not in MODELS:
        raise SolverError(f"unknown fit model {model!r}; choose one of {', '.join(MODELS)}")
    a, b = check_points(from_pts, to_pts)
    w = np.ones(len(a)) if weights is None else np.asarray(weights, float)
    return _fit(a, b, model, w)


def _fit(a: np.ndarray, b: np.ndarray, model: str, w: np.ndarray) -> Fit:
    used = w > 0
    wn = w / w.sum()
    ca, cb = wn @ a, wn @ b
    A, B = a - ca, b - cb
    H = (A * wn[:, None]).T @ B                       # cross-covariance Σ w a bᵀ
    U, S, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(Vt.T @ U.T)) or 1.0     # reflection guard
    D = np.diag([1.0, 1.0, d])
    R = Vt.T @ D @ U.T
    scale = 1.0
    if model == "similarity":
        var_a = float(wn @ np.sum(A * A, axis=1))
        scale = float(np.sum(S * np.diag(D)) / var_a)
    t = cb - scale * R @ ca
    residuals = b - (scale * a @ R.T + t)
    return Fit(R=R, t=t, scale=scale, residuals=residuals, used=used)


def robust_fit(from_pts: np.ndarray, to_pts: np.ndarray, model: str = "rigid",
               sigma: float | None = None) -> RobustFit:
    """Fit, name the gross errors, and fit again without them.

    `sigma` is the per-axis measurement noise [m] if known (e.g. the instrument's); without
    it, σ is estimated from the clean core with its degrees of freedom. Needs ≥ 4 points
    for any detection (3 points fit exactly and have no redundancy)."""
    a, b = check_points(from_pts, to_pts)
    fit_all = fit_transform(a, b, model)
    n = len(a)
    params = 6 if model == "rigid" else 7
    bound = float(np.sqrt(chi2.ppf(GROSS_ERROR_LEVEL, 3)))
    scale_floor = 1e-9 * float(np.linalg.norm(a - a.mean(axis=0), axis=1).max())
    if n < 5:  # 4 points: 12 equations, 6 unknowns, but one bad point cannot be isolated
        s = sigma if sigma is not None else _sigma(fit_all.norms, n, params)
        return RobustFit(fit_all, fit_all, np.array([], int), s, max(bound * s, scale_floor))

    core = _lmeds_core(a, b, model)
    for _ in range(n):  # forward search until the inlier set is stable
        fit = _fit(a, b, model, core.astype(float))
        s = sigma if sigma is not None else _sigma(fit.norms[core], int(core.sum()), params)
        threshold = max(bound * s, scale_floor)
        new = fit.norms <= threshold
        if new.sum() < 3:
            new = core
        if np.array_equal(new, core):
            break
        core = new
    fit = _fit(a, b, model, core.astype(float))
    return RobustFit(fit, fit_all, np.flatnonzero(~core), s, threshold)


def _sigma(norms: np.ndarray, n: int, params: int) -> float:
    """Per-axis σ from residual norms: Σ|r|² / (3n − params)."""
    dof = 3 * n - params
    return float(np.sqrt(np.sum(norms ** 2) / dof)) if dof > 0 else 0.0


def _lmeds_core(a: np.ndarray, b: np.ndarray, model: str) -> np.ndarray:
    """Inliers of the 3-point-subset fit with the least median squared residual."""
    n = len(a)
    subsets = list(itertools.combinations(range(n), 3))
    if len(subsets) > MAX_SUBSETS:  # deterministic thinning: every k-th subset
        subsets = subsets[:: len(subsets) // MAX_SUBSETS + 1]
    best, best_med = None, np.inf
    h = (n + 4) // 2  # the median index of the LMedS estimator for 3-point fits
    w = np.zeros(n)
    for idx in subsets:
        sub = a[list(idx)]
        sv = np.linalg.svd(sub - sub.mean(axis=0), compute_uv=False)
        if sv[1] < 1e-6 * sv[0]:
            continue
        w[:] = 0.0
        w[list(idx)] = 1.0
        fit = _fit(a, b, model, w)
        med = np.partition(fit.norms ** 2, h - 1)[h - 1]
        if med < best_med:
            best, best_med = fit, med
    if best is None:
        return np.ones(n, bool)
    # Keep the h best points as the core: robust scale from them seeds the forward search.
    order = np.argsort(best.norms)
    core = np.zeros(n, bool)
    core[order[:h]] = True
    return core
