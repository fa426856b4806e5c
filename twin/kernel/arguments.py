"""Command-line values checked at the door (issue 40): a count that is zero or negative, a
seed below zero, a tolerance that is not a positive number is one line naming the argument,
exit 2, before anything runs or any folder is made. argparse calls these as `type=`."""

from __future__ import annotations

import argparse
import math
import os
import sys


def _number(text: str, kind):
    try:
        value = kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not {'an integer' if kind is int else 'a number'}") from None
    if kind is float and not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def count(text: str) -> int:
    """An integer ≥ 1 (trials, poses, workers, pixels)."""
    value = _number(text, int)
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} must be at least 1")
    return value


def natural(text: str) -> int:
    """An integer ≥ 0 (a seed, a count that may be none)."""
    value = _number(text, int)
    if value < 0:
        raise argparse.ArgumentTypeError(f"{value} must be 0 or more")
    return value


def positive(text: str) -> float:
    """A finite number > 0 (a tolerance, a range)."""
    value = _number(text, float)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{value:g} must be more than 0")
    return value


def port(text: str) -> int:
    value = _number(text, int)
    if not 1 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"{value} is not a port (1–65535)")
    return value


EXIT_STATUSES = """exit statuses: 0 the command did what it was asked (a docking docked, whatever its
sign-off says: the verdict is the first line of its output and report.json's sign_off); 2 a
user error (a bad argument, scenario or file: one line naming it); 3 a run stopped or did not
converge (its report is still written); 130 told to end (Ctrl-C, SIGTERM, SIGHUP; what was
measured is kept)."""


class _Defaults(argparse.HelpFormatter):
    """Each argument's default after its help, where there is one to show (argparse's own
    formatter also prints "(default: None)" and "(default: False)", and a second default where
    the help names its own)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if "default" in text or any(action.default is v for v in (None, False, argparse.SUPPRESS)) or not action.option_strings:
            return text
        return text + " (default: %(default)s)"


class Parser(argparse.ArgumentParser):
    """argparse with the twin's one error line (`twin: error: …`, exit 2) in place of the usage
    block, and every default shown in the help."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _Defaults)
        kwargs.setdefault("epilog", EXIT_STATUSES)
        super().__init__(*args, **kwargs)

    def error(self, message: str):
        command = self.prog.removeprefix("twin").strip()
        self.exit(2, f"twin: error: {command + ': ' if command else ''}{message} (--help for usage)\n")


def version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("twin")
    except PackageNotFoundError:   # a checkout run without its install
        return "unknown"


def quiet_stdout() -> None:
    """stdout pointed at /dev/null: Python's own flush of a closed pipe at exit would print
    "Exception ignored … BrokenPipeError" otherwise."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
