"""A command ends the same way however it is told to (issue 26): Ctrl-C, `kill` (SIGTERM), or
its terminal closing (SIGHUP). Python ends at once on the last two, skipping every `finally`,
so the children a command started (a study's worker processes, rerun's viewer in its own
session) outlive it. Here SIGTERM and SIGHUP raise `KeyboardInterrupt` in the main thread, as
Ctrl-C does, and the command's own clean-up runs."""

from __future__ import annotations

import contextlib
import signal
import threading

#: What ends a command besides Ctrl-C.
ENDING = (signal.SIGTERM, signal.SIGHUP)


class Ended(KeyboardInterrupt):
    """The command was told to end; `signal` names how."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)
        self.signal = signal.Signals(signum).name

    def __reduce__(self):   # a worker's, sent back to the study that started it
        return Ended, (self.signum,)


def _raise(signum, frame):
    raise Ended(signum)


@contextlib.contextmanager
def ends_like_ctrl_c():
    """Within: SIGTERM and SIGHUP raise `Ended` (a KeyboardInterrupt). Outside the main thread,
    where Python cannot take signals, nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, _raise) for s in ENDING}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


def interrupted(exc: KeyboardInterrupt) -> str:
    """A run's stop reason when it was told to end: what its report says before the command
    ends (Ctrl-C is SIGINT)."""
    return f"interrupted ({getattr(exc, 'signal', 'SIGINT')}); the report holds what was measured until then"
