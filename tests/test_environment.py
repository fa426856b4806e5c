"""The locked test environment (issue 22): the README's test command installs the exact
versions of `requirements-test.txt`, so that a release cannot change CI under us; the user
install keeps the ranges of pyproject.toml. Here: the lock pins everything the project and
its test and cluster extras ask for, each pin inside its range, and the README uses it."""

from __future__ import annotations

import re
import tomllib

from packaging.markers import default_environment
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

from conftest import ROOT

LOCK = ROOT / "requirements-test.txt"


def _pins() -> dict[str, str]:
    """name → version of every pin in the lock whose marker holds here."""
    env = default_environment()
    pins = {}
    for line in LOCK.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        req = Requirement(line)
        if req.marker is None or req.marker.evaluate(env):
            (spec,) = req.specifier
            assert spec.operator == "==", line
            pins[canonicalize_name(req.name)] = spec.version
    return pins


def _wanted() -> list[Requirement]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    extras = project["optional-dependencies"]
    return [Requirement(r) for r in project["dependencies"] + extras["test"] + extras["cluster"]]


def test_the_lock_pins_every_dependency_within_its_range():
    pins = _pins()
    for req in _wanted():
        name = canonicalize_name(req.name)
        assert name in pins, f"{req.name} is not in {LOCK.name}: refresh the lock (README)"
        assert req.specifier.contains(pins[name], prereleases=True), (req, pins[name])


def test_the_lock_was_made_by_the_documented_command():
    readme = (ROOT / "README.md").read_text()
    made_by = re.search(r"^#\s+(uv pip compile .*)$", LOCK.read_text(), re.M).group(1)
    assert made_by in readme, made_by
    test_command = readme.split("<!-- test-command -->", 1)[1].split("```sh", 1)[1].split("```", 1)[0]
    assert f"-r {LOCK.name}" in test_command


def test_the_user_install_keeps_ranges():
    for req in _wanted():
        assert not any(s.operator == "==" for s in req.specifier), req
