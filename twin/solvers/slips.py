"""What reading would make a gross error agree: a coordinate whose sign was lost, or one digit
misread (a transcription's or an OCR's slips: the docking paper's Table 1 lost two minus
signs, SPEC §9). A point named as a gross error is tried with each such reading of each of its
coordinates, on either side of the fit; a reading that puts it within the gross-error threshold
of the motion the other points agree on is named. It is offered, never applied: the points
stay as read, and the user decides."""

from __future__ import annotations

import dataclasses

import numpy as np

#: Most decimals a printed coordinate is read with [mm].
MAX_DECIMALS = 6


@dataclasses.dataclass(frozen=True)
class Slip:
    side: str          # "from" or "to"
    axis: str          # "x", "y" or "z"
    printed_mm: float
    reads_mm: float
    kind: str          # "sign" or "digit"
    residual: float    # the point's residual norm read so [m]


def decimals(values_mm: np.ndarray) -> int:
    """The decimals a set of coordinates was printed with: the fewest that hold every value."""
    v = np.asarray(values_mm, float).ravel()
    for d in range(MAX_DECIMALS + 1):
        if np.all(np.abs(np.round(v, d) - v) < 1e-9 * np.maximum(1.0, np.abs(v))):
            return d
    return MAX_DECIMALS


def readings(value_mm: float, d: int) -> list[tuple[float, str]]:
    """Every other reading of a value printed with `d` decimals: its sign lost or gained, each
    digit read as another, two adjacent digits swapped."""
    text = f"{abs(value_mm):.{d}f}"
    sign = -1.0 if value_mm < 0 else 1.0
    out = [(-value_mm, "sign")] if value_mm != 0 else []
    pos = [i for i, c in enumerate(text) if c.isdigit()]
    for i in pos:
        for c in "0123456789":
            if c != text[i]:
                out.append((sign * float(text[:i] + c + text[i + 1:]), "digit"))
    for i, j in zip(pos, pos[1:]):
        if j == i + 1 and text[i] != text[j]:
            out.append((sign * float(text[:i] + text[j] + text[i] + text[j + 1:]), "digit"))
    return out


def find_slips(a: np.ndarray, b: np.ndarray, i: int, fit, threshold: float, d_from: int, d_to: int) -> list[Slip]:
    """The readings of point i (a → b, in m) under which it agrees with `fit` within
    `threshold` [m], best first."""
    found = []
    for side, pts, d in (("from", a, d_from), ("to", b, d_to)):
        for k, axis in enumerate("xyz"):
            printed = float(pts[i, k] * 1e3)
            for value, kind in readings(round(printed, d), d):
                pa, pb = a[i].copy(), b[i].copy()
                (pa if side == "from" else pb)[k] = value * 1e-3
                r = float(np.linalg.norm(pb - fit.apply(pa[None])[0]))
                if r <= threshold:
                    found.append(Slip(side, axis, printed, value, kind, r))
    return sorted(found, key=lambda s: (s.kind != "sign", s.residual))
