"""The terminal summary of a `twin inspect` report, beside the paper's Tables 1 and 2."""

from __future__ import annotations

from twin.kernel import paper


def print_inspect(r: dict, scenario: str, out, record) -> None:
    print(f"twin inspect {scenario} (seed {r['seed']}): {r['status']}" + (f" — {r['reason']}" if r["reason"] else ""))
    print(f"points: {r['points_measured']} measured of {r['points_planned']} planned, "
          f"{r['fault_count']} faults, {r.get('noise_points', 0)} noise points")
    if "registration_rms_mm" in r:
        print(f"registration from {r['tooling_points_measured']} tooling points: fit RMS "
              f"{r['registration_rms_mm']:.4f} mm, scale {r['registration_scale_ppm']:+.1f} ppm; true error "
              f"{r['registration_true_error_mm']:.4f} mm / {r['registration_true_error_deg']:.5f}°"
              + "".join(f"; {f}" for f in r["tooling_faults"]))
    if r["points_measured"]:
        n = len(paper.TABLE1_POSITIONING_MM)
        print(f"SMR positioning: {r['positioning_accuracy_mm']:.4f} mm (the paper's |mean error|, over "
              f"{r['points_measured']} points; paper {paper.POSITIONING_MM} mm over its {n}), RMS 3-D "
              f"{r['positioning_rms_mm']:.4f} mm (paper's {n}: {paper.POSITIONING_RMS_MM:.4f} mm); against the true SMR "
              f"{r['positioning_true_accuracy_mm']:.4f} mm, RMS {r['positioning_true_rms_mm']:.4f} mm")
        print(f"manufacturing error: estimated {r['min_error_mm']:+.3f} … {r['max_error_mm']:+.3f} mm, true "
              f"{r['min_true_error_mm']:+.3f} … {r['max_true_error_mm']:+.3f} mm; RMS(estimated − true) "
              f"{r['manufacturing_error_rms_diff_mm']:.4f} mm")
        print(f"{'band mm':>10s}{'estimated %':>13s}{'true %':>9s}{'paper %':>9s}")
        for b, e, t, p in zip(r["bands_mm"], r["bands_estimated_percent"], r["bands_true_percent"],
                              paper.BAND_SHARES_PERCENT):
            print(f"{b:>10s}{e:13.2f}{t:9.2f}{p:9.2f}")
        ppm = r["points_per_minute"]
        lo, hi = paper.POINTS_PER_MINUTE
        print(f"{ppm:.1f} points per minute of simulated time (paper {lo}–{hi})" if ppm else "")
    if r.get("detection"):
        print(defects_line(r["detection"]))
    for t in r["tours"]:
        print(f"station {t['station']}: {t['points']} points, tour {t['length_mm']:.1f} mm ({t['method']})")
    print(f"{r['sim_time_s']:.1f} s simulated in {r['wall_time_s']:.1f} s; {out / 'report.json'}, "
          f"{out / 'points.csv'}" + (f", {record}" if record else ""))


def defects_line(d: dict) -> str:
    """What the cell called (its own), then what the truth says of it."""
    if d["threshold"] is None:
        return f"local defects: not judged ({d['not_judged']})"
    calls = "; ".join(f"{c['kind']} at {c['x_mm']:.0f}, {c['y_mm']:.0f} mm ({', '.join(c['points'])})" for c in d["calls"])
    return (f"local defects: {len(d['calls'])} called (|z| > {d['threshold']:.2f}, stated false-call rate "
            f"{d['false_call_rate'] * 100:.0f} % a part){': ' + calls if calls else ''}; truth: {d['found']} of "
            f"{len(d['defects'])} defects found, {d['false_calls']} false calls")
