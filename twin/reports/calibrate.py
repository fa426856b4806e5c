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


def print_calibration(r: dict) -> None:
    for name, src in r["learned"].items():
        f = src["factor"]
        print(f"{name}: factor {f['median']:.3f} (95 %: {f['lo95']:.3f}–{f['hi95']:.3f}) on its stated "
              + ", ".join(f"{k} = {v:g}" for k, v in src["stated"].items()) + f" ({src['dof']} degrees of freedom)")
    print(f"not learned: {', '.join(n['source'] for n in r['not_learned'])} (held at their datasheet values)")
