"""Quantiles of the χ² and F distributions, the same numbers as `scipy.stats` (its own
formulas: χ²'s ppf is 2·gammaincinv(ν/2, p), F's is fdtri), from `scipy.special`.

Why not `scipy.stats` itself: importing it costs 0.8 s on these machines (it builds every
distribution's docstring), paid by every study worker before its first trial.
"""

from __future__ import annotations

from scipy import special


def chi2_ppf(p: float, dof: float) -> float:
    """x with P(χ²(dof) ≤ x) = p."""
    return float(2.0 * special.gammaincinv(dof / 2.0, p))


def f_ppf(p: float, dfn: float, dfd: float) -> float:
    """x with P(F(dfn, dfd) ≤ x) = p."""
    return float(special.fdtri(dfn, dfd, p))
