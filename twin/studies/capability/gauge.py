"""A measurement system's figures from paired (measured, true) values of one figure.

The twin knows each run's truth, so a measurement's error is measured − true, run by run: where
a shop measures a calibrated master, the twin has the part itself as its master. The decisions
studied here hold a figure that cannot be negative (a radial offset, a distance) to an upper
limit L, its natural lower bound 0; its tolerance T is then L (Bosch booklet 10 §3.1, a
one-sided characteristic with a natural limit).

- type-1 (Bosch booklet 10; VDA 5 §5.1): one part, the measurement repeated. Bias = mean error,
  repeatability s = its standard deviation; Cg = 0.2 T / (6 s) and Cgk = (0.1 T − |bias|) / (3 s),
  both ≥ 1.33 to be capable;
- reproducibility over parts and days (AIAG MSA's %GRR, with the twin's truth): σ_GRR the
  standard deviation of the error over cells drawn anew, σ_P the true figure's, %GRR = σ_GRR / TV
  with TV = √(σ_GRR² + σ_P²), ndc = 1.41 σ_P / σ_GRR;
- TUR: the distance from the nominal (0) to the limit over the expanded uncertainty U (95 %),
  L / U: the two-sided ±T's T / U (ANSI/NCSL Z540.3 §3.1's span over 2U).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import stats

#: Bosch booklet 10's shares of the tolerance: 20 % for the spread (6 s), 10 % for bias plus 3 s.
CG_SHARE, CGK_SHARE, CAPABLE = 0.2, 0.1, 1.33


def _ratio(num: float, den: float) -> float:
    if den > 0:
        return num / den
    return math.inf if num > 0 else (-math.inf if num < 0 else math.nan)


def type1(measured, true, tolerance: float, level: float = 0.95) -> dict:
    """Bias, repeatability (with its `level` interval: χ² on n − 1) and Cg, Cgk against `tolerance`."""
    e = np.asarray(measured, float) - np.asarray(true, float)
    n = e.size
    if n < 2:
        raise ValueError(f"a type-1 study needs at least 2 repeats, has {n}")
    bias, s = float(e.mean()), float(e.std(ddof=1))
    a = (1.0 - level) / 2.0
    s_ci = (s * math.sqrt((n - 1) / stats.chi2.ppf(1 - a, n - 1)), s * math.sqrt((n - 1) / stats.chi2.ppf(a, n - 1)))
    half = float(stats.t.ppf(1 - a, n - 1) * s / math.sqrt(n))
    cg = _ratio(CG_SHARE * tolerance, 6.0 * s)
    cgk = _ratio(CGK_SHARE * tolerance - abs(bias), 3.0 * s)
    return {"n": n, "bias": bias, "bias_ci": (bias - half, bias + half), "bias_significant": abs(bias) > half,
            "repeatability": s, "repeatability_ci": s_ci, "cg": cg, "cgk": cgk,
            "capable": bool(cg >= CAPABLE and cgk >= CAPABLE)}


def reproducibility(measured, true) -> dict:
    """σ_GRR, σ_P, %GRR and ndc over cells drawn anew (module docstring)."""
    m, t = np.asarray(measured, float), np.asarray(true, float)
    e = m - t
    s_grr, s_p = float(e.std(ddof=1)), float(t.std(ddof=1))
    tv = math.hypot(s_grr, s_p)
    return {"n": int(e.size), "bias": float(e.mean()), "sigma_grr": s_grr, "sigma_parts": s_p,
            "grr_percent": 100.0 * _ratio(s_grr, tv) if tv > 0 else math.nan,
            "ndc": int(math.floor(1.41 * s_p / s_grr)) if s_grr > 0 else math.inf,
            # the error's own 95 %: what the stated U should be (|error| quantile over the cells)
            "actual_u95": float(np.quantile(np.abs(e), 0.95))}


def tur(limit: float, u95: float) -> float:
    """L / U (module docstring): ∞ for a perfect measurement."""
    return _ratio(limit, u95)
