"""Reading TSPLIB EUC_2D instances (benchmark data for `tour`; see ../shared/data/tsplib)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from twin.kernel.errors import DataError


def read_tsp(path: str | Path) -> tuple[str, np.ndarray]:
    """(name, coordinates (n, 2)) of a TSPLIB file with EDGE_WEIGHT_TYPE EUC_2D."""
    path = Path(path)
    name, coords, in_nodes = path.stem, [], False
    for lineno, line in enumerate(path.read_text().splitlines(), 1):
        s = line.strip()
        if not s or s == "EOF":
            continue
        if in_nodes:
            parts = s.split()
            try:
                coords.append((float(parts[1]), float(parts[2])))
            except (IndexError, ValueError):
                raise DataError(f"{path}:{lineno}: bad node line {s!r}") from None
        elif s.startswith("NAME"):
            name = s.split(":", 1)[1].strip()
        elif s.startswith("EDGE_WEIGHT_TYPE") and "EUC_2D" not in s:
            raise DataError(f"{path}:{lineno}: only EUC_2D instances are supported, got {s!r}")
        elif s.startswith("NODE_COORD_SECTION"):
            in_nodes = True
    if not coords:
        raise DataError(f"{path}: no NODE_COORD_SECTION")
    return name, np.array(coords)


def read_solutions(path: str | Path) -> dict[str, int]:
    """Best known lengths from TSPLIB's `solutions` file (`name : length` per line)."""
    out = {}
    for line in Path(path).read_text().splitlines():
        if ":" in line:
            k, v = line.split(":", 1)
            try:
                out[k.strip()] = int(v.split()[0])
            except (ValueError, IndexError):
                continue
    return out
