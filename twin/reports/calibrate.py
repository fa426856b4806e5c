"""`twin calibrate`'s report: each source's stated magnitude against what its cell's logs say."""

from __future__ import annotations


def report_md(r: dict) -> str:
    lo, hi = r["prior"]["factor"]
    lines = [f"# Calibration of {r['scenario']}", "",
             f"From {len(r['logs'])} run log(s) of this scenario (fingerprint {r['scenario_sha256'][:12]}). Each "
             f"factor multiplies the source's stated magnitude; prior {r['prior']['kind']} over {lo:g}–{hi:g}.", "",
             "| source | stated | repeats (sets, degrees of freedom) | factor, median | 95 % interval |",
             "| --- | --- | ---: | ---: | --- |"]
    for name, src in r["learned"].items():
        stated = ", ".join(f"{k} = {v:g}" for k, v in src["stated"].items())
        f = src["factor"]
        lines.append(f"| {name} | {stated} | {src['sets']}, {src['dof']} | {f['median']:.3f} | "
                     f"{f['lo95']:.3f}–{f['hi95']:.3f} |")
    lines += ["", "Not learned (held at their datasheet values):", ""]
    lines += [f"- {n['source']}: {n['why']}" for n in r["not_learned"]]
    return "\n".join(lines) + "\n"


def plot(path, r: dict) -> None:
    """factors.png: each source's factor, prior against posterior — the prior's 0.3–3 as a grey
    band, the posterior's median and 95 % interval as a point with its bar; the datasheet at 1."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(r["learned"])
    lo, hi = r["prior"]["factor"]
    fig, ax = plt.subplots(figsize=(6.0, 0.6 * len(names) + 1.4))
    for y, name in enumerate(names):
        f = r["learned"][name]["factor"]
        ax.plot([lo, hi], [y, y], color="0.85", lw=10, solid_capstyle="butt", label="prior" if y == 0 else None)
        ax.errorbar([f["median"]], [y], xerr=[[f["median"] - f["lo95"]], [f["hi95"] - f["median"]]], fmt="o",
                    color="tab:blue", capsize=4, label="posterior: median, 95 %" if y == 0 else None)
    ax.axvline(1.0, color="k", lw=0.8, ls="--", label="the datasheet")
    ax.set_xscale("log")
    ax.set_xlim(lo * 0.9, hi * 1.1)
    ticks = [lo, 0.5, 1.0, 2.0, hi]
    ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
    ax.minorticks_off()
    ax.set_yticks(range(len(names)), names)
    ax.set_xlabel("factor on the stated magnitude (log scale)")
    ax.set_title(f"what {len(r['logs'])} run log(s) say of the cell's sources", fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def print_calibration(r: dict) -> None:
    for name, src in r["learned"].items():
        f = src["factor"]
        print(f"{name}: factor {f['median']:.3f} (95 %: {f['lo95']:.3f}–{f['hi95']:.3f}) on its stated "
              + ", ".join(f"{k} = {v:g}" for k, v in src["stated"].items()) + f" ({src['dof']} degrees of freedom)")
    print(f"not learned: {', '.join(n['source'] for n in r['not_learned'])} (held at their datasheet values)")
