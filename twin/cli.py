"""The `twin` command line: parse arguments, call the Python API, print. Nothing else.

Every user error (`TwinError`) is one line on stderr and exit status 2; a bug keeps its
traceback. A docking run that ends stopped or unconverged exits 3, after writing its report.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from twin.errors import TwinError


def _load(path: str, job: str = "dock"):
    """A scenario for a command that needs a given job, or one clear line."""
    from twin.errors import ScenarioError
    from twin.scenario import load_scenario

    scenario = load_scenario(path)
    if scenario.job != job:
        raise ScenarioError(f"{path}: job = {scenario.job!r}; this command needs job = \"{job}\"")
    return scenario


def _cmd_hexapod_check(args) -> int:
    from twin.jobs.hexapod_check import run_hexapod_check

    scenario = _load(args.scenario)

    def progress(i, n, dp, da):
        if not args.json:
            print(f"  pose {i:3d}/{n}: position error {dp * 1e6:9.3f} µm, "
                  f"angle error {da * 1e6:9.3f} µrad", file=sys.stderr)

    report = run_hexapod_check(scenario, poses=args.poses, geometry=args.geometry, seed=args.seed,
                               translation=args.translation_mm * 1e-3,
                               rotation=np.radians(args.rotation_deg), progress=progress)
    summary = report.summary()
    if args.json:
        summary["per_pose"] = [
            {"commanded_mm_deg": _mm_deg(p.commanded), "true_mm_deg": _mm_deg(p.true),
             "position_error_um": p.position_error * 1e6, "angle_error_urad": p.angle_error * 1e6,
             "predicted_position_error_um": p.predicted_position_error * 1e6,
             "predicted_angle_error_urad": p.predicted_angle_error * 1e6}
            for p in report.poses]
        print(json.dumps(summary, indent=2))
    else:
        print(f"hexapod check: {summary['poses']} poses within ±{args.translation_mm:g} mm / "
              f"±{args.rotation_deg:g}° of home, controller geometry '{report.geometry}', "
              f"seed {summary['seed']}")
        print(f"{'':28s}{'simulated (truth)':>20s}{'predicted by kinematics':>26s}")
        print(f"{'max position error':28s}{summary['max_position_error_um']:17.3f} µm"
              f"{summary['max_predicted_position_error_um']:23.3f} µm")
        print(f"{'max angle error':28s}{summary['max_angle_error_urad']:15.3f} µrad"
              f"{max(p.predicted_angle_error for p in report.poses) * 1e6:21.3f} µrad")
        print(f"max leg-joint constraint residual {summary['max_joint_residual_um']:.3f} µm; "
              f"simulated {summary['sim_time_s']:.1f} s in {summary['wall_time_s']:.1f} s wall")
    return 0


def _mm_deg(pose):
    return [*(np.asarray(pose[:3]) * 1e3).tolist(), *np.degrees(pose[3:]).tolist()]


def _cmd_snapshot(args) -> int:
    from twin import render
    from twin.cell import build_cell

    import cv2

    cell = build_cell(_load(args.scenario), seed=args.seed)
    image = render.render(cell.model, cell.data, args.camera, width=args.width, height=args.height)
    if not cv2.imwrite(args.output, cv2.cvtColor(image, cv2.COLOR_RGB2BGR)):
        raise TwinError(f"cannot write image to {args.output}")
    print(f"{args.output}: {image.shape[1]}×{image.shape[0]} from camera '{args.camera}'")
    return 0


def _cmd_info(args) -> int:
    from twin.cell import build_cell
    from twin.cell.counts import model_counts

    cell = build_cell(_load(args.scenario), seed=args.seed)
    counts = model_counts(cell.model)
    if args.json:
        print(json.dumps({"scenario": args.scenario, "seed": cell.seed, "counts": counts}, indent=2))
    else:
        print(f"{args.scenario} (seed {cell.seed}): " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    return 0


def _fit_summary(fit, names) -> dict:
    from twin.transforms import make_T, pose_vector_from_T

    angles = np.degrees(pose_vector_from_T(make_T(fit.R))[3:])
    out = {"rotation": fit.R.tolist(), "translation_mm": (fit.t * 1e3).tolist(),
           "angles_xyz_deg": angles.tolist(), "points_used": int(fit.used.sum()),
           "rms_mm": fit.rms * 1e3}
    out["scale_ppm"] = (fit.scale - 1.0) * 1e6
    out["residuals"] = [{"name": n, "residual_mm": (r * 1e3).tolist(), "norm_mm": float(d * 1e3),
                         "used": bool(u)}
                        for n, r, d, u in zip(names, fit.residuals, fit.norms, fit.used)]
    return out


def _print_fit(title, s, model):
    print(f"{title}: {s['points_used']} points, RMS {s['rms_mm']:.4f} mm")
    for row in s["rotation"]:
        print("  R  " + "  ".join(f"{v:+.9f}" for v in row))
    print("  t  " + "  ".join(f"{v:+.4f}" for v in s["translation_mm"]) + "  mm")
    print("  extrinsic X-Y-Z angles  " + "  ".join(f"{v:+.6f}" for v in s["angles_xyz_deg"]) + "  deg")
    if model == "similarity":
        print(f"  scale  {s['scale_ppm']:+.3f} ppm")
    print(f"  {'point':12s}{'dx mm':>10s}{'dy mm':>10s}{'dz mm':>10s}{'|d| mm':>10s}")
    for r in s["residuals"]:
        flag = "" if r["used"] else "  (not used)"
        print(f"  {r['name']:12s}" + "".join(f"{v:10.4f}" for v in r["residual_mm"])
              + f"{r['norm_mm']:10.4f}{flag}")


def _cmd_fit(args) -> int:
    from twin.errors import SolverError
    from twin.pointsio import match, read_points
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
           "all_points": _fit_summary(result.fit_all, names),
           "gross_errors": gross,
           "noise_sigma_mm": result.sigma * 1e3, "gross_error_threshold_mm": result.threshold * 1e3,
           "without_gross_errors": _fit_summary(result.fit, names) if gross else None}
    if args.model == "rigid":
        for k in ("all_points", "without_gross_errors"):
            if out[k]:
                out[k].pop("scale_ppm")
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"best fit {args.from_csv} → {args.to_csv} ({args.model}), {len(names)} matched points"
          + (f"; unmatched: {', '.join(out['unmatched'])}" if out["unmatched"] else ""))
    _print_fit("all points", out["all_points"], args.model)
    print(f"gross-error test: σ = {out['noise_sigma_mm']:.4f} mm per axis, threshold "
          f"{out['gross_error_threshold_mm']:.4f} mm")
    if gross:
        print(f"gross errors: {', '.join(gross)}")
        _print_fit("without gross errors", out["without_gross_errors"], args.model)
    else:
        print("gross errors: none")
    return 0


def _cmd_circle(args) -> int:
    import cv2

    from twin.errors import DataError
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
           "rms_px": fit.rms, "coverage_deg": float(np.degrees(fit.coverage))}
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"{args.image}: centre (u, v) = ({fit.centre[0]:.4f}, {fit.centre[1]:.4f}) px, "
              f"radius {fit.radius:.4f} px ({fit.method}); {fit.inliers} edge points, "
              f"RMS {fit.rms:.4f} px, rim covered {out['coverage_deg']:.0f}°")
    return 0


def _cmd_tour(args) -> int:
    import time

    from twin.pointsio import read_points
    from twin.solvers import tour

    names, pts = read_points(args.points)
    t0 = time.perf_counter()
    result = tour.solve(tour.distance_matrix(pts), args.method, np.random.default_rng(args.seed))
    wall = time.perf_counter() - t0
    out = {"points": args.points, "method": result.method, "seed": args.seed,
           "length_mm": result.length * 1e3, "order": [names[i] for i in result.order],
           "wall_time_s": wall}
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"{args.points}: closed tour through {len(names)} points, {out['length_mm']:.3f} mm "
              f"({result.method}, seed {args.seed}, {wall:.2f} s)")
        print(" → ".join(out["order"]) + f" → {out['order'][0]}")
    return 0


def _cmd_measure(args) -> int:
    from pathlib import Path

    from twin.jobs.measure import run_measure

    report = run_measure(_load(args.scenario), seed=args.seed,
                         out=Path(args.out) if args.out else None)
    if args.json:
        print(json.dumps(report.as_dict(), indent=2))
        return 0
    print(f"{args.scenario}: one reading of every instrument (seed {report.seed})")
    print(f"{'instrument':16s}{'target':10s}{'measured':>30s}{'true':>30s}  fault")
    for r in report.log.readings:
        scale = [1e3 if q.endswith("_m") else np.degrees(1) for q in r.quantities]
        unit = "mm" if r.quantities[0].endswith("_m") else "deg"
        meas = "  ".join("—" if not np.isfinite(v) else f"{v * k:.5f}" for v, k in zip(r.measured, scale))
        true = "  ".join(f"{v * k:.5f}" for v, k in zip(r.true, scale))
        print(f"{r.instrument:16s}{r.target:10s}{meas:>27s} {unit:2s}{true:>27s} {unit:2s}  {r.fault or ''}")
    print("iGPS receivers (calibrated transmitter poses):")
    for e in report.receivers:
        err = f"error {e['error_mm']:.4f} mm" if "error_mm" in e else "unmeasured (< 2 rays)"
        print(f"  {e['name']}: {e['transmitters']} transmitters, {err}")
    if args.out:
        print(f"wrote {args.out}/readings.json and {len(report.frames)} camera frames")
    return 0


def _outputs(args, job: str):
    """The run's output directory and recording file (None: no recording or a live viewer)."""
    import time
    from pathlib import Path

    out = Path(args.out) if args.out else Path("runs") / f"{job}-{time.strftime('%Y%m%d-%H%M%S')}"
    record = None
    if not args.no_record and not (args.spawn or args.connect):
        record = Path(args.record) if args.record else out / f"{job}.rrd"
    return out, record


def _cmd_dock(args) -> int:
    from twin.jobs import paper_tables as paper
    from twin.jobs.dock import DOCKED, run_dock

    scenario = _load(args.scenario)
    out, record = _outputs(args, "dock")

    def progress(msg):
        if not args.json:
            print(f"  {msg}", file=sys.stderr, flush=True)

    report = run_dock(scenario, seed=args.seed, out=out, record=record, spawn=args.spawn,
                      connect=args.connect, progress=progress)
    if args.json:
        print(json.dumps(report.as_dict(), indent=2))
    else:
        print(f"twin dock {args.scenario} (seed {report.seed}): {report.status}"
              + (f" — {report.reason}" if report.reason else ""))
        print(f"{'stage':14s}{'true ΔP mm':>12s}{'true Δθ °':>12s}{'est. ΔP mm':>12s}{'est. Δθ °':>12s}")
        for st in report.stages:
            e = st.estimated
            print(f"{st.name:14s}{st.true['position_error_mm']:12.4f}{st.true['angle_error_deg']:12.5f}"
                  + (f"{e['position_error_mm']:12.4f}{e['angle_error_deg']:12.5f}" if e else ""))
        print(f"paper: after global {paper.GLOBAL[0]} mm / {paper.GLOBAL[1]}°, after local "
              f"{paper.LOCAL[0]} mm / {paper.LOCAL[1]}°")
        if report.forks_before and report.forks_after:
            print("per fork, |estimated| (true) against the paper's Tables 2 and 3, before → after:")
            for b, a in zip(report.forks_before, report.forks_after):
                k = b["fork"]
                pa, pc = paper.ANGLES_DEG[k], paper.CENTRES_MM[k]
                for key, label, pk, i in (("alpha_deg", "α °", pa, 0), ("gamma_deg", "γ °", pa, 1),
                                          ("da_mm", "Δa mm", pc, 0), ("db_mm", "Δb mm", pc, 1),
                                          ("dc_mm", "Δc mm", pc, 2)):
                    print(f"  fork {k} {label:6s} twin {abs(b['estimated'][key]):.4f} ({b['true'][key]:+.4f}) → "
                          f"{abs(a['estimated'][key]):.4f} ({a['true'][key]:+.4f})    paper "
                          f"{pk['before'][i]:.4f} → {pk['after'][i]:.4f}")
        print(f"{report.iterations} local iteration(s); {report.sim_time:.1f} s simulated in "
              f"{report.wall_time:.1f} s; report {out / 'report.json'}"
              + (f", recording {record}" if record else ""))
    return 0 if report.status == DOCKED else 3


def _cmd_inspect(args) -> int:
    from twin.jobs.inspect import run_inspect

    scenario = _load(args.scenario, "inspect")
    out, record = _outputs(args, "inspect")

    def progress(msg):
        if not args.json:
            print(f"  {msg}", file=sys.stderr, flush=True)

    r = run_inspect(scenario, seed=args.seed, out=out, record=record, spawn=args.spawn,
                    connect=args.connect, progress=progress).as_dict()
    if args.json:
        print(json.dumps({k: v for k, v in r.items() if k != "points"}, indent=2))
        return 0 if r["status"] == "inspected" else 3
    print(f"twin inspect {args.scenario} (seed {r['seed']}): {r['status']}"
          + (f" — {r['reason']}" if r["reason"] else ""))
    print(f"points: {r['points_measured']} measured of {r['points_planned']} planned, "
          f"{r['fault_count']} faults, {r.get('noise_points', 0)} noise points")
    if r["points_measured"]:
        print(f"SMR positioning: {r['positioning_accuracy_mm']:.4f} mm (the paper's |mean error|; paper "
              f"0.0555 mm), RMS 3-D {r['positioning_rms_mm']:.4f} mm")
        print(f"manufacturing error: estimated {r['min_error_mm']:+.3f} … {r['max_error_mm']:+.3f} mm, true "
              f"{r['min_true_error_mm']:+.3f} … {r['max_true_error_mm']:+.3f} mm; RMS(estimated − true) "
              f"{r['manufacturing_error_rms_diff_mm']:.4f} mm")
        print(f"{'band mm':>10s}{'estimated %':>13s}{'true %':>9s}{'paper %':>9s}")
        paper = (19.12, 43.63, 25.98, 7.35, 3.92)
        for b, e, t, p in zip(r["bands_mm"], r["bands_estimated_percent"], r["bands_true_percent"], paper):
            print(f"{b:>10s}{e:13.2f}{t:9.2f}{p:9.2f}")
        ppm = r["points_per_minute"]
        print(f"{ppm:.1f} points per minute of simulated time (paper 50–100)" if ppm else "")
    for t in r["tours"]:
        print(f"station {t['station']}: {t['points']} points, tour {t['length_mm']:.1f} mm ({t['method']})")
    print(f"{r['sim_time_s']:.1f} s simulated in {r['wall_time_s']:.1f} s; {out / 'report.json'}, "
          f"{out / 'points.csv'}" + (f", {record}" if record else ""))
    return 0 if r["status"] == "inspected" else 3


def _cmd_montecarlo(args) -> int:
    import os
    from pathlib import Path

    from tqdm import tqdm

    from twin.study import run_study

    out = Path(args.out) if args.out else Path("runs") / "montecarlo"
    bar = {"bar": None}

    def progress(done, failed, elapsed, total=None):
        if total is not None:
            if bar["bar"] is not None:
                bar["bar"].close()
            bar["bar"] = tqdm(total=total, unit="trial", file=sys.stderr, disable=args.json)
            return
        b = bar["bar"]
        b.update(1)
        b.set_postfix(failed=failed)

    summary = run_study(args.scenario, trials=args.trials, seed=args.seed, out=out,
                        workers=args.workers or os.cpu_count() or 1, backend=args.backend,
                        address=args.address, sweeps=args.sweep, resume=args.resume,
                        until_stable=args.until_stable, progress=progress)
    if bar["bar"] is not None:
        bar["bar"].close()
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    print(f"{args.scenario}: study seed {args.seed}, job {summary['job']}, results in {out}")
    for e in summary["points"]:
        sweep = ", ".join(f"{k} = {v:g}" for k, v in e["sweep"].items()) or "no sweep"
        print(f"  {sweep}: {e['succeeded']} of {e['trials']} trials succeeded"
              + (f", {e['share_within_paper'] * 100:.1f} % within the paper's 0.058 mm / 0.009°"
                 if "share_within_paper" in e else ""))
        for key, st in e.items():
            if isinstance(st, dict) and "p95" in st:
                lo, hi = st["p95_ci95"]
                print(f"    {key:36s} mean {st['mean']:.5f}  p50 {st['p50']:.5f}  p95 {st['p95']:.5f} "
                      f"[{lo:.5f}, {hi:.5f}]  p99 {st['p99']:.5f}")
        for reason in e["failures"][:3]:
            print(f"    failure: {reason}")
    return 0


def _run_arguments(p, job: str) -> None:
    """The arguments every recorded job run takes (`twin dock`, `twin inspect`)."""
    p.add_argument("scenario")
    p.add_argument("--seed", type=int)
    p.add_argument("--out", help=f"output directory (default runs/{job}-<time>)")
    p.add_argument("--record", help=f"recording file (default OUT/{job}.rrd)")
    p.add_argument("--no-record", action="store_true")
    p.add_argument("--spawn", action="store_true", help="stream to a new rerun viewer instead of a file")
    p.add_argument("--connect", metavar="ADDR", help="stream to a running viewer (rerun+http://…/proxy)")
    p.add_argument("--json", action="store_true")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="twin", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("hexapod-check", help="drive the loaded hexapod through random poses and "
                       "compare the true settled pose with the commanded one")
    p.add_argument("scenario")
    p.add_argument("--poses", type=int, default=20)
    p.add_argument("--geometry", choices=("true", "nominal"),
                   help="geometry the leg controller is given: true (calibrated) or nominal "
                        "(default: the scenario's hexapod.controller_geometry)")
    p.add_argument("--translation-mm", type=float, default=50.0)
    p.add_argument("--rotation-deg", type=float, default=2.0)
    p.add_argument("--seed", type=int)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_hexapod_check)

    p = sub.add_parser("snapshot", help="render the composed cell off-screen to a PNG")
    p.add_argument("scenario")
    p.add_argument("--camera", default="overview", help="'overview' or a model camera name")
    p.add_argument("-o", "--output", default="cell.png")
    p.add_argument("--width", type=int)
    p.add_argument("--height", type=int)
    p.add_argument("--seed", type=int)
    p.set_defaults(func=_cmd_snapshot)

    p = sub.add_parser("info", help="compose the cell and print its element counts")
    p.add_argument("scenario")
    p.add_argument("--seed", type=int)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_info)

    p = sub.add_parser("dock", help="the docking paper's closed-loop fork-lug docking, end to end "
                       "in physics: report.json and a rerun recording")
    _run_arguments(p, "dock")
    p.set_defaults(func=_cmd_dock)

    p = sub.add_parser("inspect", help="the gantry paper's AGV-and-gantry surface inspection, end "
                       "to end in physics: report.json, points.csv and a rerun recording")
    _run_arguments(p, "inspect")
    p.set_defaults(func=_cmd_inspect)

    p = sub.add_parser("montecarlo", help="accuracy study over many full runs of the scenario's job")
    p.add_argument("scenario")
    p.add_argument("--trials", type=int, required=True)
    p.add_argument("--workers", type=int, help="parallel workers (default: the core count)")
    p.add_argument("--backend", choices=("local", "ray"), default="local")
    p.add_argument("--address", help="Ray cluster to join (ray backend)")
    p.add_argument("--out", help="study directory (default runs/montecarlo)")
    p.add_argument("--resume", action="store_true", help="run only the trials missing from --out")
    p.add_argument("--sweep", action="append", metavar="KEY=V1,V2,…",
                   help="run the study at each value of a numeric scenario key (repeatable)")
    p.add_argument("--until-stable", type=float, metavar="TOL",
                   help="add trials in batches until the p95s are stable to TOL (relative, JCGM 101)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_montecarlo)

    p = sub.add_parser("measure", help="read every instrument of the docking cell once, truth "
                       "beside each reading; camera frames and readings.json into --out")
    p.add_argument("scenario")
    p.add_argument("--out", help="directory for readings.json and the camera frames (PNG)")
    p.add_argument("--seed", type=int)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_measure)

    p = sub.add_parser("fit", help="best-fit transform mapping FROM points onto TO points "
                       "(CSV name,x,y,z in mm), with residuals and gross errors")
    p.add_argument("from_csv", metavar="FROM.csv")
    p.add_argument("to_csv", metavar="TO.csv")
    p.add_argument("--model", choices=("rigid", "similarity"), default="rigid")
    p.add_argument("--sigma-mm", type=float,
                   help="known per-axis measurement noise for the gross-error test "
                        "(default: estimated from the points)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_fit)

    p = sub.add_parser("circle", help="centre and radius of the hole edge in an image (pixels)")
    p.add_argument("image")
    p.add_argument("--radius-px", type=float, help="expected radius (enables the paper's fit)")
    p.add_argument("--method", choices=("geometric", "paper"),
                   help="final fit: free-radius geometric, or the paper's radius-constrained "
                        "(default: paper with --radius-px, geometric without)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_circle)

    p = sub.add_parser("tour", help="shortest closed tour through points (CSV name,x,y,z in mm)")
    p.add_argument("points", metavar="POINTS.csv")
    p.add_argument("--method", choices=("ga-aco+ls", "ga-aco", "nn+ls", "nn"), default="ga-aco+ls")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_tour)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except TwinError as exc:
        print(f"twin: error: {exc}", file=sys.stderr)
        return 2
