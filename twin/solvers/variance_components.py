"""Variance components of an adjustment (issue 27): how much worse (or better) each observation
group is than its stated 1σ, estimated from the adjustment's own residuals, and the global test
of the whole model.

Helmert's method (Koch, *Parameter Estimation and Hypothesis Testing in Linear Models*, §3.6;
iterated, it is REML for normal observations): with the rows whitened by their stated σ, the
true covariance of the observations is Σ = Σ_k θ_k P_k (P_k selects group k; rows outside every
group — priors one does not question — keep θ = 1). For any weights W = Σ(θ)⁻¹,
M = W − W J (JᵀWJ)⁻¹ JᵀW gives E[vᵀ W P_k W v] = Σ_l θ_l tr(M P_k M P_l) exactly, so θ solves
S θ = q; iterated to convergence, cov(θ̂) = 2 S⁻¹.

A factor's interval is Satterthwaite's: θ̂ ν/θ ~ χ²_ν with ν = 2θ̂²/var θ̂ (for a group on its
own, ν is its redundancy). A group whose ν is below `MIN_DOF` cannot be told apart from the
others, or from the parameters that absorb it: it is reported inseparable, held at its stated
σ, and not guessed."""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy import special

from twin.solvers.quantiles import chi2_ppf

#: Fewest equivalent degrees of freedom of a separable factor: at ν = 8 the factor is known to
#: ±50 % (1σ, √(2/ν)), enough to tell a datasheet from an instrument twice as bad (θ = 4).
MIN_DOF = 8.0
#: The global test's and the intervals' level.
ALPHA = 0.05
#: The Helmert iteration stops when no factor moves by more than this (relative: far inside
#: any factor's interval), or after ITERATIONS; a factor is kept above FLOOR so that its group's weight stays finite.
TOLERANCE, ITERATIONS, FLOOR = 1e-4, 100, 1e-4


@dataclasses.dataclass(frozen=True)
class Component:
    name: str
    factor: float                       # θ̂: the group's variance over its stated one (σ × √θ̂)
    interval_95: tuple[float, float]    # Satterthwaite's, on θ
    dof: float                          # ν, its equivalent degrees of freedom
    rows: int
    separable: bool                     # False: held at 1, its θ not estimable from these data

    def as_dict(self) -> dict:
        return {"group": self.name, "variance_factor": self.factor if self.separable else None,
                "interval_95": list(self.interval_95) if self.separable else None, "dof": self.dof,
                "rows": self.rows, "separable": self.separable,
                "worse_than_stated": bool(self.separable and self.interval_95[0] > 1.0)}


@dataclasses.dataclass(frozen=True)
class GlobalTest:
    """Baarda's global test: vᵀPv under the stated σ against χ² of the redundancy."""

    chi2: float
    dof: int
    p_value: float

    @property
    def passed(self) -> bool:
        return self.p_value >= ALPHA

    def as_dict(self) -> dict:
        return {"chi2": self.chi2, "dof": self.dof, "chi2_per_dof": self.chi2 / max(self.dof, 1),
                "p_value": self.p_value, "passed": self.passed}


def global_test(r: np.ndarray, n_params: int) -> GlobalTest:
    """r: every whitened residual in use (observations and priors); n_params: the parameters."""
    dof = max(len(r) - n_params, 1)
    t = float(r @ r)
    return GlobalTest(t, dof, float(special.gammaincc(dof / 2.0, t / 2.0)))


def estimate(J: np.ndarray, r: np.ndarray, groups: dict[str, np.ndarray]) -> list[Component]:
    """The variance factor of each group of rows, from the whitened Jacobian J (rows, params) and
    residuals r at the adjustment under the stated σ (the linearised model is re-weighted here,
    so the caller solves once). Rows in no group keep their stated σ."""
    J, r = np.asarray(J, float), np.asarray(r, float)
    names = [g for g in groups if len(groups[g])]
    G = np.zeros((len(r), len(names)))
    for k, g in enumerate(names):
        G[np.asarray(groups[g], int), k] = 1.0
    alone = _redundancy(J) @ G
    # a group's ν cannot exceed its redundancy: those below MIN_DOF are inseparable at once
    free = [k for k in range(len(names)) if alone[k] >= MIN_DOF]
    theta = np.ones(len(free))
    while True:
        theta, S = _helmert(J, r, G[:, free], theta)
        dof = _dof(theta, S)
        if not free or dof.min() >= MIN_DOF:
            break
        worst = int(np.argmin(dof))   # the least separable group held at 1, the others again
        free.pop(worst)
        theta = np.delete(theta, worst)
    out = []
    for k, g in enumerate(names):
        rows = int(G[:, k].sum())
        if k in free:
            i = free.index(k)
            out.append(Component(g, float(theta[i]), interval(float(theta[i]), float(dof[i])), float(dof[i]), rows, True))
        else:
            out.append(Component(g, 1.0, (np.nan, np.nan), float(alone[k]), rows, False))
    return out


def interval(theta: float, dof: float) -> tuple[float, float]:
    return (theta * dof / chi2_ppf(1.0 - ALPHA / 2.0, dof), theta * dof / chi2_ppf(ALPHA / 2.0, dof))


def row_scale(n_rows: int, groups: dict[str, np.ndarray], factors: dict[str, float]) -> np.ndarray:
    """The whitening multiplier of every row, 1/√θ of its group (1 outside every group)."""
    s = np.ones(n_rows)
    for g, rows in groups.items():
        s[np.asarray(rows, int)] = 1.0 / np.sqrt(factors.get(g, 1.0))
    return s


def _helmert(J, r, G, theta):
    """Helmert's equations S θ = q iterated from θ; G (rows, groups) the groups' indicators."""
    S = np.zeros((G.shape[1], G.shape[1]))
    if not G.shape[1]:
        return theta, S
    fixed = 1.0 - G.sum(axis=1)
    for _ in range(ITERATIONS):
        w = fixed + G @ (1.0 / theta)
        JW = J * w[:, None]
        N_inv = np.linalg.pinv(J.T @ JW)
        M = np.diag(w) - JW @ N_inv @ JW.T
        Wv = w * (r - J @ (N_inv @ (JW.T @ r)))
        M2G = (M * M) @ G
        S = G.T @ M2G
        q = G.T @ (Wv * Wv) - M2G.T @ fixed
        new = np.maximum(np.linalg.lstsq(S, q, rcond=1e-12)[0], FLOOR)
        done = np.all(np.abs(new - theta) <= TOLERANCE * np.maximum(new, 1.0))
        theta = new
        if done:
            break
    return theta, S


def _dof(theta, S):
    var = 2.0 * np.diag(np.linalg.pinv(S, rcond=1e-12))
    with np.errstate(divide="ignore"):
        return np.where(var > 0, 2.0 * theta ** 2 / var, 0.0)


def _redundancy(J) -> np.ndarray:
    """Each row's redundancy number, 1 − h_ii under the stated σ: what it can tell alone."""
    N_inv = np.linalg.pinv(J.T @ J)
    return 1.0 - np.einsum("ij,jk,ik->i", J, N_inv, J)
