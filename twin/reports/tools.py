"""Results of the solver tools (`twin fit`, `twin circle`, `twin tour`) as dicts and text."""

from __future__ import annotations

import numpy as np

from twin.kernel.transforms import make_T, pose_vector_from_T


def fit_summary(fit, names) -> dict:
    angles = np.degrees(pose_vector_from_T(make_T(fit.R))[3:])
    out = {"rotation": fit.R.tolist(), "translation_mm": (fit.t * 1e3).tolist(),
           "angles_xyz_deg": angles.tolist(), "points_used": int(fit.used.sum()),
           "rms_mm": fit.rms * 1e3}
    out["scale_ppm"] = (fit.scale - 1.0) * 1e6
    out["residuals"] = [{"name": n, "residual_mm": (r * 1e3).tolist(), "norm_mm": float(d * 1e3),
                         "used": bool(u)}
                        for n, r, d, u in zip(names, fit.residuals, fit.norms, fit.used)]
    return out


def print_fit_part(title, s, model) -> None:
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
        print(f"  {r['name']:12s}" + "".join(f"{v:10.4f}" for v in r["residual_mm"]) + f"{r['norm_mm']:10.4f}{flag}")


def print_fit(out: dict, from_csv: str, to_csv: str) -> None:
    model = out["model"]
    print(f"best fit {from_csv} → {to_csv} ({model}), {len(out['matched_points'])} matched points"
          + (f"; unmatched: {', '.join(out['unmatched'])}" if out["unmatched"] else ""))
    print_fit_part("all points", out["all_points"], model)
    print(f"gross-error test: σ = {out['noise_sigma_mm']:.4f} mm per axis, threshold "
          f"{out['gross_error_threshold_mm']:.4f} mm")
    if out["gross_errors"]:
        kept = len(out["matched_points"]) - len(out["gross_errors"])
        print(f"gross errors: {', '.join(out['gross_errors'])} (the largest set that agrees with one motion: "
              f"{kept} of {len(out['matched_points'])} points)")
        for g in out.get("slips", []):
            if not g["agrees_if"]:
                print(f"  {g['name']}: {g['residual_mm']:.4f} mm off; no lost sign or single-digit slip explains it")
            for s in g["agrees_if"][:1]:
                what = "a lost or added minus sign" if s["kind"] == "sign" else "one digit misread"
                print(f"  {g['name']}: {g['residual_mm']:.4f} mm off; agrees ({s['residual_mm']:.4f} mm) if its "
                      f"{s['axis']} in {from_csv if s['side'] == 'from' else to_csv} reads {s['reads_mm']:g} for the printed {s['printed_mm']:g} "
                      f"({what})")
        print_fit_part("without gross errors", out["without_gross_errors"], model)
    else:
        print("gross errors: none")


def print_circle(out: dict) -> None:
    print(f"{out['image']}: centre (u, v) = ({out['centre_u_px']:.4f}, {out['centre_v_px']:.4f}) px, "
          f"radius {out['radius_px']:.4f} px ({out['method']}); {out['inliers']} edge points, "
          f"RMS {out['rms_px']:.4f} px, rim covered {out['coverage_deg']:.0f}°")


def print_tour(out: dict) -> None:
    print(f"{out['points']}: closed tour through {len(out['order'])} points, {out['length_mm']:.3f} mm "
          f"({out['method']}, seed {out['seed']}, {out['wall_time_s']:.2f} s)")
    print(" → ".join(out["order"]) + f" → {out['order'][0]}")
