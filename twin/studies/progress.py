"""A study's progress on stderr (`twin montecarlo`, `twin budget`, `twin design`'s validation):
a tqdm bar per batch of trials, with the failures so far."""

from __future__ import annotations

import contextlib
import sys


@contextlib.contextmanager
def progress_bar(quiet: bool):
    """A study's progress callback: a tqdm bar on stderr per batch of trials, closed when the
    command's work ends however it ends (so that a stop's one line comes after it)."""
    from tqdm import tqdm

    bar = {"bar": None}

    def progress(done, failed, elapsed, total=None):
        if total is not None:
            if bar["bar"] is not None:
                bar["bar"].close()
            bar["bar"] = tqdm(total=total, unit="trial", file=sys.stderr, disable=quiet)
            return
        bar["bar"].update(1)
        bar["bar"].set_postfix(failed=failed)
        if done == bar["bar"].total:
            bar["bar"].close()
    try:
        yield progress
    finally:
        if bar["bar"] is not None:
            bar["bar"].close()


__all__ = ["progress_bar"]
