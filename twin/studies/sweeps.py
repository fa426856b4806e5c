"""A study's arguments at the door: its sweep points and its trial and worker counts."""

from __future__ import annotations

import itertools

from twin.kernel.errors import TwinError


def parse_sweeps(sweeps: list[str]) -> list[tuple[tuple[str, float], ...]]:
    """`KEY=V1,V2,…` (repeatable) → the cartesian product of sweep points."""
    axes = []
    for s in sweeps or []:
        if "=" not in s:
            raise TwinError(f"--sweep {s!r}: expected KEY=V1,V2,…")
        key, values = s.split("=", 1)
        try:
            # an integer as written stays one: integer keys (dock.igps_sweeps) are sweepable
            vals = [int(v) if v.strip().lstrip("+-").isdigit() else float(v) for v in values.split(",") if v.strip()]
        except ValueError:
            raise TwinError(f"--sweep {s!r}: the values must be numbers") from None
        if not vals:
            raise TwinError(f"--sweep {s!r}: no values")
        axes.append([(key.strip(), v) for v in vals])
    return [tuple(p) for p in itertools.product(*axes)] if axes else [()]


def check_counts(trials, workers, lo: int, hi: int) -> None:
    if isinstance(trials, bool) or not isinstance(trials, int) or not lo <= trials <= hi:
        raise TwinError(f"--trials {trials!r} is not valid (valid: an integer from {lo} to {hi})")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise TwinError(f"--workers {workers!r} is not valid (valid: an integer of at least 1)")
