"""What the recorded jobs (`twin dock`, `twin inspect`) share on the command line: their
arguments, where their outputs go, and progress lines on stderr."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from twin.kernel.arguments import natural
from twin.kernel.errors import TwinError
from twin.kernel.outdir import make_out_dir

#: What a job run writes into its output directory: an earlier run's, found there, is removed
#: before the next one writes (issue 40: a new report beside the old run's recording, frames and
#: figures, so `twin view DIR` opened the wrong run). Only a folder holding a run's report.json
#: is cleared, and only these names: nothing else of the user's is touched.
RUN_OUTPUTS = ("report.json", "report.md", "*.rrd", "*.png", "*.jpg", "points.csv", "deviation_map.json",
               "runlog.jsonl")


def add_run_arguments(p, job: str) -> None:
    p.add_argument("--seed", type=natural, help="the run's seed (default: the scenario's `seed`)")
    p.add_argument("--out", help=f"output directory (default runs/{job}-<time>)")
    p.add_argument("--record", help=f"recording file (default OUT/{job}.rrd)")
    p.add_argument("--no-record", action="store_true", help="write no recording")
    p.add_argument("--spawn", action="store_true", help="stream to a new rerun viewer instead of a file")
    p.add_argument("--connect", metavar="ADDR", help="stream to a running viewer (rerun+http://…/proxy)")
    p.add_argument("--json", action="store_true", help="print the result as JSON instead of text")


def outputs(args, job: str) -> tuple[Path, Path | None]:
    """The run's output directory, cleared of an earlier run's outputs, and its recording file
    (None: no recording or a live viewer). A `--record` into a directory that does not exist is
    a user error, found before anything is made."""
    to_file = not args.no_record and not (args.spawn or args.connect)
    if to_file and args.record and not Path(args.record).parent.is_dir():
        raise TwinError(f"--record {args.record}: no directory {Path(args.record).parent} to write it in")
    out = make_out_dir(Path(args.out) if args.out else Path("runs") / f"{job}-{time.strftime('%Y%m%d-%H%M%S')}")
    cleared = clear_earlier_run(out)
    if cleared and not args.json:
        print(f"  {out}: removed {cleared} file(s) of an earlier run", file=sys.stderr, flush=True)
    if not to_file:
        return out, None
    return out, Path(args.record) if args.record else out / f"{job}.rrd"


def clear_earlier_run(out: Path) -> int:
    """Remove an earlier run's outputs (`RUN_OUTPUTS`) from `out` if it holds one; their count."""
    if not (out / "report.json").is_file():
        return 0
    stale = {f for pattern in RUN_OUTPUTS for f in out.glob(pattern) if f.is_file()}
    for f in stale:
        f.unlink()
    return len(stale)


def progress_printer(args):
    """Progress lines on stderr, silent with --json."""
    def progress(msg):
        if not args.json:
            print(f"  {msg}", file=sys.stderr, flush=True)
    return progress
