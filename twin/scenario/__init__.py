"""Scenario files: TOML → frozen dataclasses, validated strictly (`twin.scenario.schema`).

One schema per job (`SCHEMAS`): a file's `job = "…"` picks it. A top-level
`base = "other.toml"` (relative to the file) starts from that scenario: tables merge key
by key, other values replace. Checks that need the cell's geometry (can the hexapod reach
the target?) are the cell build's, not the parser's.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

from twin.kernel.errors import ScenarioError
from twin.scenario import dock_checks, inspect
from twin.scenario.dock import DockScenario
from twin.scenario.inspect import InspectionScenario
from twin.scenario.schema import apply_overrides, parse_table, read_table

#: job name → (schema, cross-field check).
SCHEMAS = {"dock": (DockScenario, dock_checks.check), "inspect": (InspectionScenario, inspect.check)}


def parse_scenario(text: str, *, source: str = "<memory>", overrides: dict | None = None):
    """Parse scenario TOML text; `source` names the file in error messages; `overrides`
    sets dotted keys (`igps.angle_noise_arcsec`) before validation."""
    table = apply_overrides(read_table(text, source), overrides, source)
    job = table.get("job")
    if job not in SCHEMAS:
        raise ScenarioError(f"{source}: job = {job!r} is not valid (valid: {', '.join(SCHEMAS)})")
    schema, check = SCHEMAS[job]
    scenario = dataclasses.replace(parse_table(table, schema, "", source), path=source)
    check(scenario)
    return scenario


def load_scenario(path: str | Path, overrides: dict | None = None):
    """Read and validate a scenario file (`overrides`: a Monte Carlo sweep point)."""
    path = Path(path)
    return parse_scenario(_text(path), source=str(path), overrides=overrides)


def _text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such scenario file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{path}: cannot read scenario file ({exc})") from None


def fingerprint(path: str | Path) -> str:
    """What the scenario file at `path` resolves to, as a sha256: its table with every `base =`
    applied and each data file it names (`*_file`: points, receivers, meshes) by its content, so
    that a study can tell that the scenario it runs is still the one it started with (a moved
    copy of the same files keeps its fingerprint; an edited base or CSV does not)."""
    path = Path(path)
    table = read_table(_text(path), str(path))

    def contents(value, key=""):
        if isinstance(value, dict):
            return {k: contents(v, k) for k, v in value.items()}
        if isinstance(value, list):
            return [contents(v) for v in value]
        if key.endswith("_file") and isinstance(value, str) and value:
            try:
                return "sha256:" + hashlib.sha256(Path(value).read_bytes()).hexdigest()
            except OSError:
                return value   # a missing file is the scenario check's to name
        return value

    text = json.dumps(contents(table), sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


__all__ = ["SCHEMAS", "DockScenario", "InspectionScenario", "fingerprint", "load_scenario", "parse_scenario"]
