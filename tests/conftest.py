import os
from pathlib import Path

import pytest

# Rendering tests run headless: EGL before anything imports MuJoCo's GL.
os.environ.setdefault("MUJOCO_GL", "egl")
# The suite runs a process a core (pyproject: -n 2), and OpenBLAS's own threads in each would
# fight the other's for the cores: the joint estimator's solve took 0.043 s alone, 0.13 s beside
# another process with both at OpenBLAS's default, 0.043 s with both at one thread. Set before
# numpy loads OpenBLAS, here and in the workers, which inherit it.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted((ROOT / "scenarios").rglob("*.toml"))
DEFAULT = ROOT / "scenarios" / "fork_lug_docking.toml"
#: The perfect world (no as-built deviations), kept for regression: tests/golden/.
IDEAL = ROOT / "scenarios" / "ideal.toml"


@pytest.fixture(scope="session")
def default_scenario():
    from twin.scenario import load_scenario

    return load_scenario(DEFAULT)


@pytest.fixture(scope="session")
def ideal_scenario():
    """The default cell as designed (every as-built source off): for tests of the
    instruments and the model against exact design values."""
    from twin.scenario import load_scenario

    return load_scenario(IDEAL)


class _Runs:
    """Job runs through the CLI, made once per session and shared by the tests that read
    them (the golden comparison and the job tests): `get(seed)` → (exit status, out dir).
    The suite runs one file per xdist worker (pyproject: `--dist loadfile`), so the tests of
    one kind of run live in one file (test_dock.py, test_inspect.py) to make each run once."""

    def __init__(self, root: Path, job: str, scenario: Path, recorded: set[int]):
        self.root, self.job, self.scenario, self.recorded = root, job, scenario, recorded
        self._done: dict[int, tuple[int, Path]] = {}

    def get(self, seed: int) -> tuple[int, Path]:
        if seed not in self._done:
            from twin.front.cli import main

            out = self.root / f"{self.job}_seed{seed}"
            args = [self.job, str(self.scenario), "--seed", str(seed), "--out", str(out)]
            if seed not in self.recorded:
                args.append("--no-record")
            self._done[seed] = (main(args), out)
        return self._done[seed]

    def read(self, seed: int) -> tuple[int, dict, Path]:
        """(exit status, report.json as written, out dir) of seed `seed`'s run."""
        import json

        rc, out = self.get(seed)
        return rc, json.loads((out / "report.json").read_text()), out


@pytest.fixture(scope="session")
def ideal_runs(tmp_path_factory):
    """`twin dock` on the ideal scenario; seed 3 is recorded (the recording tests read it)."""
    return _Runs(tmp_path_factory.mktemp("ideal_runs"), "dock", IDEAL, {3})


@pytest.fixture(scope="session")
def dock_runs(tmp_path_factory):
    """`twin dock` on the default (as-built) scenario."""
    return _Runs(tmp_path_factory.mktemp("dock_runs"), "dock", DEFAULT, set())


@pytest.fixture(scope="session")
def inspect_runs(tmp_path_factory):
    """`twin inspect` on the ideal inspection scenario (the golden one); seed 0 is recorded."""
    return _Runs(tmp_path_factory.mktemp("inspect_runs"), "inspect",
                 ROOT / "scenarios" / "ideal_inspection.toml", {0})
