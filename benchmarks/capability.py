"""What would prove the pins in (issue 44): the default cell's measurement capability beside the
same cell with a bore probe, at each mandrel centring its catalogue entry might have (assumed:
0.5, 1, 2, 5 µm 1σ per axis), all on common seeds (the probe draws from a stream of its own, so
the docking itself is the same run in every study).

    python benchmarks/capability.py [--runs 25] [--trials 100] [--workers 2] [--out DIR]

Each study is `twin capability` (its DIR keeps report.md, oc.png; `--resume`: a study already
there is only analysed again). Prints, per decision and study: the stated and measured TUR, the
type-1 repeatability and bias, σ_GRR, and the ISO 14253-1 rule's false accept (of all parts and
of those accepted) and false reject.
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "fork_lug_docking.toml"
CENTRING_UM = (0.5, 1.0, 2.0, 5.0)


def main() -> None:
    from twin.studies.capability.run import run_capability

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=25)
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=Path("runs") / "capability_bench")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    studies = {"default cell": SCENARIO}
    tmp = Path(tempfile.mkdtemp())
    for c in CENTRING_UM:
        sc = tmp / f"probe_c{c}.toml"
        sc.write_text(f'base = "{SCENARIO}"\n\n[bore_probe]\nenabled = true\ncentring_um = {c}\n')
        studies[f"bore probe, centring {c} µm"] = sc
    print("| study | decision | TUR stated | TUR measured | repeatability | bias | σ_GRR | ISO FA | FA of accepted | ISO FR |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for i, (label, sc) in enumerate(studies.items()):
        out = a.out / f"study{i}"
        r = run_capability(str(sc), runs=a.runs, trials=a.trials, seed=0, out=out, workers=a.workers,
                           resume=(out / "study.json").exists())
        for d in r["decisions"]:
            if "reason" in d or (i > 0 and "probe" not in d["name"]):
                continue
            iso = next(v for k, v in d["risks"].items() if k.startswith("ISO"))
            fa_acc = iso.get("out_of_accepted")
            print(f"| {label} | {d['name']} | {d['tur_stated']:.2f} | {d['tur_actual']:.2f} | "
                  f"{d['type1']['repeatability'] * 1e3:.1f} µm | {d['type1']['bias'] * 1e3:.1f} µm | "
                  f"{d['reproducibility']['sigma_grr'] * 1e3:.1f} µm | {iso['false_accept'] * 100:.1f} % | "
                  f"{'–' if fa_acc is None else f'{fa_acc * 100:.1f} %'} | {iso['false_reject'] * 100:.1f} % |")


if __name__ == "__main__":
    main()
