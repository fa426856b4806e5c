"""The terminal summary of a `twin montecarlo` study."""

from __future__ import annotations


def _with_unit(key: str, value: float) -> str:
    return f"{value:g} mm" if key.endswith("_mm") else f"{value:g}°" if key.endswith("_deg") else f"{value:g}"


def print_study(summary: dict, scenario: str, seed: int, out, paper_limits: dict) -> None:
    """`paper_limits`: the job's figure per metric (`JobModule.PAPER_LIMITS`)."""
    within = " / ".join(_with_unit(k, v) for k, v in paper_limits.items())
    print(f"{scenario}: study seed {seed}, job {summary['job']}, results in {out}")
    for e in summary["points"]:
        sweep = ", ".join(f"{k} = {v:g}" for k, v in e["sweep"].items()) or "no sweep"
        print(f"  {sweep}: {e['succeeded']} of {e['trials']} trials succeeded"
              + (f", {e['share_within_paper'] * 100:.1f} % within the paper's {within}"
                 if "share_within_paper" in e else ""))
        for key, st in e.items():
            if isinstance(st, dict) and "p95" in st:
                ci = st["p95_ci95"]
                ci_text = f"[{ci[0]:.5f}, {ci[1]:.5f}]" if ci else "(too few trials for a 95 % interval)"
                print(f"    {key:36s} mean {st['mean']:.5f}  p50 {st['p50']:.5f}  p95 {st['p95']:.5f} "
                      f"{ci_text}  p99 {st['p99']:.5f}")
        u = e.get("uncertainty")
        if u:
            for stage, c in u["stages"].items():
                print(f"    predicted uncertainty ({stage} stage, {c['trials']} trials): the estimate's true error "
                      f"inside its predicted 95 % — ΔP {c['coverage_95_position'] * 100:.1f} %, |θ| "
                      f"{c['coverage_95_rotation'] * 100:.1f} %; mean NEES {c['nees_mean']:.2f} "
                      f"(expected {c['nees_expected']:g})")
            by = u.get("coverage_95_by_metric")
            if by:
                print("    per fork, the estimate inside its predicted 95 %: "
                      + ", ".join(f"{k} {v * 100:.0f} %" for k, v in by.items()))
        for reason in e["failures"][:3]:
            print(f"    failure: {reason}")
