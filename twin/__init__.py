"""twin: a physics-simulated digital twin of measurement-assisted assembly of large parts."""

import os

# Cameras render off-screen; MuJoCo picks its GL back end when it is first imported, so
# the headless default (EGL, Mesa on these machines) is chosen here, before any submodule
# imports mujoco. A user's own MUJOCO_GL wins.
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"
