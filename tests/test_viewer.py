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
from twin.front.cli import main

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


def _time_panel(rrd: Path) -> dict[str, list]:
    """The time panel's settings in the recording's own blueprint (component → values)."""
    from rerun.chunk import RrdReader

    reader = RrdReader(rrd)
    out = {}
    for chunk in reader.stream(store=reader.blueprints()[0]):
        if str(chunk.entity_path) == "/time_panel":
            rb = chunk.to_record_batch()
            out.update({n.split(":")[1]: rb.column(n).to_pylist()[0] for n in rb.schema.names
                        if n.startswith("TimePanelBlueprint:")})
    return out


def test_every_recording_opens_on_the_simulated_clock(dock_recording, inspect_runs):
    """rerun stamps every row with its own log_time too; a viewer that opens on it shows "No data
    available" in every plot of a run (issue 40). Each job's blueprint names sim_time."""
    _, _, inspect_out = inspect_runs.read(0)
    for rrd in (dock_recording, inspect_out / "inspect.rrd"):
        assert _time_panel(rrd).get("timeline") == ["sim_time"], rrd


#: How long the browser test waits for the viewer to receive and draw the whole recording. The wasm
#: viewer on a software rasteriser needs about 50 s on an idle 2-core machine and minutes beside a
#: docking study (FINDINGS); the test ends as soon as what it checks holds and has stopped changing.
SETTLE_DEADLINE_S = 600.0
POLL_S = 3.0
STABLE_POLLS = 3
#: A screenshot waits for the page to draw a frame; while the wasm viewer decodes the recording on a
#: loaded machine, one frame has taken over 30 s (playwright's default timeout: the CI run of stop
#: 48). A screenshot that does not come is a viewer still busy, not a failure: the poll goes on
#: until SETTLE_DEADLINE_S.
SHOT_TIMEOUT_S = 90.0


def scene_share(img: np.ndarray, top: int = 40) -> float:
    """The share of the viewer's pixels (below its top bar) that differ from the 3-D view's
    background, the image's most common colour."""
    body = img[top:].reshape(-1, 3).astype(int)
    colours, counts = np.unique(body, axis=0, return_counts=True)
    bg = colours[np.argmax(counts)]
    return float(np.mean(np.abs(body - bg).max(axis=1) > 25))


def coloured_share(img: np.ndarray) -> float:
    """The share of saturated pixels: a plot's drawn series (the viewer's frame, grid, text and an
    empty plot's "No data available" are grey)."""
    hsv = cv2.cvtColor(np.ascontiguousarray(img), cv2.COLOR_RGB2HSV)
    return float(np.mean((hsv[..., 1] > 100) & (hsv[..., 2] > 60)))


#: The viewer's frame at 1600×1000: its top bar and the collapsed time panel at the bottom [px];
#: a view's own header [px].
VIEWPORT, TOP_BAR, TIME_PANEL, VIEW_HEADER = (1600, 1000), 36, 32, 30


def dock_panels(img: np.ndarray) -> dict[str, np.ndarray]:
    """The docking layout's views, cut from a screenshot by the blueprint's own shares."""
    from twin.record.blueprint import DOCK_COLUMN_SHARES, DOCK_ROW_SHARES

    w, h = VIEWPORT
    split = int(w * DOCK_COLUMN_SHARES[0] / sum(DOCK_COLUMN_SHARES))
    bottom = h - TIME_PANEL
    edges = TOP_BAR + np.cumsum([0, *DOCK_ROW_SHARES]) / sum(DOCK_ROW_SHARES) * (bottom - TOP_BAR)
    half = (w - split) // 2
    panels = {"cell": img[TOP_BAR + VIEW_HEADER:bottom, :split - 10]}
    for row, names in ((2, ("global stage errors", "local stage errors")), (3, ("forks before", "forks after")),
                       (4, ("leg lengths", "plungers"))):
        for k, name in enumerate(names):
            x0 = split + k * half
            panels[name] = img[int(edges[row]) + VIEW_HEADER:int(edges[row + 1]) - 4, x0 + 6:x0 + half - 6]
    return panels


def dock_figures(img: np.ndarray) -> dict[str, float]:
    """What the browser test reads off a screenshot: the 3-D scene's share of its view and, for
    every plot, the share of its area its series cover."""
    return {name: (scene_share(p, top=0) if name == "cell" else coloured_share(p))
            for name, p in dock_panels(img).items()}


#: What a docking recording's viewer must show at first sight, without a click: the scene fills
#: a fifth of its view (28 % measured; 2 % while it arrives), every plot has drawn data (1.4–3.0 %
#: of each plot's area measured, 0 on a timeline without the data).
DOCK_SHOWS = {"cell": 0.15, **{name: 0.005 for name in ("global stage errors", "local stage errors", "forks before",
                                                         "forks after", "leg lengths", "plungers")}}


def settled_screenshot(rrd: Path, png: Path, figures, wants: dict[str, float], extra=()) -> dict[str, float]:
    """A screenshot of `rrd` in rerun's web viewer once the viewer has received and drawn the
    whole recording: each of `figures(image)` at least its share in `wants`, and no figure
    changed over the last STABLE_POLLS screenshots. A viewer that has not got there by
    SETTLE_DEADLINE_S fails the test, naming the figures short of their share."""
    from playwright.sync_api import TimeoutError as NoFrame

    from twin.front.view import WebViewer

    history: list[dict[str, float]] = []
    stalls = 0
    with WebViewer(rrd, web_port=9191, grpc_port=9977, extra=extra) as viewer, sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=BROWSER, args=["--no-sandbox", "--use-angle=swiftshader",
                                                                     "--enable-unsafe-swiftshader"])
        page = browser.new_page(viewport={"width": VIEWPORT[0], "height": VIEWPORT[1]})
        t0 = time.monotonic()
        while True:   # the server takes a moment to listen
            try:
                # "commit": the page's response has come; the wasm viewer's loading is what the
                # poll below waits for, on a loaded machine longer than goto's 30 s
                page.goto(viewer.url, wait_until="commit", timeout=SHOT_TIMEOUT_S * 1000)
                break
            except Exception:
                if time.monotonic() - t0 > 120:
                    raise
                time.sleep(1.0)
        while True:
            page.wait_for_timeout(POLL_S * 1000)
            try:
                page.screenshot(path=str(png), timeout=SHOT_TIMEOUT_S * 1000)
            except NoFrame:
                stalls += 1
                if time.monotonic() - t0 > SETTLE_DEADLINE_S:
                    pytest.fail(f"the viewer drew no frame for {SHOT_TIMEOUT_S:.0f} s at the deadline "
                                f"({time.monotonic() - t0:.0f} s, {len(history)} screenshots, {stalls} stalled)")
                continue
            history.append(figures(cv2.cvtColor(cv2.imread(str(png)), cv2.COLOR_BGR2RGB)))
            last = history[-STABLE_POLLS:]
            shown = all(last[-1][k] >= v for k, v in wants.items())
            still = len(last) == STABLE_POLLS and all(abs(f[k] - last[-1][k]) < 1e-3 for f in last for k in f)
            if shown and still:
                break
            if time.monotonic() - t0 > SETTLE_DEADLINE_S:
                short = {k: round(history[-1][k], 4) for k, v in wants.items() if history[-1][k] < v}
                pytest.fail(f"the viewer had not drawn the recording after {time.monotonic() - t0:.0f} s "
                            f"({len(history)} screenshots, {stalls} stalled): short of their share {short} (wanted {wants}); "
                            f"the last screenshot is {png}")
        browser.close()
    print(f"viewer settled after {time.monotonic() - t0:.0f} s ({len(history)} screenshots, {stalls} stalled)")
    return history[-1]


@needs_browser
def test_the_docking_recording_in_a_real_browser(dock_recording, tmp_path):
    """The default docking recording in rerun's web viewer with its own layout, as a user opens
    it: once it has arrived, the 3-D scene fills its view and every plot shows data, with no
    click (issue 40: the viewer on rerun's log_time showed "No data available" in every plot)."""
    png = tmp_path / "dock.png"
    shown = settled_screenshot(dock_recording, png, dock_figures, DOCK_SHOWS)
    shutil.copy(png, Path("/tmp") / "twin_viewer_dock.png")
    print("viewer: " + ", ".join(f"{k} {v * 100:.1f} %" for k, v in shown.items()))
    img = cv2.imread(str(png))
    assert img.std() > 5  # not a blank page


def test_view_names_a_missing_or_wrong_recording(tmp_path, capsys):
    assert main(["view", str(tmp_path / "missing.rrd")]) == 2
    assert "no such recording" in capsys.readouterr().err
    assert main(["view", str(tmp_path)]) == 2          # a directory without a recording
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "expected one .rrd" in err
    (tmp_path / "notes.txt").write_text("x")
    assert main(["view", str(tmp_path / "notes.txt")]) == 2
    assert "not a rerun recording" in capsys.readouterr().err
