"""Scenario parsing: every file loads; every kind of bad input is one clear line."""

import re

import pytest

from conftest import DEFAULT, ROOT, SCENARIOS
from twin.front.cli import main
from twin.kernel.errors import ScenarioError
from twin.scenario import load_scenario, parse_scenario

TEXT = DEFAULT.read_text()


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.name)
def test_every_scenario_loads(path):
    s = load_scenario(path)
    assert s.seed >= 0 and s.path == str(path)


def _error(text):
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, source="bad.toml")
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith("bad.toml: ")
    return msg


def test_unknown_key_names_key_and_valid_choices():
    msg = _error(TEXT.replace("clearance_mm", "clearence_mm"))
    assert "'forks.clearence_mm'" in msg and "clearance_mm" in msg.split("valid:")[1]


def test_wrong_type():
    msg = _error(TEXT.replace("mass_kg = 400.0", 'mass_kg = "heavy"'))
    assert "part.mass_kg" in msg and "number" in msg


def test_missing_required_key():
    msg = _error(re.sub(r"\nstroke_mm = .*\n", "\n", TEXT))
    assert "missing required key 'hexapod.stroke_mm'" in msg


def test_negative_mass():
    msg = _error(TEXT.replace("mass_kg = 400.0", "mass_kg = -400.0"))
    assert "part.mass_kg" in msg and "out of range" in msg


def test_bad_choice_lists_valid_ones():
    msg = _error(TEXT.replace('controller_geometry = "nominal"', 'controller_geometry = "perfect"'))
    assert "nominal, true" in msg


def test_wrong_vector_length():
    msg = _error(TEXT.replace("parking_error_mm = [2.5, -1.8, 0.6]", "parking_error_mm = [2.5, -1.8]"))
    assert "agv.parking_error_mm must have 3 entries" in msg


def test_pose_outside_workspace_is_refused_when_the_cell_is_built():
    # 200 mm of stand-off on top of the ±125 mm stroke cannot be reached: the file parses
    # (each key is in range), the cell build refuses it with one line naming the keys
    from twin.cell import build_cell

    scenario = parse_scenario(TEXT.replace("stand_off_mm = 150.0", "stand_off_mm = 400.0"), source="bad.toml")
    with pytest.raises(ScenarioError) as info:
        build_cell(scenario)
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith("bad.toml: ")
    assert "outside the hexapod workspace" in msg and "stroke" in msg and "target.*" in msg


def test_not_toml():
    assert "not valid TOML" in _error(TEXT + "\n[[[")


def test_cli_reports_one_line_and_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(TEXT.replace("seed = 20201204", "seed = -1"))
    assert main(["info", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "seed" in err and "Traceback" not in err
    assert main(["info", str(tmp_path / "missing.toml")]) == 2
    assert "no such scenario file" in capsys.readouterr().err


def test_si_accessors_convert_by_the_unit_in_the_key(default_scenario):
    s = default_scenario
    assert s.forks.clearance == s.forks.clearance_mm * 1e-3 == 0.0005
    assert s.hexapod.max_velocity == s.hexapod.max_velocity_mm_s * 1e-3
    assert s.igps.angle_noise_rad == pytest.approx(s.igps.angle_noise_arcsec / 206264.806, rel=1e-9)
    assert s.agv.parking_error_rad == pytest.approx([x * 3.141592653589793 / 180 for x in s.agv.parking_error_deg])
    assert s.tracker.transverse_mpe_per_m == s.tracker.transverse_mpe_um_per_m * 1e-6
    assert s.plungers.spring_rate == s.plungers.spring_rate_n_per_mm * 1e3
    with pytest.raises(AttributeError, match="no key or SI accessor 'clearence'"):
        s.forks.clearence


def test_every_table_has_unambiguous_si_names():
    import dataclasses
    import typing

    from twin.scenario import SCHEMAS

    seen = 0
    for schema, _ in SCHEMAS.values():
        for name, tp in typing.get_type_hints(schema).items():
            if dataclasses.is_dataclass(tp):
                seen += len(tp._si_names())  # raises on two keys with one SI name
    assert seen > 40


def test_non_finite_numbers_and_bad_seeds_are_one_clear_line(tmp_path, capsys):
    msg = _error(TEXT.replace("angle_noise_arcsec = 2.0", "angle_noise_arcsec = nan"))
    assert "igps.angle_noise_arcsec" in msg and "not a finite number" in msg
    assert main(["info", str(DEFAULT), "--seed", "-1"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--seed: -1 must be 0 or more" in err and "Traceback" not in err


def test_a_scenarios_fingerprint_follows_its_content_not_its_place(tmp_path):
    """A study compares it to know it still runs the scenario it started with: the same files
    copied elsewhere keep it; an edited base, a value or a CSV the scenario names changes it;
    a comment does not (the table is the same)."""
    import shutil

    from twin.scenario import fingerprint

    for name in ("paper_cell.toml", "fork_lug_docking.toml"):
        shutil.copy(ROOT / "scenarios" / name, tmp_path / name)
    shutil.copytree(ROOT / "scenarios" / "paper_cell", tmp_path / "paper_cell")
    paper = tmp_path / "paper_cell.toml"
    first = fingerprint(paper)
    assert re.fullmatch(r"[0-9a-f]{64}", first)
    assert fingerprint(ROOT / "scenarios" / "paper_cell.toml") == first
    paper.write_text(paper.read_text() + "\n# a note\n")
    assert fingerprint(paper) == first
    csv = tmp_path / "paper_cell" / "part_points.csv"
    text = csv.read_text()
    csv.write_text(text + "\n")   # one byte more: the file is not the same
    assert fingerprint(paper) != first
    csv.write_text(text)
    assert fingerprint(paper) == first
    base = tmp_path / "fork_lug_docking.toml"
    base.write_text(base.read_text().replace("max_iterations = 5", "max_iterations = 6"))
    assert fingerprint(paper) != first
