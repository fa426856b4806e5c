"""Golden reports: what `twin dock`, `twin inspect` and `twin montecarlo` wrote before the
layout change (issue 11), normalised so that a re-run can be compared bit for bit.

Normalising drops only what legitimately differs between two runs of the same code on
the same seed: wall times, file paths and the software versions. Every number the
physics, the instruments or the solvers produce stays, as the exact float JSON wrote.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

GOLDEN = Path(__file__).resolve().parent / "golden"
#: Keys that are not the run's behaviour: wall-clock times, where files went, versions.
VOLATILE = {"wall_time_s", "stage_wall_times_s", "phase_wall_times_s", "median_trial_wall_s",
            "recording", "software", "scenario", "points_file"}


def normalise(value):
    if isinstance(value, dict):
        return {k: normalise(v) for k, v in value.items() if k not in VOLATILE}
    if isinstance(value, list):
        return [normalise(v) for v in value]
    return value


def dock_report(out: Path) -> dict:
    return normalise(json.loads((out / "report.json").read_text()))


def inspect_report(out: Path) -> dict:
    data = normalise(json.loads((out / "report.json").read_text()))
    with open(out / "points.csv", newline="") as f:
        data["points_csv"] = list(csv.DictReader(f))
    return data


def study_outputs(out: Path) -> dict:
    rows = [json.loads(line) for line in (out / "trials.jsonl").read_text().splitlines()]
    rows = sorted(rows, key=lambda r: (r["point"], r["index"]))
    return {"summary": normalise(json.loads((out / "summary.json").read_text())), "trials": normalise(rows)}


def load(name: str) -> dict:
    return json.loads((GOLDEN / f"{name}.json").read_text())


def save(name: str, data: dict) -> None:
    GOLDEN.mkdir(exist_ok=True)
    (GOLDEN / f"{name}.json").write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")


#: How far a float may move and still be the same behaviour, by the unit its key names (SPEC §8:
#: the unit is the key's suffix, or that of the nearest key above it, as in a study's
#: `final.true.position_error_mm.p95`). Each is 10× below the finest figure a report prints
#: and far above what a change of processor or BLAS does to the same code on the same seed:
#: 1e-16 relative in one run, 2e-8 ° in the 4-trial study's mean angle (FINDINGS, "The same
#: code on another processor"). A float whose unit is not here is a failure, not a guess.
TOLERANCE = {
    "mm": 1e-5,       # 0.01 µm: the reports print mm to 4 places (0.1 µm)
    "um": 1e-2,       # the same 0.01 µm, where a key is in µm
    "deg": 1e-6,      # the reports print degrees to 5 places (1e-5 °)
    "px": 1e-4,       # `twin circle` prints pixels to 3 places
    "s": 1e-6,        # simulated time: a whole number of 1 ms steps, so any lost step fails
    "percent": 1e-6,  # Table 2's bands: shares of a point count, printed to 2 places
    "nees": 1e-2,     # a squared Mahalanobis distance, printed to 1 place
    "fraction": 1e-9,  # coverage and shares: ratios of counts, exact up to rounding
    "per_minute": 1e-6,  # points per minute of simulated time, printed to 1 place
}
_UNITS = (("_percent", "percent"), ("_per_minute", "per_minute"), ("_mm", "mm"), ("_um", "um"),
          ("_deg", "deg"), ("_px", "px"), ("_s", "s"))
#: Keys (or key prefixes) that are dimensionless figures, whatever the keys below them say
#: (`coverage_95_by_metric.alpha_deg` is a share of trials, not an angle).
_DIMENSIONLESS = (("coverage", "fraction"), ("share_", "fraction"), ("nees", "nees"))


def unit_of(path: tuple[str, ...]) -> str | None:
    """The unit of the float at `path` (its keys, list positions left out), or None. A study's
    rows flatten their keys with dots (`global.estimate_error.nees`): each part counts."""
    path = tuple(part for key in path for part in key.split("."))
    for key in path:
        for prefix, unit in _DIMENSIONLESS:
            if key.startswith(prefix):
                return unit
    for key in reversed(path):
        for suffix, unit in _UNITS:
            if key.endswith(suffix):
                return unit
    return None


def _number(value):
    """A float, or a float written as a string (points.csv); None for anything else."""
    if isinstance(value, float):
        return value
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return None
    return None


def _same_float(a: float, b: float, unit: str) -> bool:
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= TOLERANCE[unit]


def diff(a, b, where="", new_keys_allowed=False, _path=()) -> str | None:
    """The first place where two JSON trees differ in behaviour, for a readable failure.
    Integers, strings, booleans, None, counts and names must be equal; floats within the
    tolerance of their unit (`TOLERANCE`), written as floats or, in points.csv, as strings.
    With `new_keys_allowed`, keys that only the run has (a report that gained a field since
    the golden) are not a difference; every golden key must still be there."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a and new_keys_allowed:
                continue
            if k not in a or k not in b:
                return f"{where}.{k}: only in {'golden' if k in a else 'run'}"
            d = diff(a[k], b[k], f"{where}.{k}", new_keys_allowed, _path + (k,))
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{where}: {len(a)} entries in golden, {len(b)} in run"
        for i, (x, y) in enumerate(zip(a, b)):
            d = diff(x, y, f"{where}[{i}]", new_keys_allowed, _path)
            if d:
                return d
        return None
    unit = unit_of(_path)
    x, y = _number(a), _number(b)
    is_float = isinstance(a, float) or (isinstance(a, str) and unit is not None and x is not None
                                        and not _is_int_text(a))
    if is_float:
        if unit is None:
            return f"{where}: a float with no stated tolerance (golden_io.TOLERANCE)"
        if y is None or type(a) is not type(b):
            return f"{where}: golden {a!r}, run {b!r}"
        if not _same_float(x, y, unit):
            return f"{where}: golden {a!r}, run {b!r} (differ by {abs(x - y):.3g} {unit}, tolerance {TOLERANCE[unit]:g})"
        return None
    return None if a == b and type(a) is type(b) else f"{where}: golden {a!r}, run {b!r}"


def _is_int_text(text: str) -> bool:
    return text.lstrip("+-").isdigit()


def _regenerate(root: Path) -> None:
    """Re-run the golden jobs through the CLI into `root` and save their normalised reports."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from conftest import IDEAL, ROOT
    from twin.cli import main
    from twin.study import run_study

    for seed in range(5):
        main(["dock", str(IDEAL), "--seed", str(seed), "--out", str(root / f"dock{seed}"), "--no-record"])
        save(f"dock_seed{seed}", dock_report(root / f"dock{seed}"))
    for seed in range(2):
        out = root / f"inspect{seed}"
        main(["inspect", str(ROOT / "scenarios" / "ideal_inspection.toml"), "--seed", str(seed),
              "--out", str(out), "--no-record"])
        save(f"inspect_seed{seed}", inspect_report(out))
    run_study(str(IDEAL), trials=4, seed=0, out=root / "mc", workers=2)
    save("montecarlo_4", study_outputs(root / "mc"))


if __name__ == "__main__":
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        _regenerate(Path(tmp))
