"""Named-point CSV files (`name,x,y,z` in mm), read strictly.

Every problem is one `DataError` naming the file, the row and the column. Coordinates are
converted to metres on the way in (SI inside, mm only at the edges).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from twin.kernel.errors import DataError

COLUMNS = ("name", "x", "y", "z")


def read_points(path: str | Path) -> tuple[list[str], np.ndarray]:
    """(names, points (n, 3) [m]) from a `name,x,y,z` CSV in mm (extra columns ignored)."""
    names, pts, _ = _read(Path(path))
    return names, pts


def read_named(path: str | Path, expected: tuple[str, ...], what: str) -> np.ndarray:
    """Points (len(expected), 3) [m] in the order of `expected`, from a `name,x,y,z` CSV that
    holds exactly those names: an unknown name is an error on its row, a missing one on the
    file; `what` says whose points they are (for the message)."""
    path = Path(path)
    names, pts, lines = _read(path)
    for name, line in zip(names, lines):
        if name not in expected:
            raise DataError(f"{path}:{line}: point {name!r} is not one of {what} "
                            f"({', '.join(expected)})")
    missing = [n for n in expected if n not in names]
    if missing:
        raise DataError(f"{path}: lacks {what} {', '.join(missing)}")
    return pts[[names.index(n) for n in expected]]


def _read(path: Path) -> tuple[list[str], np.ndarray, list[int]]:
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise DataError(f"{path}: cannot read: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise DataError(f"{path}: not a UTF-8 text file") from None
    rows = list(csv.reader(text.splitlines()))
    rows = [(i, r) for i, r in enumerate(rows, 1) if any(c.strip() for c in r)
            and not r[0].lstrip().startswith("#")]
    if not rows:
        raise DataError(f"{path}: empty file; expected a header {','.join(COLUMNS)}")
    header_line, header = rows[0]
    header = [h.strip().lower() for h in header]
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        raise DataError(f"{path}:{header_line}: header lacks column(s) {', '.join(missing)}; "
                        f"expected {','.join(COLUMNS)}")
    col = {c: header.index(c) for c in COLUMNS}
    names, pts, lines, seen = [], [], [], {}
    for line, row in rows[1:]:
        if len(row) < len(header):
            raise DataError(f"{path}:{line}: {len(row)} fields, the header has {len(header)}")
        name = row[col["name"]].strip()
        if not name:
            raise DataError(f"{path}:{line}: empty point name")
        if name in seen:
            raise DataError(f"{path}:{line}: duplicate point name {name!r} (first on line {seen[name]})")
        seen[name] = line
        xyz = []
        for c in ("x", "y", "z"):
            cell = row[col[c]].strip()
            try:
                v = float(cell)
            except ValueError:
                raise DataError(f"{path}:{line}: column {c} of {name!r} is not a number: {cell!r}") from None
            if not math.isfinite(v):
                raise DataError(f"{path}:{line}: column {c} of {name!r} is not finite: {cell!r}")
            xyz.append(v * 1e-3)
        names.append(name)
        pts.append(xyz)
        lines.append(line)
    if not pts:
        raise DataError(f"{path}: no points after the header")
    return names, np.array(pts), lines


def match(names_a: list[str], pts_a: np.ndarray, names_b: list[str], pts_b: np.ndarray
          ) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Points present in both sets, in the order of the first."""
    index_b = {n: i for i, n in enumerate(names_b)}
    common = [n for n in names_a if n in index_b]
    ia = [names_a.index(n) for n in common]
    ib = [index_b[n] for n in common]
    return common, pts_a[ia], pts_b[ib]
