"""Behaviour pinned across refactors and machines: the reports of `twin dock` (seeds 0–4, in
test_dock.py), `twin inspect` (seeds 0–1, in test_inspect.py) and a 4-trial `twin
montecarlo` (in test_study.py) must equal the golden reports in behaviour: every count,
status, name, fault and flag exactly, every float of the world within the tolerance of its
unit (`golden_io.TOLERANCE`, each 10× below the finest figure a report prints), every float
the cell believes (an estimate) within a few counts of the readings it was made from
(`golden_io.QUANTISED`). Bits are not compared: the same code on the same seed differs in
the last bits from one processor to another (vectorised kernels round differently), and a
plunger reading at a count's edge then rounds the other way; neither is a change of
behaviour.
Bit-identity stays where it is a property, on one machine: 1 against 2 workers, Ray, a
resumed study (test_study.py).

The goldens run on the perfect-world scenarios `ideal.toml` and `ideal_inspection.toml`;
reports that have gained fields since are allowed them. Their history: regenerated once
when the wing part's body tree gained its root and tip halves (issue 13: every docking
number moved by at most 7.2e-8 of its unit, the 4-trial study's by at most 1.8e-4 mm),
once when the study's percentile intervals became honest (issue 14: four `_ci95`
entries became null), and once for MuJoCo 4.1 (issue 22), on 4.1.0. 4.1 removed the
per-geom `solmix` through which the plunger tips' stiff solref/solimp won over the lugs'
soft defaults by 1e6 : 1; the tips now win by `priority`, so the contact takes exactly the
tip's parameters where 1e-6 of the lug's was mixed in before. That moved the averaged
plunger readings by about one count of one reading and, through the loop, the docking's
final true ΔP by at most 0.11 µm (seed 0: 17.752 → 17.866 µm), |Δθ| by at most 2e-6 °,
each fork's coaxiality by at most 0.074 µm, the 4-trial study's p95 ΔP by 0.09 µm; no
count, status, iteration or coverage moved, and the inspection (whose skin already won by
priority) moved by 5e-11 mm. MuJoCo 4.0.1 and 4.1.0 on these models agree within the
tolerances (1.3e-9 mm, 9e-9 °). Only wall times, paths and software versions are left out
(`golden_io.VOLATILE`). Regenerated once more when each fork's truth came to be read at the
instant its plungers and camera read, not half a second later after the iGPS sweeps (the part
still settles from the plungers' preload, and an estimate is judged against what it saw): the
forks' true α, γ, Δa, Δb, Δc and coaxialities moved by at most 0.74 µm and 2.2e-5 °, the
4-trial study's Δb coverage from 11 of 24 to 20 of 24 (7 flags in, 1 out); every other figure
by at most 1.5e-9 mm (this processor's last bits), no count, status or iteration. The fields
the reports had gained since (the sign-off, the floor, the trials to look at again) are now
pinned too. Then again when each joint the cell estimates gained what its readings prove
(`proven_in`, ISO 14253-1, with the tilt's and the gaps' expanded uncertainties): keys added,
no value moved. The requirement's sentence edited when a zero gap came to read "each lug face clear
of its ear (no contact)" (issue 40): text only. Regenerated when the joints' requirement came to
be computed from the pin's ISO 286 fit (issue 41): the tilt limit atan(0.020 / 20) = 0.0572958°
where the scenario had stated it rounded (0.0573°), so every tilt margin moved by −4.24e-6 °; the
radial offset's limit by 8e-16 mm; the scenario's hash; no count, status or flag. The study's
scenario hash edited when `dock.remeasure_sweeps` was written into the scenario (the runs write
the points' re-measurement as new keys). Here: the comparison itself, both ways.

A difference means behaviour moved: a stream re-ordered, a solver changed, a contact
re-tuned. If that is intended, say which numbers moved, by how much and why in the change,
and regenerate with `python tests/golden_io.py` from a tree whose behaviour you have checked.
"""

import numpy as np
import pytest

import golden_io


def _moved(name, path, change):
    data = golden_io.load(name)
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = change(node[path[-1]])
    return data


DOCK_POSITION = ("stages", -1, "true", "position_error_mm")
DOCK_ANGLE = ("stages", -1, "true", "angle_error_deg")
FORK_ANGLE = ("forks_after", 0, "true", "alpha_deg")
FORK_BELIEF = ("forks_after", 0, "estimated", "alpha_deg")
FINAL_BELIEF = ("stages", -1, "estimated", "position_error_mm")
STUDY_P95 = ("summary", "points", 0, "final.true.position_error_mm", "p95")
STUDY_ANGLE = ("summary", "points", 0, "final.true.angle_error_deg", "mean")
CSV_POSITION = ("points_csv", 7, "measured_z_mm")
LOOK_AGAIN = ("summary", "points", 0, "look_again", 0, "value")   # in the unit of its `key`
REQUIREMENT_USED = ("floor", "achieved", "joints", 0, "requirement_used")


@pytest.mark.parametrize("name, path", [("dock_seed0", DOCK_POSITION), ("dock_seed0", DOCK_ANGLE),
                                        ("dock_seed0", FORK_ANGLE), ("dock_seed0", FORK_BELIEF),
                                        ("dock_seed0", REQUIREMENT_USED), ("montecarlo_4", STUDY_P95),
                                        ("montecarlo_4", STUDY_ANGLE), ("montecarlo_4", LOOK_AGAIN)])
def test_a_one_ulp_change_is_the_same_behaviour(name, path):
    moved = _moved(name, path, lambda v: float(np.nextafter(v, np.inf)))
    assert moved != golden_io.load(name)
    assert golden_io.diff(golden_io.load(name), moved) is None


def test_a_one_ulp_change_in_points_csv_is_the_same_behaviour():
    moved = _moved("inspect_seed0", CSV_POSITION, lambda v: repr(float(np.nextafter(float(v), -np.inf))))
    assert golden_io.diff(golden_io.load("inspect_seed0"), moved) is None


@pytest.mark.parametrize("name, path, step", [
    ("dock_seed0", DOCK_POSITION, 1e-4),           # 0.1 µm in a position
    ("dock_seed0", ("forks_after", 2, "true", "db_mm"), -1e-4),
    ("dock_seed0", DOCK_ANGLE, 1e-5),              # 1e-5 ° in an angle
    ("dock_seed0", FORK_ANGLE, -1e-5),
    ("montecarlo_4", STUDY_P95, 1e-4),             # the unit comes from the key above `p95`
    ("montecarlo_4", STUDY_ANGLE, 1e-5),
    ("montecarlo_4", ("trials", 1, "final.true.d_alpha_deg"), 1e-5),
    ("montecarlo_4", LOOK_AGAIN, 1e-4),            # a worst coaxiality [mm], as its key says
    ("dock_seed0", REQUIREMENT_USED, 5e-3),        # 0.1 µm of the 20 µm coaxiality required
])
def test_a_change_a_report_would_print_is_a_difference(name, path, step):
    moved = _moved(name, path, lambda v: v + step)
    found = golden_io.diff(golden_io.load(name), moved)
    assert found is not None and path[-1] in found


@pytest.mark.parametrize("path, count, passes", [
    (FORK_BELIEF, 6.3e-6, True),     # one plunger count in one of 20 readings, over 45 mm
    (FORK_BELIEF, 6.3e-5, False),    # ten
    (FINAL_BELIEF, 2.9e-4, True),    # one count at the evaluation points' 2.6 m lever
    (FINAL_BELIEF, 2.9e-3, False),
])
def test_what_the_cell_believes_is_compared_within_a_few_reading_counts(path, count, passes):
    """An estimate comes from quantised readings, and a reading at a count's edge rounds
    either way on another processor (golden_io.QUANTISED): one count passes, ten fail."""
    moved = _moved("dock_seed0", path, lambda v: v + count)
    assert (golden_io.diff(golden_io.load("dock_seed0"), moved) is None) is passes


def test_a_tenth_of_a_micrometre_in_points_csv_is_a_difference():
    moved = _moved("inspect_seed0", CSV_POSITION, lambda v: repr(float(v) + 1e-4))
    assert "measured_z_mm" in golden_io.diff(golden_io.load("inspect_seed0"), moved)


@pytest.mark.parametrize("name, path, change", [
    ("dock_seed0", ("iterations",), lambda v: v + 1),
    ("dock_seed0", ("status",), lambda v: "stopped"),
    ("dock_seed0", ("stages", 0, "estimate_error", "within_95"), lambda v: not v),
    ("inspect_seed0", ("points_csv", 3, "tries"), lambda v: str(int(v) + 1)),
    ("inspect_seed0", ("points_csv", 3, "fault"), lambda v: "no contact"),
    ("montecarlo_4", ("summary", "points", 0, "succeeded"), lambda v: v - 1),
    # a share of trials, not an angle, though its key ends in _deg: 1 trial in 24 moves it
    ("montecarlo_4", ("summary", "points", 0, "uncertainty", "coverage_95_by_metric", "alpha_deg"),
     lambda v: v - 1 / 24),
])
def test_counts_statuses_names_and_flags_are_compared_exactly(name, path, change):
    moved = _moved(name, path, change)
    assert golden_io.diff(golden_io.load(name), moved) is not None


def test_every_float_in_every_golden_has_a_stated_tolerance():
    """A float whose unit the table does not know fails instead of passing unchecked."""
    for name in ("dock_seed0", "inspect_seed0", "montecarlo_4"):
        assert golden_io.diff(golden_io.load(name), golden_io.load(name)) is None, name
    assert "no stated tolerance" in golden_io.diff({"gain": 1.0}, {"gain": 1.0})


def test_the_tolerances_are_ten_times_below_what_the_reports_print():
    """For the world's figures; the cell's beliefs are held to a few reading counts."""
    assert golden_io.TOLERANCE["mm"] <= 1e-4 / 10      # 0.1 µm
    assert golden_io.TOLERANCE["um"] <= 1e-1 / 10
    assert golden_io.TOLERANCE["deg"] <= 1e-5 / 10


def test_keys_only_in_the_golden_or_the_run_are_named():
    moved = golden_io.load("dock_seed0")
    moved["stages"][-1]["true"]["extra"] = 1.0
    assert "only in run" in golden_io.diff(golden_io.load("dock_seed0"), moved)
    assert golden_io.diff(golden_io.load("dock_seed0"), moved, new_keys_allowed=True) is None
    del moved["stages"][-1]["true"]["position_error_mm"]
    assert "only in golden" in golden_io.diff(golden_io.load("dock_seed0"), moved, new_keys_allowed=True)
