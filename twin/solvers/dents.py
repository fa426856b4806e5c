"""Finding local form defects (dents, bumps) among an inspection's measured points (issue 45).

Each feature line's deviations u are fitted by a polynomial in its chord coordinate, robustly
(Huber's M-estimator, then Tukey's biweight from it, by iteratively reweighted least squares
with each point's stated standard uncertainty as its scale), so that a few points in a defect do
not pull the line. A point's residual against its line, in units of its uncertainty, is its
statistic z; a point is called where |z| exceeds the threshold. The threshold is the (1 − α)
quantile of a part's largest |z| over defect-free parts (`threshold`, given their statistics):
a defect-free part is then called with probability α, the stated false-call rate. Called points
next to each other on a line are one call.

Data only: the points' chord coordinates, lines, deviations and stated uncertainties. The smooth
manufacturing error is what the polynomial takes; a defect is what it cannot.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.kernel.errors import SolverError

#: The polynomial of a feature line: degree 5 in the chord coordinate. On 17 points of the
#: default's smooth field (0.25 mm 1σ, wavelengths 0.33–1 m, 20 parts) it leaves 2.8 µm RMS of the
#: field, 23 µm at most (degree 4: 11 and 81 µm, whose tails set a threshold 3× higher).
DEGREE = 5
#: The M-estimators' tuning constants (95 % efficiency at the normal: Huber 1.345, Tukey 4.685).
HUBER_C, TUKEY_C = 1.345, 4.685
ITERATIONS = 30


def _design(s: np.ndarray, degree: int) -> np.ndarray:
    """Legendre polynomials of the chord coordinate s ∈ [0, 1] (well conditioned at degree 4)."""
    return np.polynomial.legendre.legvander(2.0 * np.asarray(s, float) - 1.0, degree)


def _irls(X: np.ndarray, y: np.ndarray, weight, beta: np.ndarray) -> np.ndarray:
    """Batched IRLS: X (B, m, p), y (B, m) in units of each point's σ; `weight(r)` the
    M-estimator's weights of the standardised residuals."""
    for _ in range(ITERATIONS):
        r = y - np.einsum("bmp,bp->bm", X, beta)
        w = weight(r)
        A = np.einsum("bmp,bm,bmq->bpq", X, w, X) + 1e-12 * np.eye(X.shape[2])
        b = np.einsum("bmp,bm,bm->bp", X, w, y)
        beta = np.linalg.solve(A, b[..., None])[..., 0]
    return beta


def _huber(r):
    a = np.abs(r)
    return np.where(a <= HUBER_C, 1.0, HUBER_C / np.maximum(a, 1e-300))


def _tukey(r):
    return np.where(np.abs(r) < TUKEY_C, (1.0 - (r / TUKEY_C) ** 2) ** 2, 0.0)


def line_statistics(s: np.ndarray, u: np.ndarray, sigma: np.ndarray, degree: int = DEGREE) -> np.ndarray:
    """z (B, m): each point's residual from its line's robust polynomial over its σ, for B lines
    of m points each (s the chord coordinates, u the deviations, sigma their stated standard
    uncertainties, all (B, m) [m]). Lines with fewer points than the polynomial needs are an
    error."""
    s, u, sigma = (np.atleast_2d(np.asarray(a, float)) for a in (s, u, sigma))
    if s.shape != u.shape or s.shape != sigma.shape:
        raise SolverError(f"dents: chord coordinates {s.shape}, deviations {u.shape} and σ {sigma.shape} differ")
    if s.shape[1] <= degree + 1:
        raise SolverError(f"dents: a line of {s.shape[1]} points cannot show a defect beside a degree-{degree} "
                          f"polynomial (it needs at least {degree + 2})")
    if not np.all(sigma > 0):
        raise SolverError("dents: every point's stated σ must be positive")
    X = _design(s, degree) / sigma[..., None]
    y = u / sigma
    beta = np.linalg.solve(np.einsum("bmp,bmq->bpq", X, X), np.einsum("bmp,bm->bp", X, y)[..., None])[..., 0]
    beta = _irls(X, y, _huber, beta)   # from least squares: Huber's objective is convex
    beta = _irls(X, y, _tukey, beta)
    return y - np.einsum("bmp,bp->bm", X, beta)


def threshold(null_maxima: np.ndarray, false_call_rate: float) -> float:
    """The |z| a call needs: the (1 − α) quantile of the largest |z| of defect-free parts."""
    null_maxima = np.asarray(null_maxima, float)
    if not 0.0 < false_call_rate < 1.0:
        raise SolverError(f"dents: the false-call rate {false_call_rate!r} must be between 0 and 1")
    if null_maxima.size < 2.0 / false_call_rate:
        raise SolverError(f"dents: {null_maxima.size} defect-free parts cannot set a {false_call_rate:.0%} "
                          f"threshold (it needs at least {int(np.ceil(2.0 / false_call_rate))})")
    return float(np.quantile(null_maxima, 1.0 - false_call_rate, method="higher"))


@dataclasses.dataclass(frozen=True)
class Call:
    line: int
    points: tuple[int, ...]      # indices into the line's points, consecutive
    peak: int                    # the point of largest |z|
    z: float                     # its z (the sign: < 0 a dent, > 0 a bump)


def calls(z: np.ndarray, tau: float) -> list[Call]:
    """The calls of z (B, m) at threshold tau: runs of consecutive points above it on a line."""
    out = []
    for b, row in enumerate(np.atleast_2d(z)):
        above = np.abs(row) > tau
        j = 0
        while j < len(row):
            if not above[j]:
                j += 1
                continue
            k = j
            while k + 1 < len(row) and above[k + 1] and np.sign(row[k + 1]) == np.sign(row[j]):
                k += 1
            pts = tuple(range(j, k + 1))
            peak = max(pts, key=lambda i: abs(row[i]))
            out.append(Call(b, pts, peak, float(row[peak])))
            j = k + 1
    return out
