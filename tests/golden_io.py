"""Golden reports: what `twin dock`, `twin inspect` and `twin montecarlo` write on fixed
seeds (test_golden.py gives their history), normalised, and the comparison that says whether
a re-run behaves the same: counts, statuses and names exactly, floats within the tolerance
of their unit (`TOLERANCE`, `QUANTISED`), on any processor.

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
#: and far above what a change of processor or BLAS does to the same code on the same seed to
#: the simulated world: ≤ 1.3e-9 mm and 9e-9 ° in the docking runs, 5e-11 mm in the
#: inspections, 2e-8 ° in the 4-trial study's mean angle (measured on an AMD EPYC without
#: AVX-512 against goldens written with it, and between MuJoCo 4.0.1 and 4.1.0). A float
#: whose unit is not here is a failure, not a guess.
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
    "requirement": 5e-4,  # a share of a joint's requirement: 0.01 µm of the 20 µm coaxiality
    "k": 1e-6,        # the shop's temperature against 20 °C, drawn per trial [K]
    "k_per_h": 1e-6,  # and its drift [K/h]: 1e-6 K is a strain of 2e-11, nothing the cell sees
}
#: What the cell believes (keys under `estimated` and `estimate_error`) is made from
#: quantised readings: plunger travels in counts of 0.1 µm, 20 averaged. Where the world
#: puts a reading at a count's edge, another processor's last bits round it the other way:
#: measured, trial 0 of the 4-trial study flipped two counts of one averaged reading, 1.3e-5 °
#: in a fork's estimated α and 1.5e-4 mm in the estimated ΔP, with every true figure within
#: the tolerances above. One count of one reading is 5 nm of averaged travel: 6.3e-6 ° of α
#: over the plungers' 45 mm lever, 0.29 µm at the evaluation points' 2.6 m. So an estimate
#: is compared within about five counts' worth; the world it was made of stays pinned by
#: `TOLERANCE`, and a change in how the cell estimates moves the compensation, so the truth.
QUANTISED = TOLERANCE | {
    "mm": 1.5e-3,     # five counts at the 2.6 m lever
    "um": 1.5,
    "deg": 3e-5,      # five counts over the 45 mm plunger lever
    "px": 1e-3,
    "nees": 0.1,      # of an error that moves with the estimate
}
_UNITS = (("_percent", "percent"), ("_per_minute", "per_minute"), ("_mm", "mm"), ("_um", "um"),
          ("_deg", "deg"), ("_px", "px"), ("_s", "s"), ("_k_per_h", "k_per_h"), ("_k", "k"))
#: Keys (or key prefixes) that are dimensionless figures, whatever the keys below them say
#: (`coverage_95_by_metric.alpha_deg` is a share of trials, not an angle).
_DIMENSIONLESS = (("coverage", "fraction"), ("share", "fraction"), ("nees", "nees"),
                  ("requirement_used", "requirement"))
_BELIEFS = ("estimated", "estimate_error")


def _parts(path: tuple[str, ...]) -> tuple[str, ...]:
    """A study's rows flatten their keys with dots (`global.estimate_error.nees`): each part
    counts as a key."""
    return tuple(part for key in path for part in key.split("."))


def unit_of(path: tuple[str, ...]) -> str | None:
    """The unit of the float at `path` (its keys, list positions left out), or None."""
    path = _parts(path)
    for key in path:
        for prefix, unit in _DIMENSIONLESS:
            if key.startswith(prefix):
                return unit
    for key in reversed(path):
        for suffix, unit in _UNITS:
            if key.endswith(suffix):
                return unit
    return None


def tolerance_of(path: tuple[str, ...]) -> float | None:
    """How far the float at `path` may move: `QUANTISED` for what the cell believes,
    `TOLERANCE` for everything else; None where no unit is known."""
    unit = unit_of(path)
    if unit is None:
        return None
    return (QUANTISED if any(p in _BELIEFS for p in _parts(path)) else TOLERANCE)[unit]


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


def _same_float(a: float, b: float, tolerance: float) -> bool:
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= tolerance


def diff(a, b, where="", new_keys_allowed=False, _path=()) -> str | None:
    """The first place where two JSON trees differ in behaviour, for a readable failure.
    Integers, strings, booleans, None, counts and names must be equal; floats within the
    tolerance of their unit (`tolerance_of`), written as floats or, in points.csv, as strings.
    With `new_keys_allowed`, keys that only the run has (a report that gained a field since
    the golden) are not a difference; every golden key must still be there."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a and new_keys_allowed:
                continue
            if k not in a or k not in b:
                return f"{where}.{k}: only in {'golden' if k in a else 'run'}"
            # a study's trial to look at again names its metric in `key`: the value has its unit
            named = a.get("key") if k == "value" and isinstance(a.get("key"), str) else k
            d = diff(a[k], b[k], f"{where}.{k}", new_keys_allowed, _path + (named,))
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
    unit, tolerance = unit_of(_path), tolerance_of(_path)
    x, y = _number(a), _number(b)
    is_float = isinstance(a, float) or (isinstance(a, str) and unit is not None and x is not None
                                        and not _is_int_text(a))
    if is_float:
        if unit is None:
            return f"{where}: a float with no stated tolerance (golden_io.TOLERANCE)"
        if y is None or type(a) is not type(b):
            return f"{where}: golden {a!r}, run {b!r}"
        if not _same_float(x, y, tolerance):
            return f"{where}: golden {a!r}, run {b!r} (differ by {abs(x - y):.3g} {unit}, tolerance {tolerance:g})"
        return None
    return None if a == b and type(a) is type(b) else f"{where}: golden {a!r}, run {b!r}"


def _is_int_text(text: str) -> bool:
    return text.lstrip("+-").isdigit()


def _regenerate(root: Path) -> None:
    """Re-run the golden jobs through the CLI into `root` and save their normalised reports."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from conftest import IDEAL, ROOT
    from twin.front.cli import main
    from twin.studies.montecarlo import run_study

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
