"""The tools' commands (`twin fit`, `twin circle`, `twin tour`): a file in, a solver's answer
out, as text or JSON; a refusal is a `TwinError` (one line, exit 2)."""

from __future__ import annotations

import json
import sys
import time

import numpy as np

from twin.kernel.errors import TwinError


def fit(args) -> int:
    from twin.kernel.errors import SolverError
    from twin.kernel.pointsio import match, read_points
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
           "consistent_with_sigma": result.consistent, "chi2_per_dof": result.chi2_per_dof,
           "second_motion": None if result.second_motion is None else [names[i] for i in result.second_motion]}
    out["slips"] = _slips(pa, pb, names, result)
    if args.model == "rigid":
        for k in ("all_points", "without_gross_errors"):
            if out[k]:
                out[k].pop("scale_ppm")
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print_fit(out, args.from_csv, args.to_csv)
    if result.second_motion is not None:
        other = [names[i] for i in result.second_motion]
        print(f"twin: error: fit: the points split into two sets that each fit one {args.model} transform "
              f"({', '.join(n for n in names if n not in other)} | {', '.join(other)}): the point sets are "
              "mutually inconsistent", file=sys.stderr)
        return 2
    if result.consistent is False:
        rms = float(np.sqrt(np.mean(result.fit.norms[np.setdiff1d(np.arange(len(names)), result.gross_errors)] ** 2)))
        print(f"twin: error: fit: the {len(names) - len(gross)} points kept do not fit one {args.model} transform within "
              f"--sigma-mm {args.sigma_mm:g}: residual RMS {rms * 1e3:.4g} mm = {rms / sigma:.1f}σ "
              f"(χ²/dof {result.chi2_per_dof:.1f}); the point sets are mutually inconsistent", file=sys.stderr)
        return 2   # refused, as issue 14 asks: the fit above is printed with its verdict, not used
    return 0


def _slips(pa, pb, names, result) -> list[dict]:
    """For each gross error, the sign or digit slips under which it agrees (solvers/slips)."""
    from twin.solvers.slips import decimals, find_slips

    d_from, d_to = decimals(pa * 1e3), decimals(pb * 1e3)
    out = []
    for i in result.gross_errors:
        found = find_slips(pa, pb, int(i), result.fit, result.threshold, d_from, d_to)
        out.append({"name": names[i], "residual_mm": float(result.fit.norms[i] * 1e3),
                    "agrees_if": [{"side": s.side, "axis": s.axis, "printed_mm": s.printed_mm, "reads_mm": s.reads_mm,
                                   "kind": s.kind, "residual_mm": s.residual * 1e3} for s in found[:3]]})
    return out


def circle(args) -> int:
    import cv2

    from twin.kernel.errors import DataError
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


def tour(args) -> int:
    from twin.kernel.pointsio import read_points
    from twin.reports.tools import print_tour
    from twin.solvers import tour as tours

    names, pts = read_points(args.points)
    t0 = time.perf_counter()
    result = tours.solve(tours.distance_matrix(pts), args.method, np.random.default_rng(args.seed))
    out = {"points": args.points, "method": result.method, "seed": args.seed,
           "length_mm": result.length * 1e3, "order": [names[i] for i in result.order],
           "wall_time_s": time.perf_counter() - t0}
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print_tour(out)
    return 0
