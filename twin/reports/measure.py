"""The terminal summary of `twin measure`: every reading beside its truth."""

from __future__ import annotations

import numpy as np


def print_measure(r: dict, scenario: str, out) -> None:
    print(f"{scenario}: one reading of every instrument (seed {r['seed']})")
    print(f"{'instrument':16s}{'target':10s}{'measured':>30s}{'true':>30s}  fault")
    for x in r["readings"]:
        q = x["quantities"]
        scale = [1e3 if n.endswith("_m") else np.degrees(1) for n in q]
        unit = "mm" if q[0].endswith("_m") else "deg"
        meas = "  ".join("—" if v is None or not np.isfinite(v) else f"{v * k:.5f}" for v, k in zip(x["measured"], scale))
        true = "  ".join(f"{v * k:.5f}" for v, k in zip(x["true"], scale))
        print(f"{x['instrument']:16s}{x['target']:10s}{meas:>27s} {unit:2s}{true:>27s} {unit:2s}  {x['fault'] or ''}")
    print("iGPS receivers (calibrated transmitter poses):")
    for e in r["receivers"]:
        err = f"error {e['error_mm']:.4f} mm" if "error_mm" in e else "unmeasured (< 2 rays)"
        print(f"  {e['name']}: {e['transmitters']} transmitters, {err}")
    if out:
        print(f"wrote {out}/readings.json and {len(r['frames'])} camera frames")
