"""Point-set registration by SVD, per-point residuals and gross-error detection (SPEC §4.2).

`fit_transform` is Kabsch (rigid) or Umeyama (similarity) with the reflection guard: the
least-squares R, t (and scale s) with ``to ≈ s R from + t``. `robust_fit` adds what a
metrology engineer expects from a best-fit: every residual shown, and points whose residual
is incompatible with the others named as gross errors and left out of the final fit.

Gross-error detection starts from a consensus over 3-point subsets (all of them where the
points are few), scored a contrario (Moisan & Stival 2004, AC-RANSAC): the k points that fit
one motion to within ε are an accident with probability about (ε/L)^(3k − p) (L the points'
extent, p the model's parameters), and the set least likely to be one wins. It needs no
noise scale and survives any share of bad points that does not itself agree with one motion
(least median of squares, before, broke down at half: the docking paper's Table 1, three of six
points wrong, fitted at 45.5 mm with none named). Then, one point at a time,
each accepted point is tested by its leave-one-out residual (its distance from the fit to
the others) against the 99.99 % level of 3·F(3, dof) σ̂² (χ²(3) σ² if σ is known), σ̂ from
the others with their degrees of freedom; the worst failure is dropped, or else the best
passing rejected point is re-admitted, until nothing changes.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np

from twin.kernel.errors import SolverError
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
    #: The points that fit one other motion as closely as the rest fit theirs (two groups, not
    #: blunders): then no point is named a gross error and `consistent` is False.
    second_motion: np.ndarray | None = None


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

    core = consensus(a, b, model)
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
    second = _second_motion(a, b, model, ~core, max(threshold, floor))
    if second is not None:
        # the points left out agree with one another motion as closely as the kept ones with
        # theirs: two groups, not a few blunders among good points (issue 14)
        core = np.ones(n, bool)
        fit = _fit(a, b, model, core.astype(float))
        k = n
    consistent = per_dof = None
    if sigma is not None and 3 * k > params:
        dof = 3 * k - params
        q = float(np.sum(fit.norms[core] ** 2) / max(sigma, floor) ** 2)
        per_dof, consistent = q / dof, bool(q <= chi2_ppf(GROSS_ERROR_LEVEL, dof))
    if second is not None:
        consistent = False
    return RobustFit(fit, fit_all, np.flatnonzero(~core), s, max(threshold, floor), consistent, per_dof, second)


def _second_motion(a, b, model, left_out: np.ndarray, threshold: float) -> np.ndarray | None:
    """The points left out, if four or more of them fit one other motion within the kept
    points' own gross-error threshold (three points fit nearly any motion); else None."""
    idx = np.flatnonzero(left_out)
    if len(idx) < 4:
        return None
    other = _fit(a[idx], b[idx], model, np.ones(len(idx)))
    return idx if float(other.norms.max()) <= threshold else None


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


def _triple_fits(a: np.ndarray, b: np.ndarray, model: str) -> tuple[np.ndarray, np.ndarray]:
    """Every 3-point subset's fit at once (a batched Kabsch/Umeyama; thinned to MAX_SUBSETS,
    every k-th, where there are more; (near-)collinear triples skipped): (the subsets (K, 3),
    every point's residual norm under each fit (K, n))."""
    n = len(a)
    idx = np.array(list(itertools.combinations(range(n), 3)))
    if len(idx) > MAX_SUBSETS:  # deterministic thinning: every k-th subset
        idx = idx[:: len(idx) // MAX_SUBSETS + 1]
    A, B = a[idx], b[idx]                                   # (K, 3, 3)
    ca, cb = A.mean(axis=1), B.mean(axis=1)
    A0, B0 = A - ca[:, None], B - cb[:, None]
    sv = np.linalg.svd(A0, compute_uv=False)
    ok = sv[:, 1] > 1e-6 * sv[:, 0]                          # skip (near-)collinear triples
    idx, A0, B0, ca, cb = idx[ok], A0[ok], B0[ok], ca[ok], cb[ok]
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
    return idx, np.linalg.norm(b[None] - pred, axis=2)


def _log_nfa(norms: np.ndarray, params: int, extent: float, tests: int) -> tuple[np.ndarray, np.ndarray]:
    """For each fit (rows of `norms`, every point's residual under it): the a contrario score of
    its k best points, k = 3..n — log(tests · C(n, k) · (ε_k / L)^(3k − p)), ε_k the k-th
    smallest residual — and the points' order. Below 0 the consensus is meaningful."""
    from scipy.special import gammaln

    n = norms.shape[1]
    order = np.argsort(norms, axis=1)
    eps = np.take_along_axis(norms, order, axis=1)[:, 2:]            # ε_k, k = 3..n
    k = np.arange(3, n + 1)
    log_comb = gammaln(n + 1) - gammaln(k + 1) - gammaln(n - k + 1)
    ratio = np.maximum(eps, 1e-12 * extent) / extent
    return np.log(tests) + log_comb + (3 * k - params) * np.log(ratio), order


def consensus(a: np.ndarray, b: np.ndarray, model: str = "rigid") -> np.ndarray:
    """(n,) bool: the largest set of points that agree with one transform, found with no noise
    scale (module docstring): over every 3-point subset's fit and each k, the k best points
    least likely to agree by accident; refitted to them until the set stops changing. Every
    point where no set is meaningful (the points are too few, or none agree better than by
    chance)."""
    n = len(a)
    params = 6 if model == "rigid" else 7
    extent = 2.0 * float(np.linalg.norm(b - b.mean(axis=0), axis=1).max()) or 1.0
    idx, norms = _triple_fits(a, b, model)
    if not len(idx):
        return np.ones(n, bool)
    scores, order = _log_nfa(norms, params, extent, len(idx))
    f, j = np.unravel_index(int(np.argmin(scores)), scores.shape)
    if scores[f, j] >= 0.0:
        return np.ones(n, bool)
    core = np.zeros(n, bool)
    core[order[f, : j + 3]] = True
    for _ in range(n):   # refit to the set, and let the refitted motion choose its k again
        fit = _fit(a, b, model, core.astype(float))
        score, o = _log_nfa(fit.norms[None], params, extent, len(idx))
        new = np.zeros(n, bool)
        new[o[0, : int(np.argmin(score[0])) + 3]] = True
        if (new == core).all():
            break
        core = new
    return core
