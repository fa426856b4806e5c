"""What a person sees (issue 16): the recordings in rerun's web viewer, in a real browser
(Debian's chromium driven by playwright), and the recordings' own content."""

from __future__ import annotations

import shutil
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

from conftest import DEFAULT
from twin.cli import main

BROWSER = shutil.which("chromium")
try:
    from playwright.sync_api import sync_playwright
except ImportError:  # pragma: no cover - depends on the machine
    sync_playwright = None
needs_browser = pytest.mark.skipif(
    BROWSER is None or sync_playwright is None,
    reason="no browser for the viewer test: needs Debian's chromium (apt-get install chromium) and "
           "playwright (pip install playwright); .ci/run installs both where the machine allows")
RERUN = str(Path(sys.executable).with_name("rerun"))
#: The docking's views other than the cell (what an inspection recording must not show).
DOCK_ORIGINS = {"/errors/global", "/errors/local", "/forks/before", "/forks/after", "/legs/length", "/plungers"}
INSPECT_ORIGINS = {"/cell", "/deviation_map", "/errors/manufacturing", "/tracker", "/agv_track"}


@pytest.fixture(scope="module")
def dock_recording(tmp_path_factory) -> Path:
    """The default docking run, recorded."""
    out = tmp_path_factory.mktemp("viewer") / "dock"
    assert main(["dock", str(DEFAULT), "--seed", "0", "--out", str(out)]) == 0
    return out / "dock.rrd"


def _rows(rrd: Path) -> dict[str, int]:
    from rerun.chunk import RrdReader

    rows: dict[str, int] = {}
    for chunk in RrdReader(rrd).stream():
        rows[str(chunk.entity_path)] = rows.get(str(chunk.entity_path), 0) + chunk.num_rows
    return rows


def _view_origins(rrd: Path) -> dict[str, str]:
    """origin → view class of the recording's own blueprint."""
    from rerun.chunk import RrdReader

    reader = RrdReader(rrd)
    out = {}
    for chunk in reader.stream(store=reader.blueprints()[0]):
        rb = chunk.to_record_batch()
        if "ViewBlueprint:space_origin" in rb.schema.names:
            origin = rb.column("ViewBlueprint:space_origin").to_pylist()[0][0]
            out[origin] = rb.column("ViewBlueprint:class_identifier").to_pylist()[0][0]
    return out


def test_every_recording_verifies_and_the_docking_one_is_small(dock_recording, inspect_runs):
    _, _, inspect_out = inspect_runs.read(0)
    for rrd in (dock_recording, inspect_out / "inspect.rrd"):
        run = subprocess.run([RERUN, "rrd", "verify", str(rrd)], capture_output=True, text=True, timeout=120)
        assert run.returncode == 0, run.stdout + run.stderr
    size = dock_recording.stat().st_size / 2**20
    print(f"docking recording {size:.1f} MiB, inspection {(inspect_out / 'inspect.rrd').stat().st_size / 2**20:.1f} MiB")
    assert size <= 20.0


def test_the_docking_recording_holds_the_whole_cell(dock_recording):
    rows = _rows(dock_recording)
    cell = [e for e in rows if e.startswith("/cell/world/")]
    assert len(cell) >= 30, len(cell)
    # the AGV-parked hexapod base, its legs, the part and its lugs move over the run
    moving = [e for e in cell if rows[e] > 100]
    for name in ("hexapod_leg1", "hexapod_platform", "part_part", "part_lug2"):
        assert any(e.endswith(name) for e in moving), name


def test_the_inspection_recording_shows_only_inspection_views(inspect_runs):
    _, _, out = inspect_runs.read(0)
    views = _view_origins(out / "inspect.rrd")
    assert set(views) == INSPECT_ORIGINS and not (set(views) & DOCK_ORIGINS), views
    rows = _rows(out / "inspect.rrd")
    for origin in INSPECT_ORIGINS:  # and none of them is empty
        assert any(e == origin or e.startswith(origin + "/") for e in rows), origin


def _screenshot(rrd: Path, png: Path, extra=(), wait_s: float = 40.0) -> np.ndarray:
    from twin.view import WebViewer

    with WebViewer(rrd, web_port=9191, grpc_port=9977, extra=extra) as viewer, sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=BROWSER, args=["--no-sandbox", "--use-angle=swiftshader",
                                                                     "--enable-unsafe-swiftshader"])
        page = browser.new_page(viewport={"width": 1600, "height": 1000})
        for _ in range(60):  # the server takes a moment to listen
            try:
                page.goto(viewer.url)
                break
            except Exception:
                time.sleep(1.0)
        page.wait_for_timeout(wait_s * 1000)  # the wasm viewer needs real time (FINDINGS)
        page.screenshot(path=str(png))
        browser.close()
    return cv2.cvtColor(cv2.imread(str(png)), cv2.COLOR_BGR2RGB)


def scene_share(img: np.ndarray, top: int = 40) -> float:
    """The share of the viewer's pixels (below its top bar) that differ from the 3-D view's
    background, the image's most common colour."""
    body = img[top:].reshape(-1, 3).astype(int)
    colours, counts = np.unique(body, axis=0, return_counts=True)
    bg = colours[np.argmax(counts)]
    return float(np.mean(np.abs(body - bg).max(axis=1) > 25))


@needs_browser
def test_the_docking_recording_in_a_real_browser(dock_recording, tmp_path):
    """The default docking recording in rerun's web viewer: a screenshot of the whole layout,
    then the recording with its 3-D view alone (a blueprint that replaces the default), whose
    scene covers ≥ 8 % of the viewer."""
    import rerun.blueprint as rrb

    full = _screenshot(dock_recording, tmp_path / "dock.png")
    assert full.std() > 5  # not a blank page
    rbl = tmp_path / "scene_only.rbl"
    # the docking blueprint's own 3-D view (its eye where the run's blueprint puts it)
    from twin.scenario import load_scenario
    from twin.record.blueprint import cell_view

    rrb.Blueprint(cell_view(load_scenario(DEFAULT).target.position_m), collapse_panels=True).save("twin_dock", str(rbl))
    share = scene_share(_screenshot(dock_recording, tmp_path / "scene.png", extra=(rbl,)))
    shutil.copy(tmp_path / "dock.png", Path("/tmp") / "twin_viewer_dock.png")
    shutil.copy(tmp_path / "scene.png", Path("/tmp") / "twin_viewer_scene.png")
    print(f"3-D scene covers {share * 100:.1f} % of the viewer")
    assert share >= 0.08


def test_view_names_a_missing_or_wrong_recording(tmp_path, capsys):
    assert main(["view", str(tmp_path / "missing.rrd")]) == 2
    assert "no such recording" in capsys.readouterr().err
    assert main(["view", str(tmp_path)]) == 2          # a directory without a recording
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "expected one .rrd" in err
    (tmp_path / "notes.txt").write_text("x")
    assert main(["view", str(tmp_path / "notes.txt")]) == 2
    assert "not a rerun recording" in capsys.readouterr().err
