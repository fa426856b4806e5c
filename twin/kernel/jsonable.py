"""Values as JSON's own types, for strict JSON (`allow_nan=False`): what a run log or a study's
results hold (dataclasses, numpy arrays and scalars, tuples, paths)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path


def plain(value):
    """JSON's types from dataclasses, numpy arrays and scalars, tuples; NaN and ∞ as null."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if hasattr(value, "tolist"):
        return plain(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, Path):
        return str(value)
    return value
