"""A joint's coaxiality from a bore probe's gaps (`instruments/bore_probe.py`): pure geometry.

Opposite probes at a station give the lug bore's centre offset from the mandrel's axis along
their line, (g(0°) − g(180°)) / 2 and (g(90°) − g(270°)) / 2 (exact for a circular bore); the two
stations, extrapolated linearly to the lug's faces (y = ±t/2 in the fork frame), give the
offset at each face, the radial coaxiality `solvers.joints` rates. Its uncertainty per axis at a
face: the mandrel's centring (it carries every station alike) and the readings' noise and
quantisation through the difference and the extrapolation; U (95 %) is the radial `RADIAL_95` of
that, as `joints.coaxiality_95`.
"""

from __future__ import annotations

import numpy as np

from twin.solvers.joints import RADIAL_95


def face_offsets(gaps: np.ndarray, stations: np.ndarray, thickness: float) -> np.ndarray:
    """(2 faces, 2 axes) the lug bore's offset (fork x, z) at its faces −y, +y [m], from the
    gaps (2 stations, 4 probes at 0°, 90°, 180°, 270°) [m] read at `stations` (y) [m]."""
    g = np.asarray(gaps, float)
    e = np.stack([(g[:, 0] - g[:, 2]) / 2.0, (g[:, 1] - g[:, 3]) / 2.0], axis=1)   # (station, axis)
    y1, y2 = stations
    return np.array([e[0] + (y - y1) / (y2 - y1) * (e[1] - e[0]) for y in (-thickness / 2.0, thickness / 2.0)])


def coaxiality_95(stations: np.ndarray, thickness: float, noise: float, resolution: float, centring: float) -> float:
    """U (95 %) of a face's coaxiality [m] from the probe's stated 1σs [m] (module docstring)."""
    y1, y2 = stations
    w2 = (thickness / 2.0 - y1) / (y2 - y1)
    reading = noise ** 2 + resolution ** 2 / 12.0
    per_axis = np.sqrt(centring ** 2 + ((1.0 - w2) ** 2 + w2 ** 2) * reading / 2.0)
    return float(RADIAL_95 * per_axis)


def coaxiality(gaps, stations, thickness: float, noise: float, resolution: float, centring: float) -> dict:
    """The joint's coaxiality at each face and its worst, with U (95 %) [m]."""
    faces = np.hypot(*face_offsets(gaps, stations, thickness).T)
    return {"faces": [float(v) for v in faces], "worst": float(faces.max()),
            "u95": coaxiality_95(stations, thickness, noise, resolution, centring)}
