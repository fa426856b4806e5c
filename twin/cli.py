"""twin: a physics-simulated digital twin of measurement-assisted aircraft assembly.

The command line is argparse and calls into the jobs, tools and reports, nothing else.

Every registered job (`twin.jobs.JOBS`) is a sub-command; the tools (snapshot, info,
montecarlo, trial, budget, design, fit, circle, tour, view) follow. Every user error (`TwinError`) is one line on stderr
and exit status 2; a bug keeps its traceback. A job run that ends stopped or unconverged
exits 3, after writing its report.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
import time
from pathlib import Path

import numpy as np

from twin.arguments import count, natural, port, positive
from twin.errors import TwinError
from twin.jobs import JOBS
from twin.progress import progress_bar


def _docking_scenario(path: str):
    return JOBS["dock"].load(path)


def _cmd_job(args) -> int:
    job = JOBS[args.command]
    return job.impl().run_cli(job.load(args.scenario), args)


def _cmd_snapshot(args) -> int:
    import cv2

    from twin import render
    from twin.cell import build_cell

    cell = build_cell(_docking_scenario(args.scenario), seed=args.seed)
    image = render.render(cell.model, cell.data, args.camera, width=args.width, height=args.height)
    if not cv2.imwrite(args.output, cv2.cvtColor(image, cv2.COLOR_RGB2BGR)):
        raise TwinError(f"cannot write image to {args.output}")
    print(f"{args.output}: {image.shape[1]}×{image.shape[0]} from camera '{args.camera}'")
    return 0


def _cmd_info(args) -> int:
    from twin.cell import build_cell
    from twin.cell.counts import model_counts

    cell = build_cell(_docking_scenario(args.scenario), seed=args.seed)
    counts = model_counts(cell.model)
    if args.json:
        print(json.dumps({"scenario": args.scenario, "seed": cell.seed, "counts": counts}, indent=2))
    else:
        print(f"{args.scenario} (seed {cell.seed}): " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    return 0


def _cmd_fit(args) -> int:
    from twin.errors import SolverError
    from twin.pointsio import match, read_points
    from twin.reports.tools import fit_summary, print_fit
    from twin.solvers.registration import robust_fit

    names_a, a = read_points(args.from_csv)
    names_b, b = read_points(args.to_csv)
    names, pa, pb = match(names_a, a, names_b, b)
    if len(names) < 3:
        raise SolverError(f"only {len(names)} point name(s) appear in both {args.from_csv} and "
                          f"{args.to_csv}; a fit needs at least 3")
    sigma = args.sigma_mm * 1e-3 if args.sigma_mm is not None else None
    result = robust_fit(pa, pb, args.model, sigma=sigma)
    gross = [names[i] for i in result.gross_errors]
    out = {"model": args.model, "matched_points": names,
           "unmatched": sorted(set(names_a) ^ set(names_b)),
           "all_points": fit_summary(result.fit_all, names),
           "gross_errors": gross,
           "noise_sigma_mm": result.sigma * 1e3, "gross_error_threshold_mm": result.threshold * 1e3,
           "without_gross_errors": fit_summary(result.fit, names) if gross else None,
           "consistent_with_sigma": result.consistent, "chi2_per_dof": result.chi2_per_dof}
    if args.model == "rigid":
        for k in ("all_points", "without_gross_errors"):
            if out[k]:
                out[k].pop("scale_ppm")
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print_fit(out, args.from_csv, args.to_csv)
    if result.consistent is False:
        rms = float(np.sqrt(np.mean(result.fit.norms[np.setdiff1d(np.arange(len(names)), result.gross_errors)] ** 2)))
        print(f"twin: error: fit: the {len(names) - len(gross)} points kept do not fit one {args.model} transform within "
              f"--sigma-mm {args.sigma_mm:g}: residual RMS {rms * 1e3:.4g} mm = {rms / sigma:.1f}σ "
              f"(χ²/dof {result.chi2_per_dof:.1f}); the point sets are mutually inconsistent", file=sys.stderr)
        return 2   # refused, as issue 14 asks: the fit above is printed with its verdict, not used
    return 0


def _cmd_circle(args) -> int:
    import cv2

    from twin.errors import DataError
    from twin.reports.tools import print_circle
    from twin.solvers.circle import find_circle

    image = cv2.imread(args.image, cv2.IMREAD_UNCHANGED)
    if image is None:
        raise DataError(f"{args.image}: cannot read as an image")
    if image.ndim == 3:
        image = cv2.cvtColor(image, cv2.COLOR_BGRA2RGB if image.shape[2] == 4 else cv2.COLOR_BGR2RGB)
    method = args.method or ("paper" if args.radius_px else "geometric")
    try:
        fit = find_circle(image, radius_px=args.radius_px, method=method)
    except TwinError as exc:
        raise type(exc)(f"{args.image}: {exc}") from None
    out = {"image": args.image, "method": fit.method, "centre_u_px": float(fit.centre[0]),
           "centre_v_px": float(fit.centre[1]), "radius_px": fit.radius, "inliers": fit.inliers,
           "rms_px": fit.rms, "coverage_deg": float(np.degrees(fit.coverage)),
           "support_deg": float(np.degrees(fit.support)), "radial_gradient_percent": 100.0 * fit.aligned,
           "edge_contrast_over_noise": fit.contrast}
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print_circle(out)
    return 0


def _cmd_tour(args) -> int:
    from twin.pointsio import read_points
    from twin.reports.tools import print_tour
    from twin.solvers import tour

    names, pts = read_points(args.points)
    t0 = time.perf_counter()
    result = tour.solve(tour.distance_matrix(pts), args.method, np.random.default_rng(args.seed))
    out = {"points": args.points, "method": result.method, "seed": args.seed,
           "length_mm": result.length * 1e3, "order": [names[i] for i in result.order],
           "wall_time_s": time.perf_counter() - t0}
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print_tour(out)
    return 0


def _cmd_montecarlo(args) -> int:
    from twin.reports.study import print_study
    from twin.study import run_study

    out = Path(args.out) if args.out else Path("runs") / "montecarlo"
    with progress_bar(args.json) as progress:
        summary = run_study(args.scenario, trials=args.trials, seed=args.seed, out=out,
                            workers=args.workers or os.cpu_count() or 1, backend=args.backend,
                            address=args.address, sweeps=args.sweep, resume=args.resume,
                            until_stable=args.until_stable, progress=progress)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print_study(summary, args.scenario, args.seed, out, JOBS[summary['job']].impl().PAPER_LIMITS)
    return 0


def _cmd_trial(args) -> int:
    from twin.replay import replay_trial
    from twin.reports.study import print_replay

    r = replay_trial(args.study, args.index, args.point, out=Path(args.out) if args.out else None,
                     record=not args.no_record)
    if args.json:
        print(json.dumps(r, indent=2))
    else:
        print_replay(r)
    return 0 if r["ok"] else 3


def _cmd_budget(args) -> int:
    from twin.budget import run_budget
    from twin.reports.budget import budget_table

    if args.list:
        from twin.budget import sources_of
        from twin.jobs import for_scenario
        from twin.scenario import load_scenario

        _, sources, streams = sources_of(for_scenario(load_scenario(args.scenario).job), None)
        if args.json:
            print(json.dumps({"sources": {s_.name: s_.description for s_ in sources}, "streams": streams}, indent=2))
            return 0
        print("sources (oat):")
        for s_ in sources:
            print(f"  {s_.name:<18} {s_.description}")
        print("random streams (sobol):")
        for name, what in streams.items():
            print(f"  {name:<18} {what}")
        return 0
    if args.trials is None:
        raise TwinError("budget: --trials is required (or --list)")
    out = Path(args.out) if args.out else Path("runs") / "budget"
    with progress_bar(args.json) as progress:
        result = run_budget(args.scenario, method=args.method, trials=args.trials, seed=args.seed, out=out,
                            workers=args.workers or os.cpu_count() or 1, backend=args.backend, address=args.address,
                            resume=args.resume, sources=args.sources.split(",") if args.sources else None,
                            progress=progress)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(budget_table(result))
        print(f"budget {out / 'budget.json'}, {out / 'budget.csv'}, {out / 'budget.png'}")
    return 0


def _cmd_design(args) -> int:
    from twin.design.run import run_design
    from twin.design.search import OBJECTIVES

    out = Path(args.out) if args.out else Path("runs") / "design"
    with progress_bar(args.json) as progress:
        result = run_design(args.scenario, vary=args.vary, objective=args.objective, evaluations=args.evaluations,
                            out=out, seed=args.seed, min_transmitters=args.min_transmitters, random=args.random,
                            validate_trials=args.validate, workers=args.workers or os.cpu_count() or 1,
                            snapshots=not args.no_snapshots, hold=tuple(args.hold or ()),
                            save_as=Path(args.save_as) if args.save_as else None,
                            command="twin " + shlex.join(args.argv), progress=progress)
    if args.json:
        print(json.dumps({k: result[k] for k in ("base", "design", "changed", "random", "validation") if k in result},
                         indent=2, default=float))
        return 0
    b, d = result["base"], result["design"]
    print(f"objective: predicted p95 of {OBJECTIVES[args.objective][0]}: {b['objective']:.3f} → "
          f"{d['objective']:.3f} mm ({result['search']['evaluations']} evaluations, "
          f"{result['search']['seconds']:.0f} s)")
    for k, v in result["changed"].items():
        print(f"  {k} = {v!r} (was {b['values'][k]!r})")
    if result.get("random"):
        print(f"best of {result['random']['n']} random feasible layouts: {result['random']['best']:.3f} mm")
    for g in (result.get("validation") or {}).get("gains", []):
        sim = "—" if g["simulated"] is None else f"{g['simulated']:+.3f}"
        print(f"  simulated {g['layout']} against the {g['against']}, {g['figure']}: p95 {sim} mm "
              f"(predicted {g['predicted']:+.3f}; " + ("too few trials for an interval" if g["inside"] is None else
                                                      f"{'inside' if g['inside'] else 'OUTSIDE'} the 95 % interval") + ")")
    print(f"design {out / 'design.toml'}, report {out / 'report.md'}")
    return 0


EXIT_STATUSES = """exit statuses: 0 the command did what it was asked (a docking docked, whatever its
sign-off says: the verdict is the first line of its output and report.json's sign_off); 2 a
user error (a bad argument, scenario or file: one line naming it); 3 a run stopped or did not
converge (its report is still written); 130 told to end (Ctrl-C, SIGTERM, SIGHUP; what was
measured is kept)."""


class Parser(argparse.ArgumentParser):
    """argparse with the twin's one error line (`twin: error: …`, exit 2) in place of the usage
    block, and every default shown in the help."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", argparse.ArgumentDefaultsHelpFormatter)
        kwargs.setdefault("epilog", EXIT_STATUSES)
        super().__init__(*args, **kwargs)

    def error(self, message: str):
        command = self.prog.removeprefix("twin").strip()
        self.exit(2, f"twin: error: {command + ': ' if command else ''}{message} (--help for usage)\n")


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("twin")
    except PackageNotFoundError:   # a checkout run without its install
        return "unknown"


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="twin", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"twin {_version()}")
    sub = parser.add_subparsers(dest="command", required=True)

    for job in JOBS.values():
        p = sub.add_parser(job.name, help=job.help)
        p.add_argument("scenario", metavar="SCENARIO", help="a scenario file (.toml)")
        job.impl().add_arguments(p)
        p.set_defaults(func=_cmd_job)

    p = sub.add_parser("snapshot", help="render the composed cell off-screen to a PNG (a docking scenario)")
    p.add_argument("scenario", metavar="SCENARIO", help="a scenario file (.toml)")
    p.add_argument("--camera", default="overview", help="'overview' or a model camera name")
    p.add_argument("-o", "--output", default="cell.png", help="the PNG to write")
    p.add_argument("--width", type=count, help="image width [px] (default: the camera's)")
    p.add_argument("--height", type=count, help="image height [px] (default: the camera's)")
    p.add_argument("--seed", type=natural, help="the as-built world's seed (default: the scenario's)")
    p.set_defaults(func=_cmd_snapshot)

    p = sub.add_parser("info", help="compose the cell and print its element counts (a docking scenario)")
    p.add_argument("scenario", metavar="SCENARIO", help="a scenario file (.toml)")
    p.add_argument("--seed", type=natural, help="the as-built world's seed (default: the scenario's)")
    p.add_argument("--json", action="store_true", help="print the counts as JSON")
    p.set_defaults(func=_cmd_info)

    p = sub.add_parser("montecarlo", help="accuracy study over many full runs of the scenario's job")
    p.add_argument("scenario", metavar="SCENARIO", help="a scenario file (.toml)")
    p.add_argument("--trials", type=count, required=True, help="trials per sweep point")
    p.add_argument("--workers", type=count, help="parallel workers (default: the core count)")
    p.add_argument("--backend", choices=("local", "ray"), default="local")
    p.add_argument("--address", help="Ray cluster to join (ray backend)")
    p.add_argument("--out", help="study directory (default runs/montecarlo)")
    p.add_argument("--resume", action="store_true", help="run only the trials missing from --out")
    p.add_argument("--sweep", action="append", metavar="KEY=V1,V2,…",
                   help="run the study at each value of a numeric scenario key (repeatable)")
    p.add_argument("--until-stable", type=positive, metavar="TOL",
                   help="add trials in batches until the p95s are stable to TOL (relative, JCGM 101)")
    p.add_argument("--seed", type=natural, default=0, help="the study's seed (default 0)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=_cmd_montecarlo)

    p = sub.add_parser("trial", help="run one trial of a study or budget again, as it ran, with its report "
                       "and recording, and compare its row with the journal's")
    p.add_argument("study", metavar="DIR", help="the study's or budget's directory (its study.json and trials.jsonl)")
    p.add_argument("index", type=natural, help="the trial's index (a row's `index`)")
    p.add_argument("--point", type=natural, default=0, help="the sweep point or budget setting (a row's `point`; default 0)")
    p.add_argument("--out", help="output directory (default DIR/trial-POINT-INDEX)")
    p.add_argument("--no-record", action="store_true", help="write no recording")
    p.add_argument("--json", action="store_true", help="print the result as JSON instead of text")
    p.set_defaults(func=_cmd_trial)

    p = sub.add_parser("budget", help="which error source limits the job: each source's share of the "
                       "true error, one at a time (oat), only its removal half (without: all on less each "
                       "source) or by Sobol indices (sobol)")
    p.add_argument("scenario", metavar="SCENARIO", help="a scenario file (.toml)")
    p.add_argument("--trials", type=count,
                   help="trials per setting (oat, without) or base samples, a power of 2 (sobol)")
    p.add_argument("--method", choices=("oat", "without", "sobol"), default="oat")
    p.add_argument("--list", action="store_true", help="list the job's sources and random streams, and exit")
    p.add_argument("--workers", type=int, help="parallel workers (default: the core count)")
    p.add_argument("--backend", choices=("local", "ray"), default="local")
    p.add_argument("--address", help="Ray cluster to join (ray backend)")
    p.add_argument("--out", help="budget directory (default runs/budget)")
    p.add_argument("--resume", action="store_true", help="run only the trials missing from --out")
    p.add_argument("--sources", help="comma-separated subset of the sources (oat, without) or streams (sobol)")
    p.add_argument("--seed", type=natural, default=0, help="the budget's seed (default 0)")
    p.add_argument("--json", action="store_true", help="print the budget (or, with --list, the sources) as JSON")
    p.set_defaults(func=_cmd_budget)

    p = sub.add_parser("design", help="lay out a docking cell by its predicted accuracy (differential "
                       "evolution over scenario keys), and prove the gain by Monte Carlo")
    p.add_argument("scenario", metavar="SCENARIO", help="a scenario file (.toml)")
    p.add_argument("--vary", action="append", metavar="KEY=LO:HI|KEY=A,B,…", required=True,
                   help="a scenario key and its bounds or choices (repeatable; arrays by index: "
                        "igps.transmitters[2].position_m[2])")
    p.add_argument("--objective", default="coaxiality_above_floor",
                   choices=("coaxiality_above_floor", "worst_coaxiality", "worst_kc"))
    p.add_argument("--hold", action="append", choices=("coaxiality_above_floor", "worst_coaxiality", "worst_kc"),
                   help="a figure whose predicted p95 may not rise above the base layout's (repeatable)")
    p.add_argument("--evaluations", type=count, default=400, help="predictions the search may make (about; default 400)")
    p.add_argument("--min-transmitters", type=count, default=2, help="each receiver seen by at least this many (default 2)")
    p.add_argument("--random", type=natural, default=50, help="random feasible layouts to compare with (0: none; default 50)")
    p.add_argument("--validate", type=natural, default=0, metavar="TRIALS",
                   help="Monte Carlo trials per layout (base, design, best random) on common seeds")
    p.add_argument("--workers", type=count, help="parallel workers for --validate (default: the core count)")
    p.add_argument("--out", help="design directory (default runs/design)")
    p.add_argument("--seed", type=natural, default=0, help="the search's and the studies' seed (default 0)")
    p.add_argument("--no-snapshots", action="store_true", help="skip the layouts' snapshots")
    p.add_argument("--save-as", metavar="FILE.toml", help="also write the design overlay here (e.g. scenarios/)")
    p.add_argument("--json", action="store_true", help="print the result as JSON instead of text")
    p.set_defaults(func=_cmd_design)

    p = sub.add_parser("fit", help="best-fit transform mapping FROM points onto TO points "
                       "(CSV name,x,y,z in mm), with residuals and gross errors")
    p.add_argument("from_csv", metavar="FROM.csv")
    p.add_argument("to_csv", metavar="TO.csv")
    p.add_argument("--model", choices=("rigid", "similarity"), default="rigid",
                   help="rigid (rotation and translation) or similarity (and a scale)")
    p.add_argument("--sigma-mm", type=positive,
                   help="known per-axis measurement noise for the gross-error test "
                        "(default: estimated from the points)")
    p.add_argument("--json", action="store_true", help="print the result as JSON instead of text")
    p.set_defaults(func=_cmd_fit)

    p = sub.add_parser("circle", help="centre and radius of the hole edge in an image (pixels)")
    p.add_argument("image")
    p.add_argument("--radius-px", type=positive, help="expected radius [px] (enables the paper's fit)")
    p.add_argument("--method", choices=("geometric", "paper"),
                   help="final fit: free-radius geometric, or the paper's radius-constrained "
                        "(default: paper with --radius-px, geometric without)")
    p.add_argument("--json", action="store_true", help="print the result as JSON instead of text")
    p.set_defaults(func=_cmd_circle)

    p = sub.add_parser("tour", help="shortest closed tour through points (CSV name,x,y,z in mm)")
    p.add_argument("points", metavar="POINTS.csv")
    p.add_argument("--method", choices=("ga-aco+ls", "ga-aco", "nn+ls", "nn"), default="ga-aco+ls",
                   help="ga-aco: the gantry paper's genetic–ant-colony hybrid; +ls adds 2-opt/Or-opt local search; "
                        "nn: nearest neighbour (default ga-aco+ls)")
    p.add_argument("--seed", type=natural, default=0, help="the search's seed (default 0)")
    p.add_argument("--json", action="store_true", help="print the result as JSON instead of text")
    p.set_defaults(func=_cmd_tour)

    p = sub.add_parser("view", help="open a run's recording in rerun's viewer (--web: served on 127.0.0.1)")
    p.add_argument("recording", metavar="DIR|FILE.rrd")
    p.add_argument("--web", action="store_true", help="rerun's web viewer, bound to 127.0.0.1; prints the URL")
    p.add_argument("--web-port", type=port, default=9090, help="the web viewer's port (default 9090)")
    p.add_argument("--grpc-port", type=port, default=9876, help="the recording server's port (default 9876)")
    p.set_defaults(func=_cmd_view)
    return parser


def _cmd_view(args) -> int:
    from twin.view import view

    return view(args.recording, args.web, args.web_port, args.grpc_port)


def entry() -> None:
    """The `twin` command: `main`, then the process ends. Where a recording sink never took its
    recording (a viewer that went away), rerun's client would hold the process at its exit for
    as long as the sink stays open; everything the command writes is written by then, so the
    process ends without that wait."""
    code = main()
    try:
        sys.stdout.flush()
    except BrokenPipeError:   # the reader left before the last lines: as in `main`, quietly
        _quiet_stdout()
    recorder = sys.modules.get("twin.record.recorder")
    if recorder is not None and recorder.ABANDONED:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    raise SystemExit(code)


def _quiet_stdout() -> None:
    """stdout pointed at /dev/null: Python's own flush of a closed pipe at exit would print
    "Exception ignored … BrokenPipeError" otherwise."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())


def main(argv: list[str] | None = None) -> int:
    from twin.signals import ends_like_ctrl_c

    args = build_parser().parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)   # as given: `twin design` records it
    try:
        with ends_like_ctrl_c():
            return args.func(args)
    except TwinError as exc:
        print(f"twin: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:   # `twin … | head`: the reader has what it wanted; end quietly
        _quiet_stdout()
        return 0
    except OSError as exc:   # a file the command reads or writes (a full disk, a permission): the one line
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"twin: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:   # Ctrl-C, SIGTERM, SIGHUP: every clean-up has run
        print(f"twin: stopped ({getattr(exc, 'signal', 'SIGINT')}); what was measured is kept", file=sys.stderr)
        return 130
