"""Point-set registration by SVD, per-point residuals and gross-error detection (SPEC §4.2).

`fit_transform` is Kabsch (rigid) or Umeyama (similarity) with the reflection guard: the
least-squares R, t (and scale s) with ``to ≈ s R from + t``. `robust_fit` adds what a
metrology engineer expects from a best-fit: every residual shown, and points whose residual
is incompatible with the others named as gross errors and left out of the final fit.

Gross-error detection: least median of squares over 3-point subsets gives a fit that
survives up to ⌊(n−3)/2⌋ bad points (an ordinary fit spreads one bad point over all
residuals) and a robust noise scale that picks a starting set. Then, one point at a time,
each accepted point is tested by its leave-one-out residual (its distance from the fit to
the others) against the 99.99 % level of 3·F(3, dof) σ̂² (χ²(3) σ² if σ is known), σ̂ from
the others with their degrees of freedom; the worst failure is dropped, or else the best
passing rejected point is re-admitted, until nothing changes.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np

from twin.errors import SolverError
from twin.solvers.quantiles import chi2_ppf, f_ppf

MODELS = ("rigid", "similarity")
#: Collinearity test: the smallest singular value of the centred points relative to the largest.
COLLINEAR_RATIO = 1e-9
#: Probability level of the test on a good point's leave-one-out residual: 1 in 10⁴ good
#: points is flagged (gross errors of interest are tens of σ, so a strict level loses none).
GROSS_ERROR_LEVEL = 0.9999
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
    #: With σ given: Σ|r|²/σ² of the accepted points against χ²(3n − p) at the gross-error
    #: level — False when the points that were kept still do not fit one transform within σ
    #: (then they are mutually inconsistent, not a few blunders among good points). None
    #: without σ (σ is then estimated from the residuals themselves).
    consistent: bool | None = None
    chi2_per_dof: float | None = None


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
    it, σ is estimated from the accepted points with their degrees of freedom. Needs ≥ 5
    points for any detection (with 4, one bad point cannot be told from the others)."""
    a, b = check_points(from_pts, to_pts)
    fit_all = fit_transform(a, b, model)
    n = len(a)
    params = 6 if model == "rigid" else 7
    floor = 1e-9 * float(np.linalg.norm(a - a.mean(axis=0), axis=1).max())
    if n < 5:
        s = sigma if sigma is not None else _sigma(fit_all.norms, n, params)
        return RobustFit(fit_all, fit_all, np.array([], int), s, np.inf)

    best = _lmeds(a, b, model)
    # Robust scale of the least-median fit (|r|²/σ² ~ χ²(3), small-sample factor of
    # Rousseeuw & Leroy): it only picks the starting set.
    s0 = float(np.sqrt(np.median(best.norms ** 2) / chi2_ppf(0.5, 3))) * (1 + 5 / (n - 3))
    s0 = sigma if sigma is not None else s0
    core = best.norms <= max(np.sqrt(chi2_ppf(GROSS_ERROR_LEVEL, 3)) * s0, floor)
    if core.sum() < 4:
        core = best.norms <= np.sort(best.norms)[3]
    for _ in range(2 * n):
        changed = False
        # leave-one-out test of every accepted point: its residual from the fit without it,
        # against σ estimated without it
        worst, worst_stat = None, 1.0
        for i in np.flatnonzero(core) if core.sum() > 4 else []:
            rest = core.copy()
            rest[i] = False
            stat = _outlier_statistic(a, b, model, rest, i, sigma, params, floor)
            if stat > worst_stat:
                worst, worst_stat = i, stat
        if worst is not None:
            core[worst] = False
            changed = True
        else:
            # re-admit the best rejected point if it passes against the accepted ones
            out = np.flatnonzero(~core)
            stats = [_outlier_statistic(a, b, model, core, i, sigma, params, floor) for i in out]
            if stats and min(stats) <= 1.0:
                core[out[int(np.argmin(stats))]] = True
                changed = True
        if not changed:
            break
    fit = _fit(a, b, model, core.astype(float))
    k = int(core.sum())
    s = sigma if sigma is not None else _sigma(fit.norms[core], k, params)
    threshold = _critical(s, k, params, sigma is not None)
    consistent = per_dof = None
    if sigma is not None and 3 * k > params:
        dof = 3 * k - params
        q = float(np.sum(fit.norms[core] ** 2) / max(sigma, floor) ** 2)
        per_dof, consistent = q / dof, bool(q <= chi2_ppf(GROSS_ERROR_LEVEL, dof))
    return RobustFit(fit, fit_all, np.flatnonzero(~core), s, max(threshold, floor), consistent, per_dof)


def _critical(s: float, m: int, params: int, known: bool) -> float:
    """Residual norm at the `GROSS_ERROR_LEVEL` for a point at the centroid of m fitted points."""
    return float(np.sqrt(_quantile(m, params, known) * (1 + 1.0 / m)) * s)


def _quantile(m: int, params: int, known: bool) -> float:
    dof = 3 * m - params
    return float(chi2_ppf(GROSS_ERROR_LEVEL, 3) if known
                 else 3 * f_ppf(GROSS_ERROR_LEVEL, 3, max(dof, 1)))


def _outlier_statistic(a, b, model, rest, i, sigma, params, floor) -> float:
    """Leave-one-out test of point i against the fit to `rest`: its residual e_i in the metric
    of its prediction covariance σ²(I + R(I/m + [q]ₓ J⁻¹ [q]ₓᵀ)Rᵀ) (q: the point from the
    centroid, J: the points' inertia tensor — far points have more leverage), over the
    critical value (> 1: reject)."""
    m = int(rest.sum())
    if 3 * m - params < 1 and sigma is None:
        return 0.0
    fit = _fit(a, b, model, rest.astype(float))
    s = sigma if sigma is not None else _sigma(fit.norms[rest], m, params)
    c = a[rest].mean(axis=0)
    Q = a[rest] - c
    J = np.sum(Q * Q) * np.eye(3) - Q.T @ Q
    q = a[i] - c
    qx = np.array([[0, -q[2], q[1]], [q[2], 0, -q[0]], [-q[1], q[0], 0]])
    C = np.eye(3) + fit.R @ (np.eye(3) / m + qx @ np.linalg.solve(J, qx.T)) @ fit.R.T
    e = fit.residuals[i]
    d2 = float(e @ np.linalg.solve(C, e))
    return float(np.sqrt(d2 / _quantile(m, params, sigma is not None)) / max(s, floor))


def _sigma(norms: np.ndarray, n: int, params: int) -> float:
    """Per-axis σ from residual norms: Σ|r|² / (3n − params)."""
    dof = 3 * n - params
    return float(np.sqrt(np.sum(norms ** 2) / dof)) if dof > 0 else 0.0


def _lmeds(a: np.ndarray, b: np.ndarray, model: str) -> Fit:
    """The 3-point-subset fit with the least median squared residual over all points
    (all subsets fitted at once: a batched Kabsch/Umeyama)."""
    n = len(a)
    idx = np.array(list(itertools.combinations(range(n), 3)))
    if len(idx) > MAX_SUBSETS:  # deterministic thinning: every k-th subset
        idx = idx[:: len(idx) // MAX_SUBSETS + 1]
    A, B = a[idx], b[idx]                                   # (K, 3, 3)
    ca, cb = A.mean(axis=1), B.mean(axis=1)
    A0, B0 = A - ca[:, None], B - cb[:, None]
    sv = np.linalg.svd(A0, compute_uv=False)
    ok = sv[:, 1] > 1e-6 * sv[:, 0]                          # skip (near-)collinear triples
    if not ok.any():
        return _fit(a, b, model, np.ones(n))
    A0, B0, ca, cb = A0[ok], B0[ok], ca[ok], cb[ok]
    H = np.einsum("kni,knj->kij", A0, B0)
    U, S, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(np.einsum("kji,kjl->kil", Vt, np.swapaxes(U, 1, 2))))
    d[d == 0] = 1.0
    D = np.zeros((len(d), 3, 3))
    D[:, 0, 0] = D[:, 1, 1] = 1.0
    D[:, 2, 2] = d
    R = np.swapaxes(Vt, 1, 2) @ D @ np.swapaxes(U, 1, 2)
    scale = np.ones(len(d))
    if model == "similarity":
        scale = (S[:, 0] + S[:, 1] + d * S[:, 2]) / np.sum(A0 * A0, axis=(1, 2))
    t = cb - scale[:, None] * np.einsum("kij,kj->ki", R, ca)
    pred = scale[:, None, None] * np.einsum("kij,nj->kni", R, a) + t[:, None, :]
    med = np.median(np.sum((b[None] - pred) ** 2, axis=2), axis=1)
    k = int(np.argmin(med))
    w = np.zeros(n)
    w[idx[ok][k]] = 1.0
    return _fit(a, b, model, w)
