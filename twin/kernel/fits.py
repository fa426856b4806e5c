"""The pin's fit in its bores (ISO 286), and the requirement it sets on a fork–lug joint.

A pin of diameter d passes through the two ear bores (D_e, the fork's axis) and the lug's
bore (D_l) while the lug-hole axis is at most

    e = (D_l,min − d_max) / 2 + (D_e,min − d_max) / 2

from the ears' axis, radially, at either lug face: the largest pin in the smallest bores,
each bore's clearance taken on its own side. ISO 1101 states coaxiality as the diameter of
the zone the axis must lie in, 2e; the twin's figure is the radial offset e, and reports say
both. Across the lug's thickness t the same clearance allows the axes a tilt of atan(e / t).

Limits are ISO 286-2:2010's: the standard tolerance grades IT6–IT9 and the fundamental
deviations of holes H and shafts f, g, h for nominal sizes over 10 up to 80 mm (Tables 1 and
the shafts' and holes' deviation tables). A class outside that table is refused by name.

Where the holes are left undersize and line-reamed through the ears and the lug after the part is
positioned (`ReamAllowance`), the requirement is the allowance instead: the reamer, guided by the
ears, cleans every hole up when its axis is within half the allowance of the reamer's.
"""

from __future__ import annotations

import dataclasses
import re

import numpy as np

from twin.kernel.errors import ScenarioError

#: Nominal size ranges (over, up to and including) [mm] and their standard tolerances [µm].
_RANGES_MM = ((10, 18), (18, 30), (30, 50), (50, 80))
_IT_UM = {6: (11, 13, 16, 19), 7: (18, 21, 25, 30), 8: (27, 33, 39, 46), 9: (43, 52, 62, 74)}
#: Shafts' upper deviation es [µm] per range (lower: es − IT); holes H have EI = 0.
_SHAFT_ES_UM = {"f": (-16, -20, -25, -30), "g": (-6, -7, -9, -10), "h": (0, 0, 0, 0)}


def _parse(spec: str, where: str) -> tuple[float, str, int]:
    """(nominal [mm], letter, grade) of "30 H8"."""
    m = re.fullmatch(r"\s*(\d+(?:\.\d+)?)\s*([A-Za-z])(\d+)\s*", spec)
    if not m:
        raise ScenarioError(f"{where}{spec!r} is not an ISO 286 size (a nominal diameter in mm and a class: \"30 H8\")")
    return float(m.group(1)), m.group(2), int(m.group(3))


def limits(spec: str, where: str = "") -> tuple[float, float]:
    """(smallest, largest) diameter [m] of an ISO 286 size such as "30 H8" or "30 f7"."""
    size, letter, grade = _parse(spec, where)
    k = next((i for i, (lo, hi) in enumerate(_RANGES_MM) if lo < size <= hi), None)
    if k is None or grade not in _IT_UM or (letter != "H" and letter not in _SHAFT_ES_UM):
        raise ScenarioError(f"{where}{spec!r}: the twin's ISO 286-2 table holds holes H and shafts f, g, h, "
                            f"grades IT6–IT9, over 10 up to 80 mm")
    it = _IT_UM[grade][k]
    lo_um, hi_um = (0, it) if letter == "H" else (_SHAFT_ES_UM[letter][k] - it, _SHAFT_ES_UM[letter][k])
    return (size * 1e3 + lo_um) * 1e-6, (size * 1e3 + hi_um) * 1e-6


def nominal(spec: str, where: str = "") -> float:
    """The nominal diameter [m] of an ISO 286 size."""
    return _parse(spec, where)[0] * 1e-3


@dataclasses.dataclass(frozen=True)
class PinFit:
    """The pin, the lug's bore and the ears' bores, each (smallest, largest) [m]."""

    pin: tuple[float, float]
    lug_bore: tuple[float, float]
    ear_bore: tuple[float, float]
    text: str = ""        # the sizes as the drawing states them
    kind = "fit"          # what the sign-off asks: will the pin go in

    def __post_init__(self):
        if self.pin[1] >= min(self.lug_bore[0], self.ear_bore[0]):
            raise ScenarioError("joints: the largest pin does not enter the smallest bore (an interference fit, "
                                "not a pin to insert)")

    @property
    def radial_offset(self) -> float:
        """The largest radial offset of the lug-hole axis from the ears' at which the largest
        pin still enters the smallest bores [m]."""
        return (self.lug_bore[0] - self.pin[1]) / 2.0 + (self.ear_bore[0] - self.pin[1]) / 2.0

    @property
    def coaxiality_zone(self) -> float:
        """The same as ISO 1101 states coaxiality: the diameter of its zone [m]."""
        return 2.0 * self.radial_offset

    def tilt(self, lug_thickness: float) -> float:
        """The tilt between the axes the same clearance allows across the lug [rad]."""
        return float(np.arctan(self.radial_offset / lug_thickness))


@dataclasses.dataclass(frozen=True)
class ReamAllowance:
    """The lug's and ears' holes drilled `allowance` [m] undersize on the diameter and line-reamed
    to the final bore after positioning, on the ears' axis: every hole's wall is cut when its axis
    lies within allowance / 2 of the reamer's, radially, at each lug face. The same interface as
    `PinFit`, so that the sign-off reads either."""

    allowance: float
    text: str = ""
    kind = "ream"         # what the sign-off asks: will the reamer clean every hole up

    @property
    def radial_offset(self) -> float:
        return self.allowance / 2.0

    @property
    def coaxiality_zone(self) -> float:
        return 2.0 * self.radial_offset

    def tilt(self, lug_thickness: float) -> float:
        return float(np.arctan(self.radial_offset / lug_thickness))
