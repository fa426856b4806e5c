"""Where a command writes: its output directory, made before anything runs, so that a run
never measures for a place it cannot write, and a place that cannot be written is one line
naming it (not a traceback at the end of the run)."""

from __future__ import annotations

import os
from pathlib import Path

from twin.kernel.errors import TwinError


def make_out_dir(path) -> Path:
    """`path` as a directory (made with its parents), writable, or a TwinError naming it."""
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise TwinError(f"{p}: cannot make the output directory there ({exc.strerror})") from None
    if not os.access(p, os.W_OK | os.X_OK):
        raise TwinError(f"{p}: the output directory is not writable")
    return p
