"""The design as a scenario overlay: `base =` the scenario it was designed from, and only the
keys it changed. A key into an array (`part.lug_yz_m[1][1]`) writes that whole array, as a
`base =` overlay replaces arrays whole (`scenario.schema`)."""

from __future__ import annotations

import copy
import os
from pathlib import Path

import tomli_w

from twin.scenario.schema import apply_overrides, key_path, read_table


def overlay(scenario: str, values: dict, out_dir: Path, name: str, comment: str = "") -> str:
    """The TOML text of the overlay, its `base =` relative to where it is written."""
    table = read_table(Path(scenario).read_text(encoding="utf-8"), str(scenario))
    changed = apply_overrides(copy.deepcopy(table), values, str(scenario))
    over: dict = {}
    for key in values:
        path = key_path(key, str(scenario))
        head = []
        for p in path:
            if isinstance(p, int):
                break
            head.append(p)
        node, src = over, changed
        for p in head[:-1]:
            node = node.setdefault(p, {})
            src = src[p]
        node[head[-1]] = src[head[-1]]
    base = os.path.relpath(Path(scenario).resolve(), Path(out_dir).resolve())
    lines = [f"# {line}".rstrip() for line in comment.splitlines()] if comment else []
    body = tomli_w.dumps({"name": name, "base": base} | over)
    return "\n".join(lines + [body])
