"""`twin view DIR|FILE.rrd`: a recording in rerun's viewer — native, or (`--web`) rerun's web
viewer, its URL printed; either's server bound to 127.0.0.1 only.

The venv's `rerun` is a Python wrapper that spawns the viewer binary; ending the wrapper alone
leaves the binary serving (FINDINGS), so the server runs in its own process group and the
whole group is ended."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
import urllib.parse
from pathlib import Path

from twin.kernel.errors import TwinError


def recording(target: str | Path) -> Path:
    """The .rrd file itself, or the one recording in a run directory."""
    p = Path(target)
    if p.is_dir():
        found = sorted(p.glob("*.rrd"))
        if len(found) != 1:
            raise TwinError(f"{p}: expected one .rrd recording in the directory, found {len(found)}")
        return found[0]
    if not p.is_file():
        raise TwinError(f"{p}: no such recording")
    if p.suffix != ".rrd":
        raise TwinError(f"{p}: not a rerun recording (.rrd)")
    return p


def _rerun() -> str:
    exe = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))
    if not Path(exe).exists():
        raise TwinError("the rerun viewer is not installed (pip install rerun-sdk)")
    return exe


class WebViewer:
    """rerun's web viewer serving one recording on 127.0.0.1 (a context manager)."""

    def __init__(self, rrd: Path, web_port: int = 9090, grpc_port: int = 9876, extra: tuple[Path, ...] = ()):
        """`extra`: more files to open with it, e.g. a blueprint (.rbl) that replaces the default."""
        self.rrd, self.web_port, self.grpc_port, self.extra = rrd, web_port, grpc_port, tuple(extra)
        self.proc: subprocess.Popen | None = None

    @property
    def url(self) -> str:
        source = urllib.parse.quote(f"rerun+http://127.0.0.1:{self.grpc_port}/proxy", safe="")
        return f"http://127.0.0.1:{self.web_port}/?url={source}&renderer=webgl"

    def __enter__(self) -> "WebViewer":
        self.proc = subprocess.Popen([_rerun(), str(self.rrd), *map(str, self.extra), "--web-viewer", "--bind", "127.0.0.1",
                                      "--web-viewer-port", str(self.web_port), "--port", str(self.grpc_port)],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        return self

    def __exit__(self, *exc) -> None:
        if self.proc is not None and self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)


def native_command(rrd: Path) -> list[str]:
    return [_rerun(), str(rrd), "--bind", "127.0.0.1"]


def view(target: str, web: bool, web_port: int, grpc_port: int) -> int:
    rrd = recording(target)
    if not web:   # the native viewer's own server too: rerun binds every interface unless told
        return subprocess.call(native_command(rrd))
    with WebViewer(rrd, web_port, grpc_port) as viewer:
        print(f"{rrd}: rerun's web viewer on 127.0.0.1 only — open {viewer.url} (Ctrl-C ends it)", flush=True)
        try:
            while viewer.proc.poll() is None:
                time.sleep(0.5)
        except KeyboardInterrupt:
            pass
    return 0
