"""One exception hierarchy for everything a user can get wrong or a run can hit.

The CLI catches `TwinError` and prints its message as one line; anything else is a bug
and keeps its traceback.
"""

from __future__ import annotations


class TwinError(Exception):
    """Base of every error the CLI reports as one line and a non-zero exit."""


class ScenarioError(TwinError):
    """A scenario file is malformed: the message names the file, the key and the valid choices."""


class ModelError(TwinError):
    """A model could not be composed or compiled, or MuJoCo raised a warning."""


class WorkspaceError(TwinError):
    """A pose is outside the hexapod's workspace (leg stroke or joint-angle limit)."""


class KinematicsError(TwinError):
    """Forward kinematics did not converge or the geometry is degenerate."""


class DataError(TwinError):
    """An input data file (CSV, image) is malformed: the message names the file, row and column."""


class SolverError(TwinError):
    """Measurements cannot be solved: too few or degenerate points, no circle in an image."""
