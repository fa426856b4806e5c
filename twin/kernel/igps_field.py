"""The form of the iGPS's systematic angle field (issue 13): per transmitter, for azimuth and for
elevation, a sum over a fixed basis of the beam direction (A, E) — azimuth harmonics cos kA,
sin kA of orders 1–3 (rotor and fan-beam errors repeat with the rotation) and a term linear in
elevation (fan-beam tilt). The instrument draws the coefficients (`twin.instruments.igps`);
the joint estimator carries them as nuisance parameters with the same stated 1σ
(`twin.solvers.joint`). One definition for both."""

from __future__ import annotations

import numpy as np

#: Azimuth harmonic orders.
ORDERS = (1, 2, 3)
#: Basis functions: cos kA, sin kA per order, then √3·E/E_max (RMS 1 over a uniform ±E_max).
SIZE = 2 * len(ORDERS) + 1
#: Variance shares: each harmonic pair and the elevation term carry the same share.
SHARES = len(ORDERS) + 1


def basis(az: np.ndarray, el: np.ndarray, el_max: float) -> np.ndarray:
    """(…, SIZE) basis at beam directions (az, el) [rad]."""
    az, el = np.asarray(az, float), np.asarray(el, float)
    terms = [f(k * az) for k in ORDERS for f in (np.cos, np.sin)]
    terms.append(np.sqrt(3.0) * el / el_max)
    return np.stack(terms, axis=-1)


def coefficient_sigma(field_rms: float) -> float:
    """1σ of each coefficient for a field whose RMS over directions is `field_rms` [rad]."""
    return field_rms / np.sqrt(SHARES)
