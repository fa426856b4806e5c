"""The `twin` command line: parse arguments, call the Python API, print. Nothing else.

Every user error (`TwinError`) is one line on stderr and exit status 2; a bug keeps its
traceback.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from twin.errors import TwinError


def _cmd_hexapod_check(args) -> int:
    from twin.jobs.hexapod_check import run_hexapod_check
    from twin.scenario import load_scenario

    scenario = load_scenario(args.scenario)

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
    from twin.scenario import load_scenario

    import cv2

    cell = build_cell(load_scenario(args.scenario), seed=args.seed)
    image = render.render(cell.model, cell.data, args.camera, width=args.width, height=args.height)
    if not cv2.imwrite(args.output, cv2.cvtColor(image, cv2.COLOR_RGB2BGR)):
        raise TwinError(f"cannot write image to {args.output}")
    print(f"{args.output}: {image.shape[1]}×{image.shape[0]} from camera '{args.camera}'")
    return 0


def _cmd_info(args) -> int:
    from twin.cell import build_cell
    from twin.cell.counts import model_counts
    from twin.scenario import load_scenario

    cell = build_cell(load_scenario(args.scenario), seed=args.seed)
    counts = model_counts(cell.model)
    if args.json:
        print(json.dumps({"scenario": args.scenario, "seed": cell.seed, "counts": counts}, indent=2))
    else:
        print(f"{args.scenario} (seed {cell.seed}): " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    return 0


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
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except TwinError as exc:
        print(f"twin: error: {exc}", file=sys.stderr)
        return 2
