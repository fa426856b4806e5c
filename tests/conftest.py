import os
from pathlib import Path

import pytest

# Rendering tests run headless: EGL before anything imports MuJoCo's GL.
os.environ.setdefault("MUJOCO_GL", "egl")

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted((ROOT / "scenarios").rglob("*.toml"))
DEFAULT = ROOT / "scenarios" / "fork_lug_docking.toml"


@pytest.fixture(scope="session")
def default_scenario():
    from twin.scenario import load_scenario

    return load_scenario(DEFAULT)
