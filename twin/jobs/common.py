"""What the recorded jobs (`twin dock`, `twin inspect`) share on the command line: their
arguments, where their outputs go, and progress lines on stderr."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from twin.outdir import make_out_dir


def add_run_arguments(p, job: str) -> None:
    p.add_argument("--seed", type=int)
    p.add_argument("--out", help=f"output directory (default runs/{job}-<time>)")
    p.add_argument("--record", help=f"recording file (default OUT/{job}.rrd)")
    p.add_argument("--no-record", action="store_true")
    p.add_argument("--spawn", action="store_true", help="stream to a new rerun viewer instead of a file")
    p.add_argument("--connect", metavar="ADDR", help="stream to a running viewer (rerun+http://…/proxy)")
    p.add_argument("--json", action="store_true")


def outputs(args, job: str) -> tuple[Path, Path | None]:
    """The run's output directory and recording file (None: no recording or a live viewer)."""
    out = make_out_dir(Path(args.out) if args.out else Path("runs") / f"{job}-{time.strftime('%Y%m%d-%H%M%S')}")
    record = None
    if not args.no_record and not (args.spawn or args.connect):
        record = Path(args.record) if args.record else out / f"{job}.rrd"
    return out, record


def progress_printer(args):
    """Progress lines on stderr, silent with --json."""
    def progress(msg):
        if not args.json:
            print(f"  {msg}", file=sys.stderr, flush=True)
    return progress
