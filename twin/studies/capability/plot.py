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
    fig, axes = plt.subplots(1, len(ds), figsize=(4.2 * len(ds), 3.6), squeeze=False)
    for ax, d in zip(axes[0], ds):
        lim, rep = d["limit"], d["reproducibility"]
        t = np.array(d["oc"]["true"])
        y = np.linspace(0.0, max(2.0 * lim, float(t.max()) * 1.05), 400)
        for name, r in d["risks"].items():
            if r["acceptance_limit"] is not None and not r.get("no_reading_passes"):
                ax.plot(y, accept_probability(y, r["acceptance_limit"], rep["bias"], rep["sigma_grr"]), lw=1.2,
                        label=name.split(" (")[0])
        acc = np.array(d["oc"]["accepted"], float)
        ax.plot(t, acc + np.linspace(-0.02, 0.02, t.size), "k.", ms=3, alpha=0.5, label="the cell's decisions")
        ax.axvline(lim, color="r", ls="--", lw=1, label=f"limit {lim:.3f} mm")
        ax.set(title=d["name"], xlabel="true value [mm]", ylabel="P(accepted)", ylim=(-0.05, 1.05))
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7, loc="best")
    fig.suptitle(f"operating characteristics ({result['scenario']}, seed {result['seed']})", fontsize=9)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
