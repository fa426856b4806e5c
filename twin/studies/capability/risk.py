"""The risk of a conformity decision (JCGM 106:2012): a figure Y ≥ 0 held to an upper limit L,
accepted when its measured value is at most the acceptance limit A (a guard band L − A).

The measurement is modelled as the figure plus a normal error (bias b, σ); the process is the
distribution of the true figure, given as the values the twin's runs drew (each value weighted
equally: the expectation over the simulated process, exactly, not a fitted curve). Then, with
P_acc(y) = Φ((A − y − b) / σ):
- global false accept (consumer's) risk: E[1(Y > L) P_acc(Y)], §9.5.2;
- global false reject (producer's) risk: E[1(Y ≤ L) (1 − P_acc(Y))];
- conditional false accept (§9.5.3): the global one over P(accepted), the share of accepted parts out;
- specific risk of one measured value x (§9.3, the measurement alone): P(Y > L | x) = 1 − Φ((L − x + b) / σ).
Guard bands from the TUR (`sun`: Sandia's suncal, `guardband_tur`): RSS, Dobbert's managed
guard band (PFA ≤ 2 % whatever the process), NCSLI RP-10; ISO 14253-1's (A = L − U) is the
cell's own rule; and the one that meets a stated false-accept risk (found by root search).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import optimize, stats


def accept_probability(y, a: float, bias: float, sigma: float) -> np.ndarray:
    """P(measured ≤ A | true y): the decision's operating characteristic."""
    y = np.asarray(y, float)
    if sigma <= 0:
        return (y + bias <= a).astype(float)
    return stats.norm.cdf((a - y - bias) / sigma)


def global_risks(true_values, limit: float, a: float, bias: float, sigma: float) -> dict:
    """False accept and false reject over the process the true values sample (module docstring)."""
    y = np.asarray(true_values, float)
    p = accept_probability(y, a, bias, sigma)
    out = y > limit
    fa, acc = float(np.mean(np.where(out, p, 0.0))), float(np.mean(p))
    return {"false_accept": fa, "false_reject": float(np.mean(np.where(out, 0.0, 1.0 - p))),
            "accepted": acc, "truly_in": float(np.mean(~out)),
            # of the parts accepted, the share out (JCGM 106's conditional risk: the sign-off's)
            "out_of_accepted": fa / acc if acc > 0 else None}


def specific_risk(measured: float, limit: float, bias: float, sigma: float) -> float:
    """P(Y > L | x): the chance that the figure measured x is out (module docstring)."""
    if sigma <= 0:
        return float(measured - bias > limit)
    return float(1.0 - stats.norm.cdf((limit - measured + bias) / sigma))


def guard_band_for(true_values, limit: float, bias: float, sigma: float, target_pfa: float) -> float:
    """The acceptance limit A at which the global false accept risk is `target_pfa` (at most L:
    where accepting at L already meets it, L); NaN if the process has no value out of limit."""
    y = np.asarray(true_values, float)
    if not np.any(y > limit):
        return limit
    pfa = lambda a: global_risks(y, limit, a, bias, sigma)["false_accept"] - target_pfa  # noqa: E731
    if pfa(limit) <= 0:
        return limit
    lo = float(y.min()) - bias - 10.0 * max(sigma, 1e-12)
    return float(optimize.brentq(pfa, lo, limit, xtol=1e-12 * max(limit, 1e-9)))


def acceptance_limits(limit: float, u95: float, target_pfa: float, true_values, bias: float, sigma: float) -> dict:
    """Each guard band's acceptance limit A [the figure's unit] (NaN where the rule has none)."""
    from suncal.risk import guardband_tur as sun

    t = limit / u95 if u95 > 0 else math.inf
    out = {"none (accept to the limit)": limit, "ISO 14253-1 (L − U, the cell's rule)": limit - u95}
    for name, rule in (("RSS", sun.rss), ("Dobbert (managed, PFA ≤ 2 %)", sun.dobbert), ("NCSLI RP-10", sun.rp10)):
        if math.isinf(t):
            out[name] = limit
            continue
        with np.errstate(invalid="ignore"):
            factor = float(rule(t)) if t > 1.0 else math.nan   # every one is for a TUR above 1
        out[name] = factor * limit
    out[f"false accept {target_pfa * 100:g} %"] = guard_band_for(true_values, limit, bias, sigma, target_pfa)
    return out
