"""A study's rows → each decision's capability: the type-1 study (point 0: one as-built cell,
the instruments' random errors drawn anew), the reproducibility study (point 1: cells drawn
anew), the TUR, and the decision risks under each guard band, modelled (`risk`) and as the
cell's own decisions fell (counted, with Clopper–Pearson intervals)."""

from __future__ import annotations

import numpy as np

from twin.studies.capability import gauge, risk
from twin.studies.montecarlo import share_ci

TYPE1, REPRO = 0, 1
#: The TUR a decision is called capable at (ANSI/NCSL Z540.3's older 4:1 rule).
TUR_CAPABLE = 4.0


def _pairs(rows, d) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """measured, true, U, limit of the rows that carry the decision (a run that docked)."""
    keep = [r for r in rows if all(isinstance(r.get(k), (int, float)) for k in (d.measured, d.true, d.u95, d.limit))]
    col = lambda k: np.array([r[k] for r in keep], float)  # noqa: E731
    return col(d.measured), col(d.true), col(d.u95), col(d.limit)


def _counted(m, t, u, lim) -> dict:
    """The cell's own decisions (accepted: measured + U ≤ L) against the truth."""
    acc, out = m + u <= lim, t > lim
    n = int(m.size)
    fa, fr = int(np.sum(acc & out)), int(np.sum(~acc & ~out))
    return {"n": n, "accepted": int(acc.sum()), "truly_in": int((~out).sum()),
            "false_accept": fa, "false_accept_share": fa / n if n else None, "false_accept_ci": share_ci(fa, n) if n else None,
            "false_reject": fr, "false_reject_share": fr / n if n else None, "false_reject_ci": share_ci(fr, n) if n else None}


def _risks(t, limit: float, a: float, bias: float, sigma: float) -> dict:
    """A guard band's global risks; at A ≤ 0 no reading of a figure ≥ 0 passes (nothing is accepted,
    every part in is rejected: exactly, where the normal model would let negative readings pass)."""
    if not np.isfinite(a):
        return {"acceptance_limit": None}
    if a <= 0:
        return {"acceptance_limit": a, "no_reading_passes": True, "accepted": 0.0, "false_accept": 0.0,
                "false_reject": float(np.mean(t <= limit)), "truly_in": float(np.mean(t <= limit)),
                "out_of_accepted": None}
    return {"acceptance_limit": a, **risk.global_risks(t, limit, a, bias, sigma)}


def decision(rows, d, target_pfa: float) -> dict:
    """One decision's figures [mm inside; the caller rounds]; where a study has too few docked runs,
    the reason instead."""
    one = [r for r in rows if r["point"] == TYPE1]
    many = [r for r in rows if r["point"] == REPRO]
    m1, t1, u1, l1 = _pairs(one, d)
    m, t, u, lim = _pairs(many, d)
    if m1.size < 2 or m.size < 2:
        return {"name": d.name, "figure": d.figure or d.name, "text": d.text, "runs_docked": int(m1.size),
                "cells_docked": int(m.size),
                "reason": "fewer than 2 docked runs in the type-1 or the reproducibility study"}
    limit = float(np.median(lim))
    u_stated = float(np.median(u))
    t1s = gauge.type1(m1, t1, limit)
    rep = gauge.reproducibility(m, t)
    bias, sigma = rep["bias"], rep["sigma_grr"]
    limits = risk.acceptance_limits(limit, u_stated, target_pfa, t, bias, sigma)
    risks = {name: _risks(t, limit, a, bias, sigma) for name, a in limits.items()}
    x = float(np.median(m1))
    return {"name": d.name, "figure": d.figure or d.name, "text": d.text, "limit": limit, "u95_stated": u_stated, "u95_stated_type1": float(np.median(u1)),
            "type1": t1s, "reproducibility": rep,
            "tur_stated": gauge.tur(limit, u_stated), "tur_actual": gauge.tur(limit, rep["actual_u95"]),
            # the verdict: Z540.3's 4:1 on the U the cell states (the type-1 and risk figures beside it)
            "capable": bool(gauge.tur(limit, u_stated) >= TUR_CAPABLE),
            "risks": risks, "counted": _counted(m, t, u, lim),
            "specific": {"measured": x, "true_median": float(np.median(t1)),
                         # as the cell states its measurement (unbiased, U = 1.96 σ) and as it is
                         "stated": risk.specific_risk(x, limit, 0.0, float(np.median(u1)) / 1.96),
                         "actual": risk.specific_risk(x, limit, t1s["bias"], t1s["repeatability"])},
            "oc": {"true": t.tolist(), "accepted": (m + u <= lim).tolist()}}


def analyse(rows, decisions, target_pfa: float) -> list[dict]:
    """Each decision the cell made in some run (one whose instrument it lacks, none)."""
    return [decision(rows, d, target_pfa) for d in decisions if any(d.measured in r for r in rows)]
