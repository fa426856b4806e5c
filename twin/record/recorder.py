"""Recordings for the rerun viewer (rerun-sdk 0.41): one `Recorder` per run.

Entity layout (each job's blueprint in `twin.record.blueprint` arranges it):
- `cell/world/…`: the whole MuJoCo model, every visible geom under its body, the bodies'
  poses over simulated time (`twin.record.scene`);
- `cell/…`: what the run measured and estimated in the cell — the iGPS transmitters, rays
  from the transmitters to the measured receivers, measured and true feature points, the
  estimated and the true part as ghosts;
- `cameras/fork<k>`: measurement-camera frames (JPEG) with the fitted circle drawn on a copy;
- `legs/length/<k>`, `legs/command/<k>`, `plungers/<name>`: time series;
- `errors/{true,estimated}/{position_mm,angle_deg}`: the docking metrics at each stage.

Timeline `sim_time` is the simulation clock. Scalars are buffered and sent as columns
(`send_columns`): one `log` per value costs 200× more (FINDINGS).
"""

from __future__ import annotations

import socket
import sys
import time
import urllib.parse
from collections import defaultdict
from pathlib import Path

import cv2
import numpy as np
import rerun as rr
from scipy.spatial.transform import Rotation

from twin.kernel.errors import TwinError
from twin.record.scene import Scene
from twin.kernel.signals import times_told
from twin.kernel.transforms import quat_xyzw_from_matrix


def annotated(image: np.ndarray, circle: tuple | None = None) -> np.ndarray:
    """An RGB copy of a camera frame with a fitted circle ((u, v), r) drawn on it — on the copy
    only, never on the measured image."""
    img = (image if image.ndim == 3 else cv2.cvtColor(image, cv2.COLOR_GRAY2RGB)).copy()
    if circle is not None:
        (u, v), r = circle
        s = 16  # fixed-point sub-pixel drawing
        width = max(1, img.shape[1] // 400)
        cv2.circle(img, (int(round(u * s)), int(round(v * s))), int(round(r * s)), (255, 40, 40),
                   width, cv2.LINE_AA, shift=4)
        cv2.drawMarker(img, (int(round(u)), int(round(v))), (255, 40, 40), cv2.MARKER_CROSS,
                       max(9, int(r // 8)), width)   # the fitted centre
    return img


#: How long a run waits for its recording sink to take what it was sent [s]: a viewer that went
#: away mid-run must not hold the command (issue 40); flushed in slices so that Ctrl-C and
#: SIGTERM, which Python takes between them, still end it within a second.
FLUSH_DEADLINE_S = 20.0
FLUSH_SLICE_S = 0.5
#: … and once the command has been told to end (a file takes its recording well within it).
ENDING_FLUSH_S = 2.0


#: The sinks the process must not wait for at its exit: those that had not taken their recording by
#: the deadline, and every viewer's stream. rerun's client waits for such a sink without end when
#: its stream is dropped (at the latest when the process exits), so the command's entry point ends
#: the process without that wait once its outputs are written (`twin.front.cli.entry`).
ABANDONED: list[str] = []
#: … and their recording streams, kept alive: a stream collected before the process ends waits in
#: its `__del__` for the sink without end (seen: the run's report written, the command held there).
_KEPT: list = []


def warn(message: str) -> None:
    print(f"twin: warning: {message}", file=sys.stderr, flush=True)


def reachable(address: str, timeout: float = 2.0) -> str | None:
    """None if a viewer listens at a rerun gRPC address (`rerun+http://HOST:PORT/proxy`), else
    why not: rerun's own client would retry it for ever, and its flush would never end."""
    url = urllib.parse.urlparse(address.replace("rerun+", "", 1))
    if not url.hostname:
        return "not a rerun address (rerun+http://HOST:PORT/proxy)"
    try:
        with socket.create_connection((url.hostname, url.port or 9876), timeout=timeout):
            return None
    except OSError as exc:
        return exc.strerror or str(exc)


class Recorder:
    """Logs a run; `path` saves to an .rrd file, `spawn`/`connect` stream to a viewer."""

    def __init__(self, application: str, *, seed: int, geometry, blueprint, path: Path | None = None,
                 spawn: bool = False, connect: str | None = None):
        """`geometry`: the run's model as `twin.cell.geometry.describe` reads it (it goes in with
        `cell`); `blueprint`: the job's layout, a function of the model's `Scene`."""
        self.scene = Scene(geometry)
        layout = blueprint(self.scene)
        self.rec = rr.RecordingStream(application, recording_id=f"{application}-{seed}")
        try:
            if path is not None:
                Path(path).parent.mkdir(parents=True, exist_ok=True)
                self.rec.save(str(path), default_blueprint=layout)
            elif spawn:
                self.rec.spawn(default_blueprint=layout)
            elif connect:
                why = reachable(connect)
                if why is None:
                    self.rec.connect_grpc(connect, default_blueprint=layout)
                else:   # the run goes on, unrecorded: its report is what matters
                    warn(f"--connect {connect}: no viewer there ({why}); the run goes on without its recording")
                    self.rec.memory_recording()
        except Exception as exc:  # rerun raises its own types for sinks
            raise TwinError(f"cannot open the recording sink: {exc}") from None
        self.path, self.sink = path, (str(path) if path is not None else connect or "the spawned viewer")
        self._series: dict[str, tuple[list, list]] = defaultdict(lambda: ([], []))
        self._poses: dict[str, tuple[list, list]] = defaultdict(lambda: ([], []))
        self.rec.log("run", rr.TextDocument(f"seed {seed}"), static=True)

    # --- time series, buffered ---------------------------------------------------------
    def scalar(self, entity: str, t: float, value: float) -> None:
        ts, vs = self._series[entity]
        ts.append(t)
        vs.append(float(value))

    def pose_at(self, entity: str, t: float, T: np.ndarray) -> None:
        """A pose of a time series (a ghost at 20 Hz): buffered, sent as columns."""
        ts, Ts = self._poses[entity]
        ts.append(t)
        Ts.append(np.array(T, float))

    def flush_series(self) -> None:
        for entity, (ts, vs) in self._series.items():
            if ts:
                self.rec.send_columns(entity, indexes=[rr.TimeColumn("sim_time", duration=ts)],
                                      columns=rr.Scalars.columns(scalars=vs))
        self._series.clear()
        for entity, (ts, Ts) in self._poses.items():
            if ts:
                T = np.array(Ts)
                self.rec.send_columns(entity, indexes=[rr.TimeColumn("sim_time", duration=ts)],
                                      columns=rr.Transform3D.columns(translation=T[:, :3, 3],
                                                                     quaternion=Rotation.from_matrix(T[:, :3, :3]).as_quat()))
        self._poses.clear()

    # --- the MuJoCo model --------------------------------------------------------------
    def cell(self, xpos: np.ndarray, xmat: np.ndarray) -> None:
        """Every visible geom and camera of the model, once (bodies where they are now, from the
        simulation's world poses); then `cell_poses` over the run."""
        self.scene.log_static(self.rec, xpos, xmat)

    def cell_poses(self, t: float, xpos: np.ndarray, xmat: np.ndarray) -> None:
        self.scene.record(t, xpos, xmat)

    # --- events ------------------------------------------------------------------------
    def at(self, t: float) -> None:
        self.rec.set_time("sim_time", duration=t)

    def pose(self, entity: str, T: np.ndarray) -> None:
        self.rec.log(entity, rr.Transform3D(translation=T[:3, 3], quaternion=quat_xyzw_from_matrix(T[:3, :3])))

    def static_box(self, entity: str, centre, half_size, colour) -> None:
        self.rec.log(entity, rr.Boxes3D(centers=[centre], half_sizes=[half_size], colors=[colour]), static=True)

    def static_points(self, entity: str, pts: np.ndarray, colour, radius=0.01) -> None:
        """`colour`: one (r, g, b) for all points, or a list of one per point."""
        colours = colour if isinstance(colour, list) else [colour]
        self.rec.log(entity, rr.Points3D(pts, colors=colours, radii=radius), static=True)

    def static_mesh(self, entity: str, vertices: np.ndarray, faces: np.ndarray, colour) -> None:
        self.rec.log(entity, rr.Mesh3D(vertex_positions=vertices, triangle_indices=faces,
                                       vertex_colors=[colour] * len(vertices)), static=True)

    def static_loop(self, entity: str, pts: np.ndarray, colour, radius=0.001) -> None:
        """A closed polyline through `pts` (a tour)."""
        self.rec.log(entity, rr.LineStrips3D([np.vstack([pts, pts[:1]])], colors=[colour], radii=radius),
                     static=True)

    def points(self, entity: str, pts: np.ndarray, colour, labels=None, radius=0.01) -> None:
        """Points at the current time (they move over the timeline)."""
        self.rec.log(entity, rr.Points3D(pts, colors=[colour], radii=radius, labels=labels))

    def rays(self, entity: str, origins: np.ndarray, ends: np.ndarray, colour) -> None:
        self.rec.log(entity, rr.LineStrips3D([[o, e] for o, e in zip(origins, ends)], colors=[colour], radii=0.003))

    def image(self, entity: str, image: np.ndarray, circle: tuple | None = None, quality: int = 85) -> None:
        img = annotated(image, circle)
        ok, buf = cv2.imencode(".jpg", cv2.cvtColor(img, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, quality])
        if ok:
            self.rec.log(entity, rr.EncodedImage(contents=buf.tobytes(), media_type="image/jpeg"))

    def track(self, entity: str, xy: np.ndarray, colour=(80, 160, 255)) -> None:
        """A 2-D polyline (static): a path in plan view."""
        self.rec.log(entity, rr.LineStrips2D([xy], colors=[colour], radii=0.005), static=True)

    def bars(self, entity: str, values) -> None:
        self.rec.log(entity, rr.BarChart(np.asarray(values, float)))

    def text(self, entity: str, message: str, level: str = "INFO") -> None:
        self.rec.log(entity, rr.TextLog(message, level=level))

    def close(self) -> None:
        """Everything logged sent to the sink, for at most FLUSH_DEADLINE_S; a sink that has not
        taken it by then is a warning, and the run's report is still written."""
        self.flush_series()
        self.scene.flush(self.rec)
        deadline = ENDING_FLUSH_S if times_told() else FLUSH_DEADLINE_S
        end = time.monotonic() + deadline
        ABANDONED.append(self.sink)   # until it has taken everything (a signal may end the wait anywhere)
        _KEPT.append(self.rec)
        while True:
            try:
                self.rec.flush(timeout_sec=FLUSH_SLICE_S)
                break
            except RuntimeError as exc:   # not all taken within the slice
                if time.monotonic() >= end:
                    warn(f"the recording sink {self.sink} had not taken the recording after "
                         f"{deadline:.0f} s ({str(exc).splitlines()[0]}); the recording is incomplete")
                    return
        # A file has all of it. A viewer's stream stays listed (and alive) even when its flush
        # returned: rerun's client may still hold the process at its exit for a viewer that
        # accepted and never reads; what the flush delivered is delivered.
        if self.path is not None:
            ABANDONED.remove(self.sink)
            _KEPT.remove(self.rec)
            self.rec.disconnect()
