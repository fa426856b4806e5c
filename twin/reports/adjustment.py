"""What the joint adjustment says of the datasheets (issue 27), in a few lines for the terminal
and report.md: the global test of the model as stated and, with variance components, each
group's factor with its interval, the inseparable groups named as such."""

from __future__ import annotations


def lines(r: dict) -> list[str]:
    a = r.get("adjustment")
    if not a:
        return []
    g = a["global_test"]
    verdict = "the readings fit the stated σ" if g["passed"] else "the readings do not fit the stated σ"
    out = [f"{a['estimator']} adjustment, global test: χ²/dof {g['chi2_per_dof']:.2f} over {g['dof']} redundancies, "
           f"p = {g['p_value']:.2g} — {verdict}"]
    comps = a.get("variance_components")
    if comps:
        sep = [c for c in comps if c["separable"]]
        for c in sorted(sep, key=lambda c: -c["variance_factor"]):
            lo, hi = c["interval_95"]
            word = "worse than stated" if c["worse_than_stated"] else (
                "better than stated (not applied)" if hi < 1.0 else "as stated")
            out.append(f"  {c['group']}: variance ×{c['variance_factor']:.2f} [{lo:.2f}, {hi:.2f}] (σ ×"
                       f"{c['variance_factor'] ** 0.5:.2f}, {c['dof']:.0f} dof) — {word}")
        held = [c["group"] for c in comps if not c["separable"]]
        if held:
            out.append(f"  inseparable (too few redundancies to tell, held at the datasheet): {'; '.join(held)}")
    return out
