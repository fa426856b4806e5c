"""What a new user hits in the first hour (issue 40): every argument checked at the door, one
error line, outputs that belong to their run, help that names every argument, and the README's
table of commands against the parser."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest

from conftest import DEFAULT, IDEAL, ROOT
from twin.front.cli import build_parser, main


@pytest.mark.parametrize("argv, names", [
    (["hexapod-check", str(DEFAULT), "--poses", "0"], "--poses"),
    (["hexapod-check", str(DEFAULT), "--poses", "-1"], "--poses"),
    (["hexapod-check", str(DEFAULT), "--rotation-deg", "-2"], "--rotation-deg"),
    (["hexapod-check", str(DEFAULT), "--translation-mm", "nan"], "--translation-mm"),
    (["hexapod-check", str(DEFAULT), "--calibrate", "3"], "--calibrate"),
    (["tour", "points.csv", "--seed", "-1"], "--seed"),
    (["montecarlo", str(IDEAL), "--trials", "4", "--until-stable", "-0.1"], "--until-stable"),
    (["montecarlo", str(IDEAL), "--trials", "4", "--workers", "0"], "--workers"),
    (["montecarlo", str(IDEAL), "--trials", "0"], "--trials"),
    (["snapshot", str(DEFAULT), "--width", "0"], "--width"),
    (["dock", str(IDEAL), "--seed", "-5"], "--seed"),
    (["circle", "x.png", "--radius-px", "0"], "--radius-px"),
    (["view", "x.rrd", "--web-port", "70000"], "--web-port"),
])
def test_every_argument_is_checked_at_the_door(argv, names, capsys):
    """Issue 40: tracebacks (`--poses 0`, `--rotation-deg -2`, `tour --seed -1`), a study of
    100 000 trials (`--until-stable -0.1`), every core for `--workers 0`. Each is one line naming
    the argument, exit 2, in the twin's one error prefix."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("twin: error: ") and names in err, err


def test_a_refused_run_leaves_nothing_and_a_missing_record_directory_is_an_error(tmp_path, capsys):
    out = tmp_path / "refused"
    assert main(["dock", str(IDEAL), "--seed", "-5", "--out", str(out)]) == 2
    assert not out.exists()
    missing = tmp_path / "no_such_dir" / "x.rrd"
    assert main(["dock", str(IDEAL), "--record", str(missing), "--out", str(out)]) == 2
    assert "no directory" in capsys.readouterr().err
    assert not missing.parent.exists() and not out.exists()


def test_a_run_into_an_old_folder_leaves_none_of_the_old_runs_outputs(tmp_path):
    """Issue 40: a run into an earlier run's folder left that run's recording, frames and
    figures beside the new report. An earlier run's outputs go; a user's own file stays."""
    from twin.jobs.common import clear_earlier_run

    out = tmp_path / "run"
    out.mkdir()
    for name in ("report.json", "report.md", "dock.rrd", "fork1_camera.jpg", "forks.png", "errors.png"):
        (out / name).write_text("old")
    (out / "my_notes.txt").write_text("mine")
    assert clear_earlier_run(out) == 6
    assert sorted(p.name for p in out.iterdir()) == ["my_notes.txt"]
    (out / "plot.png").write_text("a user's, in a folder that held no run")
    assert clear_earlier_run(out) == 0 and (out / "plot.png").exists()


def test_integer_keys_are_sweepable():
    """Issue 40: `--sweep dock.igps_sweeps=2,20` said "must be an integer, got 2.0"."""
    from twin.studies.sweeps import parse_sweeps

    assert parse_sweeps(["dock.igps_sweeps=2,20"]) == [(("dock.igps_sweeps", 2),), (("dock.igps_sweeps", 20),)]
    (point,), = parse_sweeps(["camera.downscale=0.5"])
    assert point == ("camera.downscale", 0.5) and isinstance(point[1], float)


def test_version_and_the_budgets_list_as_json(capsys):
    assert main(["--version"]) == 0 and re.fullmatch(r"twin \S+\n", capsys.readouterr().out)
    assert main(["budget", str(IDEAL), "--list", "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)
    assert "igps_noise" in listed["sources"] and listed["streams"]


def test_a_closed_pipe_ends_quietly():
    """Issue 40: `… --json | head` printed "twin: error: Broken pipe"."""
    proc = subprocess.Popen(f"{sys.executable} -m twin budget {IDEAL} --list --json | head -1", shell=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    out, err = proc.communicate(timeout=120)
    assert out == "{\n" and err == "", err


def _options(parser) -> dict[str, set[str]]:
    """command → its options and positionals as the parser has them."""
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    out = {}
    for name, p in sub.choices.items():
        opts = set()
        for a in p._actions:
            if a.dest == "help":
                continue
            opts |= {o for o in a.option_strings if o.startswith("--")} or {a.metavar or a.dest}
        out[name] = opts
    return out


def test_every_argument_has_its_help_and_the_readme_names_it():
    """Issue 40: `--help` left out the scenario, `--seed`, `--json`, … and the README's table
    lacked `hexapod-check --translation-mm`, `snapshot --width`, … Every argument of every
    command has a help text, and the README's row for the command names it."""
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    bare = [f"{name} {a.option_strings or a.dest}" for name, p in sub.choices.items() for a in p._actions
            if a.dest != "help" and not a.help]
    assert not bare, f"arguments without help: {bare}"
    readme = (ROOT / "README.md").read_text()
    rows = {m.group(1): m.group(0) for m in re.finditer(r"^\| `twin ([a-z-]+) [^\n]*", readme, re.M)}
    missing = {name: sorted(o for o in opts if o.startswith("--") and o not in rows.get(name, ""))
               for name, opts in _options(parser).items()}
    missing = {k: v for k, v in missing.items() if v or k not in rows}
    assert not missing, f"the README's table lacks: {missing}"


def test_the_top_level_help_and_every_commands_help_print(capsys):
    """`twin --help` is a new user's first command; argparse %-formats every help string, and one
    bare "95 % interval" (the calibrate command's) made it a traceback (stop 48)."""
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    assert main(["--help"]) == 0
    text = capsys.readouterr().out
    assert all(name in text for name in sub.choices), text
    for name in sub.choices:
        assert main([name, "--help"]) == 0, name
        assert capsys.readouterr().out.startswith(f"usage: twin {name}"), name


def test_help_shows_defaults_and_exit_statuses(capsys):
    assert main(["montecarlo", "--help"]) == 0
    text = capsys.readouterr().out
    assert "(default: 0)" in text and "exit statuses" in text and "130" in text
