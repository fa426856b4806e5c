"""A study's journal (`DIR/trials.jsonl` beside its meta, `DIR/study.json`): one flushed JSON
line per finished trial, so that nothing measured is lost to a kill, `--resume` runs only the
trials missing from it, and `twin trial` can run any one of them again (`twin.studies.replay`).
Studies and budgets keep theirs the same way."""

from __future__ import annotations

import json
import os
import re
import time
from pathlib import Path

from twin.kernel.errors import TwinError
from twin.kernel.outdir import make_out_dir


def _drop_partial_line(path: Path) -> None:
    """A kill can leave the journal's last line half written: cut it, so that the next row
    starts on a line of its own (that trial simply runs again)."""
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        with open(path, "r+b") as f:
            f.truncate(data.rfind(b"\n") + 1)


def read_journal(path: Path) -> list[dict]:
    rows = []
    if path.exists():
        for line in path.read_text().splitlines():
            try:
                rows.append(json.loads(line))
            except json.JSONDecodeError:
                continue  # a line cut short by a kill: that trial runs again
    return rows


def open_journal(out: Path, meta: dict, resume: bool, same: tuple[str, ...]) -> list[dict]:
    """Make DIR, check that a --resume continues the same study (the `same` keys of its meta),
    write the meta (DIR/study.json) and return the rows journaled so far."""
    make_out_dir(out)
    journal, meta_path = out / "trials.jsonl", out / "study.json"
    if resume and meta_path.exists():
        old = json.loads(meta_path.read_text())
        # a journal written before studies kept the scenario's fingerprint has none to compare
        differ = [k for k in same if old.get(k) != meta[k] and not (k == "scenario_sha256" and k not in old)]
        if differ:
            why = (" (scenario_sha256: the scenario or a file it names changed since the study started)"
                   if "scenario_sha256" in differ else "")
            raise TwinError(f"{out}: --resume of a different study: {', '.join(differ)} differ{why}; "
                            f"{', '.join(same)} must be the same")
    elif not resume and journal.exists():
        raise TwinError(f"{out}: a study is already there; use --resume or another --out")
    meta_path.write_text(json.dumps(meta, indent=1))
    if resume and journal.exists():
        _drop_partial_line(journal)
    return read_journal(journal) if resume else []


def run_specs(out: Path, specs, backend, rows: list, progress=None) -> None:
    """Run `specs` on `backend`, each finished row appended to DIR/trials.jsonl (flushed to
    disk before the next) and to `rows`."""
    t_start = time.perf_counter()
    state = {"done": 0, "failed": 0}
    if progress:
        progress(0, 0, 0.0, total=len(specs))
    with open(out / "trials.jsonl", "a") as f:
        def on_row(row):
            f.write(json.dumps(row) + "\n")
            f.flush()
            os.fsync(f.fileno())
            rows.append(row)
            state["done"] += 1
            state["failed"] += not row.get("ok", False)
            if progress:
                progress(state["done"], state["failed"], time.perf_counter() - t_start)

        backend.run(specs, on_row)


def reason_class(text: str | None) -> str:
    """A failure's reason with its numbers out, so that the same fault counts as one."""
    return re.sub(r"(?<![\w.])[-+]?\d+(\.\d+)?(e[-+]?\d+)?", "…", text or "unknown")


def first_failures(rows: list[dict]) -> dict[str, dict]:
    """Each reason trials failed for (`reason_class`) and the first row, by index, that failed
    with it, in the order of those first indices: the trial to run again (`twin trial`)."""
    first: dict[str, dict] = {}
    for r in sorted(rows, key=lambda r: r["index"]):
        if not r.get("ok"):
            first.setdefault(reason_class(r.get("reason")), r)
    return first


__all__ = ["first_failures", "open_journal", "read_journal", "reason_class", "run_specs"]


def run_missing(out: Path, specs, rows: list, workers: int, backend: str = "local", address: str | None = None,
                progress=None) -> None:
    """Run the `specs` whose (point, index) the journal's `rows` lack, on the backend named (its
    pool ended however the run ends), journaling each into `rows` (`run_specs`)."""
    from twin.studies.backends import LocalBackend, RayBackend

    done = {(r["point"], r["index"]) for r in rows}
    todo = [s for s in specs if (s.point, s.index) not in done]
    be = RayBackend(workers, address) if backend == "ray" else LocalBackend(workers)
    try:
        run_specs(out, todo, be, rows, progress)
    finally:
        be.close()
