"""The variables of a design: named scenario keys with bounds (`KEY=LO:HI`) or choices
(`KEY=A,B,…`). A key whose base value is an integer stays an integer; a string key takes
choices only; an array takes whole arrays (`forks.receivers_m[2]=[…]|[…]`: a receiver's
candidate places). Keys may index into arrays (`igps.transmitters[2].position_m[2]`)."""

from __future__ import annotations

import dataclasses
import json

import numpy as np

from twin.kernel.errors import TwinError
from twin.scenario.schema import key_path, read_table


@dataclasses.dataclass(frozen=True)
class Variable:
    key: str
    lo: float = 0.0
    hi: float = 0.0
    integer: bool = False
    choices: tuple = ()
    base: object = None            # the value in the base scenario

    @property
    def bounds(self) -> tuple[float, float]:
        return (0.0, len(self.choices) - 1.0) if self.choices else (self.lo, self.hi)

    @property
    def integral(self) -> bool:
        return self.integer or bool(self.choices)

    def value(self, x: float):
        """The scenario value of the optimiser's coordinate x."""
        if self.choices:
            return self.choices[int(round(min(max(x, 0), len(self.choices) - 1)))]
        if self.integer:
            return int(round(x))
        return float(round(x, self.decimals))

    @property
    def decimals(self) -> int:
        """A real variable is set to a thousandth of its range (a stand-off of 80–200 mm to
        0.1 mm): finer is beyond what a cell is built to, and the objective cannot tell it."""
        return max(0, -int(np.floor(np.log10((self.hi - self.lo) / 1000.0))))

    def coordinate(self, value) -> float:
        """The optimiser's coordinate of a scenario value (the base layout's, for the start; a
        base that is none of the choices starts at the first)."""
        if self.choices:
            return float(self.choices.index(value)) if value in self.choices else 0.0
        return float(value)


def _base_value(table: dict, key: str, source: str):
    node = table
    for p in key_path(key, source):
        try:
            node = node[p]
        except (KeyError, IndexError, TypeError):
            raise TwinError(f"--vary {key}: no such key in {source}") from None
    return node


def parse(specs: list[str], scenario: str) -> list[Variable]:
    """`--vary` arguments → variables, checked against the scenario (one clear line each)."""
    if not specs:
        raise TwinError("twin design: give at least one --vary KEY=LO:HI (or KEY=A,B,…)")
    from pathlib import Path

    try:
        text = Path(scenario).read_text(encoding="utf-8")
    except OSError:
        raise TwinError(f"twin design: cannot read the scenario {scenario}") from None
    table = read_table(text, str(scenario))
    out, seen = [], set()
    for spec in specs:
        if "=" not in spec:
            raise TwinError(f"--vary {spec!r}: expected KEY=LO:HI or KEY=A,B,…")
        key, rng = (t.strip() for t in spec.split("=", 1))
        if key in seen:
            raise TwinError(f"--vary {key}: given twice")
        seen.add(key)
        base = _base_value(table, key, scenario)
        if isinstance(base, list):   # an array takes whole values: KEY=[…]|[…]
            try:
                choices = tuple(json.loads(c) for c in rng.split("|") if c.strip())
            except json.JSONDecodeError:
                raise TwinError(f"--vary {spec!r}: {key} is an array; give its choices as [..]|[..]") from None
            if len(choices) < 2 or any(not isinstance(c, list) or len(c) != len(base) for c in choices):
                raise TwinError(f"--vary {spec!r}: give at least two arrays of {len(base)} like the base's, "
                                "separated by |")
            out.append(Variable(key, 0.0, 0.0, False, choices, base))
            continue
        if isinstance(base, dict):
            raise TwinError(f"--vary {key}: a table; vary one of its keys")
        if ":" in rng and not isinstance(base, str):
            try:
                lo, hi = (float(v) for v in rng.split(":"))
            except ValueError:
                raise TwinError(f"--vary {spec!r}: LO:HI must be two numbers") from None
            if not lo < hi:
                raise TwinError(f"--vary {spec!r}: LO must be below HI")
            integer = isinstance(base, int) and not isinstance(base, bool)
            if integer and (lo != int(lo) or hi != int(hi)):
                raise TwinError(f"--vary {spec!r}: {key} is an integer; give integer bounds")
            out.append(Variable(key, lo, hi, integer, (), base))
            continue
        choices = tuple(v.strip() for v in rng.split(",") if v.strip())
        if len(choices) < 2:
            raise TwinError(f"--vary {spec!r}: give LO:HI, or at least two choices A,B")
        if not isinstance(base, str):
            try:
                choices = tuple(type(base)(float(c)) if isinstance(base, int) else float(c) for c in choices)
            except ValueError:
                raise TwinError(f"--vary {spec!r}: {key} is a number; its choices must be numbers") from None
        out.append(Variable(key, 0.0, 0.0, False, choices, base))
    return out
