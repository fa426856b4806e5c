"""What run logs say of a source's white noise: the scatter of readings repeated while nothing
is commanded to move (`jobs.Repeated`), about a straight line in time through each set of
repeats (what is still settling, or rising with the shop's temperature, drifts over 20 ms to
0.5 s; the line takes that out), pooled as a sum of squares and its degrees of freedom — the
sufficient statistics of a normal variance."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
from scipy import stats

#: A read whose scatter the others make this improbable is not at rest (F test, one-sided).
REJECT_P = 1e-3


@dataclasses.dataclass(frozen=True)
class Scatter:
    squares: float   # Σ over the repeated sets of their residual squares about a line in time [SI²]
    dof: int         # Σ (n − 2)
    sets: int        # sets of three or more repeats

    def __add__(self, other: "Scatter") -> "Scatter":
        return Scatter(self.squares + other.squares, self.dof + other.dof, self.sets + other.sets)


NONE = Scatter(0.0, 0, 0)


def scatter(records, instruments: str, gap_s: float, min_repeats: int = 3) -> Scatter:
    """The pooled scatter of each (instrument, target, quantity) read again within `gap_s` of its
    last reading with no command between: a command moves something, and a gap or the
    instrument's fault ends a set. A set of fewer than `min_repeats` is a read its procedure
    broke off (a plunger still arriving on its face faults, and the procedure reads again),
    not a repeat of a cell at rest: it is not counted. Nor is a read (the sets that start
    together: one procedure's read of all its instruments) whose scatter the other reads make
    improbable (`REJECT_P`, an F test against their pooled variance): a part still settling when
    its procedure reads (seen: a first plunger read scattering 1–6 µm where the later reads of
    the same run scatter 0.5–0.8 µm)."""
    match = re.compile(instruments).fullmatch
    sets: dict[tuple, list[float]] = {}
    last: dict[tuple, float] = {}
    found: list[tuple[float, float, int]] = []   # each set's (start, residual squares, degrees of freedom)

    def close(key):
        values = sets.pop(key, None)
        if values and len(values) >= max(min_repeats, 3):
            t, x = np.asarray(values).T
            A = np.column_stack([np.ones_like(t), t - t.mean()])
            r = x - A @ np.linalg.lstsq(A, x, rcond=None)[0]
            found.append((float(t[0]), float(r @ r), len(x) - 2))

    for rec in records:
        if rec["record"] == "command":
            for key in list(sets):
                close(key)
            continue
        if rec["record"] != "reading" or not match(rec["instrument"]):
            continue
        for i, v in enumerate(rec["value"] or [None] * len(rec["quantities"])):
            key = (rec["instrument"], rec["target"], i)
            if v is None:
                close(key)
                continue
            if key in last and rec["t_s"] - last[key] > gap_s:
                close(key)
            sets.setdefault(key, []).append((rec["t_s"], v))
            last[key] = rec["t_s"]
    for key in list(sets):
        close(key)
    return _at_rest(found)


def _at_rest(found: list[tuple[float, float, int]]) -> Scatter:
    """The reads pooled, less those the others make improbable: from the median read's
    variance, reject and re-pool until the kept reads stop changing."""
    if not found:
        return NONE
    t0, ss, dof = np.array(found).T
    read = np.unique(np.round(t0, 4), return_inverse=True)[1]   # the sets a read started together
    rss, rdof = np.bincount(read, ss), np.bincount(read, dof)
    sets = np.bincount(read)
    var = rss / rdof
    keep = var <= np.median(var) * 4.0   # the start: the median read's, loosely
    for _ in range(20):
        others_ss, others_dof = rss[keep].sum() - np.where(keep, rss, 0.0), rdof[keep].sum() - np.where(keep, rdof, 0)
        pooled = others_ss / np.maximum(others_dof, 1)
        new = (others_dof > 0) & (var <= pooled * stats.f.isf(REJECT_P, rdof, np.maximum(others_dof, 1)))
        if len(var) == 1:
            new = np.ones(1, bool)   # one read: nothing to judge it against
        if (new == keep).all():
            break
        keep = new
    return Scatter(float(rss[keep].sum()), int(rdof[keep].sum()), int(sets[keep].sum()))
