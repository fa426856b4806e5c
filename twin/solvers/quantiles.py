"""Quantiles of the χ², F, binomial and beta distributions, the same numbers as `scipy.stats`
(χ²'s ppf is 2·gammaincinv(ν/2, p), F's is fdtri, beta's betaincinv, the binomial's the
smallest k whose CDF reaches p), from `scipy.special`.

Why not `scipy.stats` itself: importing it costs 0.8 s on these machines (it builds every
distribution's docstring), paid by every study worker before its first trial.
"""

from __future__ import annotations

import numpy as np
from scipy import special


def chi2_ppf(p: float, dof: float) -> float:
    """x with P(χ²(dof) ≤ x) = p."""
    return float(2.0 * special.gammaincinv(dof / 2.0, p))


def f_ppf(p: float, dfn: float, dfd: float) -> float:
    """x with P(F(dfn, dfd) ≤ x) = p."""
    return float(special.fdtri(dfn, dfd, p))


def binom_ppf(p: float, n: int, prob: float) -> int:
    """The smallest k with P(Binomial(n, prob) ≤ k) ≥ p."""
    return int(np.searchsorted(special.bdtr(np.arange(n + 1), n, prob), p))


def beta_ppf(p: float, a: float, b: float) -> float:
    """x with P(Beta(a, b) ≤ x) = p."""
    return float(special.betaincinv(a, b, p))
