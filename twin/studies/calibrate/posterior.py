"""A source's factor on its stated 1σ, from the scatter of its repeats: the posterior on a grid,
its prior the hyper-prior the hidden worlds are drawn from (issue 43: each factor log-uniform
over 0.3–3, the datasheet's value near its middle)."""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.studies.calibrate.repeats import Scatter

#: The factors a source may have against its datasheet: the prior's support.
PRIOR = (0.3, 3.0)
#: The grid in log factor: its step (4e-4) is 1/30 of the narrowest posterior a run gives.
GRID = np.exp(np.linspace(np.log(PRIOR[0]), np.log(PRIOR[1]), 6001))


@dataclasses.dataclass(frozen=True)
class Factor:
    median: float
    lo95: float
    hi95: float
    cdf: np.ndarray   # the posterior's distribution function on GRID

    def at(self, factor: float) -> float:
        """P(factor' ≤ factor | the logs): uniform over worlds drawn from the prior when the
        inference is right (simulation-based calibration)."""
        return float(np.interp(np.log(factor), np.log(GRID), self.cdf))

    def quantile(self, p: float) -> float:
        return float(np.exp(np.interp(p, self.cdf, np.log(GRID))))


def factor(s: Scatter, sigma: float, resolution: float = 0.0) -> Factor:
    """The posterior of f given the pooled scatter `s` of readings whose variance is
    (f σ)² + q²/12 (σ the stated 1σ, q the resolution they are read to): S ~ var · χ²_ν."""
    var = (GRID * sigma) ** 2 + resolution ** 2 / 12.0
    logp = -0.5 * s.dof * np.log(var) - 0.5 * s.squares / var   # log-uniform prior: flat on this grid
    p = np.exp(logp - logp.max())
    cdf = np.cumsum(p)
    cdf = (cdf - cdf[0]) / (cdf[-1] - cdf[0])
    f = Factor(0.0, 0.0, 0.0, cdf)
    return dataclasses.replace(f, median=f.quantile(0.5), lo95=f.quantile(0.025), hi95=f.quantile(0.975))
