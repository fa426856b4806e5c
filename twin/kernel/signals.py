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


#: How many times the command has been told to end (any of Ctrl-C, SIGTERM, SIGHUP): a study
#: waits on its workers' trials when told once, and ends them when told again.
_told = [0]


def _raise(signum, frame):
    _told[0] += 1
    raise Ended(signum)


def _ctrl_c(signum, frame):
    _told[0] += 1
    raise KeyboardInterrupt


def _count(signum, frame):
    _told[0] += 1


def times_told() -> int:
    """How many times the command has been told to end, since `ends_like_ctrl_c` began (a
    second Ctrl-C may come while the first is still being handled: it counts all the same)."""
    return _told[0]


@contextlib.contextmanager
def ends_like_ctrl_c():
    """Within: SIGTERM and SIGHUP raise `Ended` (a KeyboardInterrupt), Ctrl-C its own, and each
    is counted (`times_told`). Outside the main thread, where Python cannot take signals,
    nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _told[0] = 0
    previous = {s: signal.signal(s, _raise) for s in ENDING}
    previous[signal.SIGINT] = signal.signal(signal.SIGINT, _ctrl_c)   # Python's own, counted
    try:
        yield
    finally:
        # Once told, the command is ending: told again while it writes its last line, it only
        # counts. Restored, Python's own handler would raise where nothing catches it, and the
        # process would die by the signal rather than end with its status (130).
        for s, handler in previous.items():
            signal.signal(s, _count if _told[0] else handler)


def interrupted(exc: KeyboardInterrupt) -> str:
    """A run's stop reason when it was told to end: what its report says before the command
    ends (Ctrl-C is SIGINT)."""
    return f"interrupted ({getattr(exc, 'signal', 'SIGINT')}); the report holds what was measured until then"
