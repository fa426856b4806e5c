"""The quintic time law s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (zero velocity and acceleration at both
ends; docking paper eq. 14), shared by the hexapod's pose paths and the gantry's axis moves,
and the shortest duration that keeps a move of a given length within its limits."""

from __future__ import annotations

import numpy as np

#: Peaks of s(τ)'s first three derivatives over τ ∈ [0, 1]: 15/8, 10/√3, 60.
S1, S2, S3 = 1.875, 10.0 / np.sqrt(3.0), 60.0


def quintic(tau):
    """s(τ), for τ in [0, 1] (a float or an array)."""
    return tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)


def quintic_rate(tau):
    """ds/dτ = 30 τ² (1 − τ)²."""
    return 30.0 * tau**2 * (1.0 - tau) ** 2


def quintic_duration(distance: float, max_velocity: float, max_acceleration: float,
                     max_jerk: float | None = None) -> float:
    """The shortest quintic over `distance` whose peak velocity, acceleration (and jerk, if
    given) stay within the limits."""
    terms = [S1 * distance / max_velocity, np.sqrt(S2 * distance / max_acceleration)]
    if max_jerk is not None:
        terms.append(np.cbrt(S3 * distance / max_jerk))
    return max(terms)
