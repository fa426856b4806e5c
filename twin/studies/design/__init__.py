"""`twin design`: lay out a docking cell by its predicted accuracy (`jobs.dock.predict`), with a
maintained optimiser, and prove the gain by Monte Carlo with common seeds (issue 25).

- `variables`: the named scenario keys and their bounds (`--vary KEY=LO:HI`, `KEY=A,B,…`);
- `search`: scipy's differential evolution over them, and random feasible layouts beside it;
- `overlay`: the design as a `base =` scenario holding only the changed keys;
- `validate`: two studies (or more) on the same trial seeds, the predicted against the simulated gain;
- `document`: design.json, report.md, the convergence plot and the layouts' snapshots.
"""
