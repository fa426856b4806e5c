"""What would prove the pins in (issue 44): `twin capability --choose joint_probe` on the default
cell — every catalogue entry of that kind (none, then the bore probe on arbors of 5, 2, 1 and
0.5 µm centring, an assumption swept) proven by its own type-1 (25 runs) and reproducibility
(100 cells) studies on common seeds — and a table of each entry's joint decisions.

    python benchmarks/capability.py [--runs 25] [--trials 100] [--workers 2] [--out DIR]

A study already in DIR/ENTRY is only analysed again (`--resume`).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "fork_lug_docking.toml"


def main() -> None:
    from twin.reports.capability import choice_text
    from twin.studies.capability.choose import choose

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=25)
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=Path("runs") / "capability_choice")
    a = ap.parse_args()
    resume = (a.out / "choice.json").exists() or any(a.out.glob("*/study.json"))
    r = choose(str(SCENARIO), "joint_probe", out=a.out, runs=a.runs, trials=a.trials, seed=0, workers=a.workers,
               resume=resume)
    print(choice_text(r))
    print("\n| entry | joint | decision by | TUR stated | TUR measured | ISO false accept | of those accepted | ISO false reject |")
    print("|---|---|---|---|---|---|---|---|")
    for e in r["entries"]:
        for k, j in e["joints"].items():
            iso, acc = j["risks_iso"], j["risks_iso"].get("out_of_accepted")
            print(f"| {e['name']} | {k} | {j['decision']} | {j['tur_stated']:.2f} | {j['tur_actual']:.2f} | "
                  f"{iso['false_accept'] * 100:.1f} % | {'–' if acc is None else f'{acc * 100:.1f} %'} | "
                  f"{iso['false_reject'] * 100:.1f} % |")


if __name__ == "__main__":
    main()
