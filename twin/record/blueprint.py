"""The rerun viewer's default layout for twin recordings (rerun-sdk 0.41)."""

from __future__ import annotations

import rerun.blueprint as rrb


def blueprint() -> rrb.Blueprint:
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="/cell", name="cell"),
            rrb.Vertical(
                rrb.Horizontal(*[rrb.Spatial2DView(origin=f"/cameras/fork{k}", name=f"fork {k}")
                                 for k in (1, 2, 3)]),
                rrb.TimeSeriesView(origin="/errors", name="docking errors"),
                rrb.TimeSeriesView(origin="/legs/length", name="leg lengths"),
                rrb.TimeSeriesView(origin="/plungers", name="plungers"),
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )
