"""DIR/oc.png: each decision's operating characteristic, the probability that the cell accepts
a figure against its true value, under each guard band (the measurement model of `risk`), the
cell's own decisions over the reproducibility study's cells as points, the limit marked."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from twin.studies.capability.risk import accept_probability


def oc_plot(png: Path, result: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ds = [d for d in result["decisions"] if "risks" in d]
    if not ds:
        return
    cols = min(4, len(ds))
    rows = -(-len(ds) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.4 * rows), squeeze=False)
    for ax in axes.flat[len(ds):]:
        ax.set_visible(False)
    for ax, d in zip(axes.flat, ds):
        lim, rep = d["limit"], d["reproducibility"]
        t = np.array(d["oc"]["true"])
        # the limit's neighbourhood, where the guard bands differ; cells beyond it are out and rejected
        top = max(4.0 * lim, 3.0 * rep["actual_u95"] + lim)
        y = np.linspace(0.0, top, 400)
        for k, (name, r) in enumerate(d["risks"].items()):   # one colour a guard band, in every view
            if r["acceptance_limit"] is not None and not r.get("no_reading_passes"):
                ax.plot(y, accept_probability(y, r["acceptance_limit"], rep["bias"], rep["sigma_grr"]), lw=1.2,
                        color=f"C{k}", label=name.split(" (")[0])
        acc = np.array(d["oc"]["accepted"], float)
        ax.plot(t, acc + np.linspace(-0.02, 0.02, t.size), "k.", ms=3, alpha=0.5, label="the cell's decisions")
        ax.axvline(lim, color="r", ls="--", lw=1, label="the limit")
        ax.set(title=d["name"], xlabel="true value [mm]", ylabel="P(accepted)", ylim=(-0.05, 1.05), xlim=(0.0, top))
        ax.grid(alpha=0.3)
    labels = {}   # every guard band any view draws, once
    for ax in axes.flat[:len(ds)]:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            labels.setdefault(lab, h)
    fig.legend(labels.values(), labels.keys(), loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.suptitle(f"operating characteristics ({result['scenario']}, seed {result['seed']})", fontsize=9)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    fig.savefig(png, dpi=110)
    plt.close(fig)
