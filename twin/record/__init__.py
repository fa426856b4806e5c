"""Recordings for the rerun viewer: `Recorder` (one per run), the whole model (`scene`) and each job's
default layout (`blueprint`)."""

from twin.record.recorder import Recorder

__all__ = ["Recorder"]
