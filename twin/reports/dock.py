"""The terminal summary of a `twin dock` report, beside the paper's Tables 2 and 3."""

from __future__ import annotations

from twin.kernel import paper
from twin.reports import adjustment, sign_off


def print_dock(r: dict, scenario: str, out, record) -> None:
    print(f"twin dock {scenario} (seed {r['seed']}): {sign_off.verdict(r)}")
    if r["reason"] and r["status"] == "docked":
        print(f"  {r['reason']}")
    for note in r.get("notes", []):
        print(f"  note: {note}")
    for line in sign_off.lines(r):
        print(f"  {line}")
    print("the paper's figures (its eq. 22 ΔP and Δθ), per stage:")
    # Δθ is the paper's eq. 22; |θ| the rigid rotation it stands for (1.6–2.2× larger)
    # beside each estimate, what its error is predicted to be: the 95 % of ΔP and of |θ|
    print(f"{'stage':14s}{'true ΔP mm':>12s}{'true Δθ °':>12s}{'true |θ| °':>12s}{'est. ΔP mm':>12s}"
          f"{'est. Δθ °':>12s}{'±95% ΔP mm':>12s}{'±95% |θ| °':>12s}")
    for st in r["stages"]:
        e, t, p = st["estimated"], st["true"], st.get("predicted")
        print(f"{st['name']:14s}{t['position_error_mm']:12.4f}{t['angle_error_deg']:12.5f}"
              f"{t.get('rotation_deg', float('nan')):12.5f}"
              + (f"{e['position_error_mm']:12.4f}{e['angle_error_deg']:12.5f}" if e else "")
              + (f"{p['position_error_95_mm']:12.4f}{p['rotation_95_deg']:12.5f}" if e and p else ""))
    shown = [st for st in r["stages"] if st.get("predicted")]
    if shown:
        print("each estimate's own error (truth) against its predicted uncertainty (1σ / 95 %):")
        for st in shown:
            p, e = st["predicted"], st["estimate_error"]
            print(f"  {st['name']:12s} ΔP {e['position_error_mm']:.4f} mm (predicted {p['position_error_1sigma_mm']:.4f}"
                  f" / {p['position_error_95_mm']:.4f}), |θ| {e['rotation_deg']:.5f}° ({p['rotation_1sigma_deg']:.5f}"
                  f" / {p['rotation_95_deg']:.5f}), NEES {e['nees']:.1f}")
    for line in as_the_paper_measured(r):
        print(line)
    if r["forks_before"] and r["forks_after"]:
        print("per fork, |estimated| (true) against the paper's Tables 2 and 3, before → after (± its "
              "predicted 1σ):")
        for b, a in zip(r["forks_before"], r["forks_after"]):
            k = b["fork"]
            pa, pc = paper.ANGLES_DEG[k], paper.CENTRES_MM[k]
            for key, label, pk, i in (("alpha_deg", "α °", pa, 0), ("gamma_deg", "γ °", pa, 1),
                                      ("da_mm", "Δa mm", pc, 0), ("db_mm", "Δb mm", pc, 1),
                                      ("dc_mm", "Δc mm", pc, 2)):
                sd = a["estimated"].get("predicted_1sigma", {}).get(key)
                print(f"  fork {k} {label:6s} twin {abs(b['estimated'][key]):.4f} ({b['true'][key]:+.4f}) → "
                      f"{abs(a['estimated'][key]):.4f}" + (f" ±{sd:.4f}" if sd is not None else "")
                      + f" ({a['true'][key]:+.4f})    paper {pk['before'][i]:.4f} → {pk['after'][i]:.4f}")
    w = r.get("watch")
    if w:
        fmt = lambda v: "—" if v is None else f"{v:.3f}"  # noqa: E731
        print(f"collision watch (estimated pose): closest {fmt(w['closest_estimated_clearance_mm'])} mm; "
              f"truth: closest {fmt(w['closest_true_clearance_mm'])} mm, at the end "
              f"{fmt(w['true_clearance_at_end_mm'])} mm, {contact(w)}")
    for line in adjustment.lines(r):
        print(line)
    for key, what in (("igps_gross_errors", "iGPS gross errors (left out of the registration)"),
                      ("blunders", "blunders named by the joint estimate (left out)")):
        if r.get(key):
            print(f"{what}: {', '.join(r[key])}")
    print(f"{r['iterations']} local iteration(s); {r['sim_time_s']:.1f} s simulated in "
          f"{r['wall_time_s']:.1f} s; report {out / 'report.json'}" + (f", recording {record}" if record else ""))


def contact(w: dict) -> str:
    """The deepest true contact the watch saw, in mm as every length of the report: "no
    contact" where there was none (not "0.0 µm")."""
    d = w["deepest_true_contact_um"] * 1e-3
    return "no true contact" if d <= 0 else f"deepest true contact {d:.4f} mm"


def paper_rows(r: dict) -> list[tuple]:
    """The paper's own evaluation of a run, per stage: (label, as the paper measured it, the
    truth, the paper's (ΔP, Δθ), its Fig. 10 range). After the global stage the iGPS
    re-measurement through eq. 20–22 is the stage's estimate; after the local stage it is the
    re-measurement the run makes when it ends (the stage's own estimate is the loop's residual)."""
    st = {s["name"]: s for s in r["stages"]}
    out = []
    if (st.get("global") or {}).get("estimated"):
        out.append(("after the global stage", st["global"]["estimated"], st["global"]["true"], paper.GLOBAL,
                    paper.DEVIATION_RANGE_MM["global"]))
    last = r["stages"][-1] if r["stages"] else {}
    points = last.get("remeasured_points") or {}
    if "position_error_mm" in points:   # every point read: as the paper measures
        out.append(("after the local stage, each point measured", points, last["true"], paper.LOCAL,
                    paper.DEVIATION_RANGE_MM["local"]))
    if last.get("remeasured"):
        out.append(("after the local stage, P_A's fit extrapolated (not the paper's)", last["remeasured"], last["true"],
                    paper.LOCAL, paper.DEVIATION_RANGE_MM["local"]))
    return out


def as_the_paper_measured(r: dict) -> list[str]:
    """`paper_rows` for the terminal, with a perfect hole-on-hole fit's figures beside the last."""
    hole = ((r.get("floor") or {}).get("hole_on_hole") or {}).get("quality")
    out = ["as the paper measured (the iGPS again, eq. 20–22 and Fig. 10's range) | the truth | the paper"
           + (" | a perfect hole-on-hole fit:" if hole else ":")]
    rows = paper_rows(r)
    width = max((len(row[0]) for row in rows), default=0)
    for label, m, t, (dp, dth), rng in rows:
        fl = (f" | {hole['position_error_mm']:.3f} mm, {hole['angle_error_deg']:.4f}°, ±{hole['deviation_range_mm']:.3f}"
              if hole and label.startswith("after the local stage") else "")
        out.append(f"  {label:{width}s} ΔP {m['position_error_mm']:.3f} mm, Δθ {m['angle_error_deg']:.4f}°, "
                   f"±{m['deviation_range_mm']:.3f} mm | {t['position_error_mm']:.3f} mm, {t['angle_error_deg']:.4f}°, "
                   f"±{t['deviation_range_mm']:.3f} | {dp} mm, {dth}°, ±{rng}{fl}")
    return out
