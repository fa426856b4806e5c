"""pod.png: the POD curve against the dent's size, its 95 % band, the hits and misses, a90 and
a90/95 marked."""

from __future__ import annotations

import numpy as np

from twin.studies.pod import analysis


def pod_plot(path, result: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    fig, ax = plt.subplots(figsize=(7.5, 4.5), dpi=110)
    a = np.array(result["hit_miss"]["radius_mm"], float)
    hit = np.array(result["hit_miss"]["found"], bool)
    if a.size:
        rng = np.random.default_rng(0)   # a jitter to see the marks apart, not data
        jitter = rng.uniform(-0.03, 0.03, a.size)
        ax.scatter(a[hit], 1.0 + jitter[hit], s=40, marker="|", linewidths=1.2, color="tab:green", label="found")
        ax.scatter(a[~hit], 0.0 + jitter[~hit], s=40, marker="|", linewidths=1.2, color="tab:red", label="missed")
        for b in result["binned"]:
            ax.errorbar(np.sqrt(b["lo_mm"] * b["hi_mm"]), b["pod"], yerr=[[b["pod"] - b["ci95"][0]], [b["ci95"][1] - b["pod"]]],
                        fmt="o", color="0.35", ms=4, capsize=2, label="found, by size bin (95 %)" if b is result["binned"][0] else None)
    p = result["pod"]
    if p.get("fitted"):
        sizes = np.geomspace(*p["sizes_mm"], 200)
        pod, lo, hi = analysis.curve(p, sizes)
        ax.plot(sizes, pod, color="tab:blue", label="POD (logit GLM in ln size)")
        ax.fill_between(sizes, lo, hi, color="tab:blue", alpha=0.15, label="its 95 % band")
        for key, style, name in (("a90_mm", "--", "a90"), ("a90_95_mm", ":", "a90/95")):
            if p.get(key) is not None and p[key] <= sizes[-1]:
                ax.axvline(p[key], color="k", ls=style, lw=1, label=f"{name} {p[key]:.0f} mm")
    ax.axhline(analysis.POD_LEVEL, color="0.6", lw=0.8, label=f"POD {analysis.POD_LEVEL:.0%}")
    ax.set_xscale("log")
    ticks = [v for v in (2, 5, 10, 20, 50, 100, 200, 500) if a.size and a.min() / 1.5 <= v <= a.max() * 1.5]
    ax.set_xticks(ticks, [f"{v:g}" for v in ticks])
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_ylim(-0.08, 1.08)
    ax.set_xlabel("dent footprint radius [mm]")
    ax.set_ylabel("probability of detection")
    d = result["dents"]
    ax.set_title(f"{d['depth_mm']:g} mm deep dents, plan {result['plan']['feature_lines']} × "
                 f"{result['plan']['points_per_line']} points", fontsize=10)
    ax.legend(fontsize=7, loc="center right")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
