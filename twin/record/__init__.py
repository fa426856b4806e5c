"""Recordings for the rerun viewer: `Recorder` (one per run) and its default blueprint."""

from twin.record.recorder import Recorder

__all__ = ["Recorder"]
