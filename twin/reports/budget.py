"""The terminal table of `twin budget` (twin.budget): per metric, the sources ranked by share."""

from __future__ import annotations


def budget_table(result: dict) -> str:
    oat = result["method"] == "oat"
    size = (f"{result['trials']} trials per setting, {len(result['settings'])} settings" if oat else
            f"{result['trials']} base samples × {len(result['streams']) + 2} runs")
    lines = [f"twin budget {result['scenario']} — {result['method']}, seed {result['seed']}, {size}"
             + (f", {result['dropped_trials']} dropped (a failed run)" if result["dropped_trials"] else "")]
    for m, b in result["metrics"].items():
        if not b:
            lines.append(f"{m}: too few complete trials")
            continue
        head = (f"{m}: RMS all on {b['rms_all']:.4g}, all off {b['rms_none']:.4g}; p95 all on {b['p95_all']:.4g}"
                if oat else f"{m}: mean {b['mean']:.4g}, std {b['std']:.4g}")
        lines += ["", head,
                  f"  {'source':<18} {'share %':>8} {'95 % interval':>17} {'total %':>8} {'95 % interval':>17}"
                  + (f" {'p95 alone':>10}" if oat else "")]
        for r in b["sources"]:
            lines.append(f"  {r['source']:<18} {r['share'] * 100:8.1f} "
                         f"[{r['share_ci'][0] * 100:6.1f}, {r['share_ci'][1] * 100:6.1f}] "
                         f"{r['total_share'] * 100:8.1f} [{r['total_share_ci'][0] * 100:6.1f}, "
                         f"{r['total_share_ci'][1] * 100:6.1f}]" + (f" {r['p95_only']:10.4g}" if oat else ""))
    return "\n".join(lines)
