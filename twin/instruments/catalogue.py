"""The instrument catalogue (`catalogue.toml`, issue 44): what a cell can be given, each entry
the scenario keys it sets, its source and its price class within its kind. Read strictly: an
entry without a source, a price class or keys is one line naming it."""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

from twin.kernel.errors import ScenarioError

CATALOGUE = Path(__file__).with_name("catalogue.toml")
FIELDS = ("name", "kind", "text", "keys", "source", "price_class", "price_basis")


@dataclasses.dataclass(frozen=True)
class Entry:
    name: str
    kind: str
    text: str
    keys: dict          # dotted scenario key → value
    source: str
    price_class: int
    price_basis: str


def read(path: Path = CATALOGUE) -> list[Entry]:
    try:
        table = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ScenarioError(f"{path}: not a readable catalogue ({exc})") from None
    out = []
    for i, e in enumerate(table.get("instrument", [])):
        where = f"{path}: instrument[{i}]" + (f" ({e['name']})" if isinstance(e.get("name"), str) else "")
        missing = [f for f in FIELDS if f not in e or e[f] in ("", None)]
        if missing:
            raise ScenarioError(f"{where}: missing {', '.join(missing)}")
        if not isinstance(e["keys"], dict) or not e["keys"]:
            raise ScenarioError(f"{where}: keys must be a table of scenario keys")
        if isinstance(e["price_class"], bool) or not isinstance(e["price_class"], int) or e["price_class"] < 0:
            raise ScenarioError(f"{where}: price_class must be an integer ≥ 0")
        out.append(Entry(**{f: e[f] for f in FIELDS}))
    names = [e.name for e in out]
    if len(set(names)) != len(names):
        raise ScenarioError(f"{path}: an instrument name is given twice")
    return out


def of_kind(kind: str, path: Path = CATALOGUE) -> list[Entry]:
    """The entries of `kind`, cheapest first; an unknown kind is a user error naming the kinds."""
    entries = read(path)
    chosen = sorted((e for e in entries if e.kind == kind), key=lambda e: (e.price_class, e.name))
    if not chosen:
        raise ScenarioError(f"--choose {kind!r}: no such kind in the catalogue (kinds: "
                            f"{', '.join(sorted({e.kind for e in entries}))})")
    return chosen
