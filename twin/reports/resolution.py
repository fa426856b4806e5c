"""A figure at the resolution it means (SPEC §8): the smallest step any report prints is
0.1 µm and 1e-5° (the goldens' tolerances sit 10× below it, issue 22); a share is given to
0.01 %. The unit comes from a label ("true ΔP mm", "fork 1 α °") or a key ("…_mm",
"…_deg"); a figure without one keeps 4 significant digits."""

from __future__ import annotations

RESOLUTION = {"mm": ".4f", "µm": ".1f", "°": ".5f", "%": ".2f"}


def unit_of(label: str) -> str | None:
    """The unit a header, a row label or a key names, if any."""
    words = label.replace("_mm", " mm").replace("_um", " µm").replace("_deg", " °").split()
    return next((u for u in RESOLUTION if u in words), None)


def figure(v, unit: str | None) -> str:
    """`v` at its unit's resolution ("—" for none; a text as it is)."""
    if isinstance(v, str):
        return v
    return "—" if v is None else format(v, RESOLUTION.get(unit, ".4g"))
