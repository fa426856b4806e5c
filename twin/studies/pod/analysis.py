"""The POD curve from hit/miss data, as MIL-HDBK-1823A fits it: a binomial GLM of found against
log size (logit link; `statsmodels`), a90 where the fitted POD reaches 90 %, a90/95 where the
curve's one-sided 95 % lower confidence bound does (Wald: the linear predictor's standard error by
the delta method, the handbook's construction for hit/miss data). A POD that does not rise with
size has no a90; one that reaches 90 % only beyond the sizes tested is said to, not extrapolated.
The false-call rate is the share of defect-free parts with any call, with its Clopper–Pearson
interval."""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy.optimize import brentq
from scipy.special import expit

from twin.studies.montecarlo import share_ci
from scipy.stats import norm

#: The POD a90 is read at, and the confidence of a90/95's bound (one-sided).
POD_LEVEL, CONFIDENCE = 0.90, 0.95


def hit_miss(rows: list[dict], kind: str = "dent") -> tuple[np.ndarray, np.ndarray]:
    """Sizes [mm] (footprint radii) and found flags of every defect of `kind` in the rows."""
    a, hit = [], []
    for r in rows:
        k = 0
        while f"defect{k}.kind" in r:
            if r[f"defect{k}.kind"] == kind:
                a.append(float(r[f"defect{k}.radius_mm"]))
                hit.append(bool(r[f"defect{k}.found"]))
            k += 1
    return np.array(a), np.array(hit, bool)


def fit(a: np.ndarray, hit: np.ndarray) -> dict:
    """The logit GLM of hit on ln a: its two parameters, their covariance, a90 and a90/95 [mm]."""
    import statsmodels.api as sm

    a, hit = np.asarray(a, float), np.asarray(hit, float)
    out = {"n": int(a.size), "found": int(hit.sum()), "sizes_mm": [float(a.min()), float(a.max())] if a.size else None}
    if a.size < 10 or hit.all() or not hit.any():
        return out | {"fitted": False, "why": "every defect found" if a.size and hit.all() else
                      "no defect found" if a.size >= 10 else f"{a.size} defects: too few to fit"}
    from statsmodels.tools.sm_exceptions import PerfectSeparationWarning

    if a[hit > 0].min() > a[hit == 0].max():   # every hit larger than every miss: no slope to fit
        return out | {"fitted": False, "why": f"hits and misses separate by size (every dent of "
                      f"{a[hit > 0].min():.1f} mm or more found, none of {a[hit == 0].max():.1f} mm or less): more "
                      "dents between the two are needed"}
    X = sm.add_constant(np.log(a))
    with warnings.catch_warnings():
        warnings.simplefilter("error", PerfectSeparationWarning)
        warnings.filterwarnings("ignore", category=RuntimeWarning)
        res = sm.GLM(hit, X, family=sm.families.Binomial()).fit()
    b, cov = np.asarray(res.params, float), np.asarray(res.cov_params(), float)
    out |= {"fitted": True, "b0": float(b[0]), "b1": float(b[1]), "cov": cov.tolist(),
            "b1_p_value": float(res.pvalues[1])}
    if b[1] <= 0 or res.pvalues[1] > 0.05:
        return out | {"a90_mm": None, "a90_95_mm": None,
                      "why": "POD does not rise with size (slope ≤ 0 or not significant at 5 %)"}
    target = math.log(POD_LEVEL / (1 - POD_LEVEL))
    a90 = math.exp((target - b[0]) / b[1])
    z = norm.ppf(CONFIDENCE)

    def lower(x):   # the 95 % lower bound of the linear predictor at ln a = x, less the target
        v = np.array([1.0, x])
        return float(v @ b - z * math.sqrt(v @ cov @ v)) - target

    hi = math.log(a.max()) + 3.0   # a bound reached within e³ of the largest size tested, else none
    a9095 = math.exp(brentq(lower, math.log(a90), hi)) if lower(hi) > 0 else None
    return out | {"a90_mm": a90, "a90_95_mm": a9095,
                  "a90_within_sizes": bool(a.min() <= a90 <= a.max()),
                  "a90_95_within_sizes": bool(a9095 is not None and a9095 <= a.max())}


def curve(result: dict, sizes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """POD(a), and its 95 % two-sided band, at `sizes` [mm]."""
    b, cov = np.array([result["b0"], result["b1"]]), np.array(result["cov"])
    V = np.column_stack([np.ones_like(sizes), np.log(sizes)])
    eta = V @ b
    se = np.sqrt(np.einsum("ij,jk,ik->i", V, cov, V))
    return expit(eta), expit(eta - 1.96 * se), expit(eta + 1.96 * se)


def binned(a: np.ndarray, hit: np.ndarray, bins: int = 6) -> list[dict]:
    """The empirical POD in log-size bins, each with its Clopper–Pearson interval."""
    if a.size == 0:
        return []
    edges = np.geomspace(a.min(), a.max() * (1 + 1e-9), bins + 1)
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (a >= lo) & (a < hi)
        if m.any():
            out.append({"lo_mm": float(lo), "hi_mm": float(hi), "n": int(m.sum()), "found": int(hit[m].sum()),
                        "pod": float(hit[m].mean()), "ci95": list(share_ci(int(hit[m].sum()), int(m.sum())))})
    return out


def false_call_rate(rows: list[dict]) -> dict:
    """The share of parts with a call (defect-free parts: each call false), with its interval."""
    n = [r for r in rows if r.get("ok") and r.get("calls") is not None]
    called = sum(r["calls"] > 0 for r in n)
    if not n:
        return {"parts": 0, "called": 0, "rate": None, "ci95": None}
    return {"parts": len(n), "called": called, "rate": called / len(n), "ci95": list(share_ci(called, len(n)))}
