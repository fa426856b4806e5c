"""The package's shape (issue 11, ARCHITECTURE.md): data flows one way through the folders,
modules stay small, and the study and CLI know no job by name."""

import ast
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT

TWIN = ROOT / "twin"


def _lint(root: Path) -> subprocess.CompletedProcess:
    """import-linter's contracts of pyproject.toml, on the package found under `root`."""
    code = ("import sys; from importlinter.cli import lint_imports; "
            "sys.exit(lint_imports(config_filename='pyproject.toml', no_cache=True, no_logo=True))")
    env = {**os.environ, "PYTHONPATH": str(root)}
    return subprocess.run([sys.executable, "-c", code], cwd=root, env=env, capture_output=True, text=True)


def test_import_contracts_are_kept():
    r = _lint(ROOT)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "9 kept, 0 broken" in r.stdout


@pytest.mark.parametrize("module,line", [
    ("solvers/rays.py", "import mujoco"),                      # a solver reading the simulation
    ("instruments/igps.py", "from twin.solvers import rays"),  # an instrument estimating
    ("cell/layout.py", "from twin.instruments import sight"),  # the world knowing its instruments
    ("scenario/dock.py", "from twin.cell import layout"),      # parsing computing frames
    ("kernel/fits.py", "from twin.scenario import dock"),      # the kernel knowing a layer below it
    ("studies/journal.py", "from twin.front import cli"),      # a study calling the command line
    ("controllers/hexapod/drive.py", "from twin.solvers import legs"),  # a controller estimating
])
def test_the_contracts_catch_an_import_against_the_flow(tmp_path, module, line):
    shutil.copytree(TWIN, tmp_path / "twin", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path)
    target = tmp_path / "twin" / module
    target.write_text(target.read_text() + f"\n{line}  # injected by the test\n")
    r = _lint(tmp_path)
    assert r.returncode != 0 and "1 broken" in r.stdout, r.stdout + r.stderr


def test_no_module_is_over_400_lines():
    long = {str(p.relative_to(ROOT)): n for p in TWIN.rglob("*.py")
            if (n := len(p.read_text().splitlines())) > 400}
    assert not long, long


def _compares_job(path: Path) -> list[int]:
    """Lines of `path` that compare something called `job` with ==, != or `in`."""
    hits = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Compare):
            names = [n.id if isinstance(n, ast.Name) else n.attr if isinstance(n, ast.Attribute) else None
                     for n in [node.left, *node.comparators]]
            if "job" in names:
                hits.append(node.lineno)
    return hits


def test_study_and_cli_hold_no_job_branches():
    for name in ("studies/montecarlo.py", "front/cli.py"):
        assert _compares_job(TWIN / name) == [], name
    # the check itself sees a branch on the job when there is one
    assert _compares_job_text('if scenario.job == "dock":\n    pass\n') == [1]


def _compares_job_text(text: str) -> list[int]:
    import tempfile

    with tempfile.NamedTemporaryFile("w", suffix=".py", delete=False) as f:
        f.write(text)
    try:
        return _compares_job(Path(f.name))
    finally:
        os.unlink(f.name)


def test_every_registered_job_implements_the_protocol():
    from twin.jobs import JOBS
    from twin.scenario import SCHEMAS

    assert {"dock", "inspect", "measure", "hexapod-check"} <= set(JOBS)
    for job in JOBS.values():
        impl = job.impl()
        assert job.scenario in SCHEMAS, job.name
        assert callable(impl.add_arguments) and callable(impl.run_cli), job.name
        if hasattr(impl, "trial"):
            assert impl.METRICS and set(impl.PAPER_LIMITS) <= set(impl.METRICS), job.name
            assert isinstance(impl.WRITES_RUN_LOG, bool), job.name
    # the study can run both scenario kinds
    assert all(hasattr(JOBS[k].impl(), "trial") for k in SCHEMAS)


def _reads_the_scenario(text: str) -> list[int]:
    """Lines that take or read a whole scenario: a parameter named `scenario`, an attribute
    `.scenario` (a cell's), or an import from twin.scenario."""
    hits = []
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.arg) and node.arg == "scenario":
            hits.append(node.lineno)
        elif isinstance(node, ast.Attribute) and node.attr == "scenario":
            hits.append(node.lineno)
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("twin.scenario"):
            hits.append(node.lineno)
    return hits


def test_instruments_solvers_and_controllers_take_their_sections_not_the_scenario():
    """Issue 42: each is handed the tables it reads (`[plungers]`, `[hexapod]`'s limits, …),
    composed once by the job (`jobs/dock/instruments.py`). The cell's builders still take the
    whole scenario (not yet: cell/ is the world composed from it)."""
    found = {str(p.relative_to(ROOT)): lines for pkg in ("instruments", "solvers", "controllers")
             for p in (TWIN / pkg).rglob("*.py") if (lines := _reads_the_scenario(p.read_text()))}
    assert not found, found
    # the check sees each kind when there is one
    assert _reads_the_scenario("def f(scenario):\n    pass\n") == [1]
    assert _reads_the_scenario("x = cell.scenario.hexapod\n") == [1]
    assert _reads_the_scenario("from twin.scenario.dock import PlungerConfig\n") == [1]
