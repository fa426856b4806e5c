"""The rerun viewer's default layout per job (rerun-sdk 0.41): each recording carries its own."""

from __future__ import annotations

import rerun.blueprint as rrb


#: The docking's measurement cameras (MuJoCo camera names), one 2-D panel each.
DOCK_CAMERAS = tuple(f"fixture/fork{k}_measure" for k in (1, 2, 3))


#: Where the docking's 3-D view looks from, relative to what it looks at [m]: from the front
#: left, above the part, ~6 m out — the hexapod, the part and the fixture fill the view
#: (the whole shop, transmitters' masts and all, would leave them a few per cent of it).
DOCK_EYE = (-3.5, -4.5, 2.0)
#: … at a point this far below the docked part's frame: between the part and the hexapod [m].
DOCK_LOOK_BELOW = 0.4


def time_panel(timeline: str = "sim_time") -> rrb.TimePanel:
    """The simulated clock, its cursor at the run's end: rerun adds its own `log_time` and
    `log_tick` to every row and may open on one of them, where every plot of a run says "No data
    available" until the user finds the timeline menu (issue 40)."""
    return rrb.TimePanel(timeline=timeline, state="collapsed", play_state="following")


def cell_view(docked_at=None, eye=DOCK_EYE) -> rrb.Spatial3DView:
    """The cell in 3-D; with `docked_at` (the docked part's origin, world [m]) the eye starts
    `eye` away from just below it."""
    if docked_at is None:
        return rrb.Spatial3DView(origin="/cell", name="cell")
    target = [float(docked_at[0]), float(docked_at[1]), float(docked_at[2]) - DOCK_LOOK_BELOW]
    controls = rrb.EyeControls3D(position=[t + e for t, e in zip(target, eye)], look_target=target, eye_up=[0, 0, 1])
    return rrb.Spatial3DView(origin="/cell", name="cell", eye_controls=controls)


#: The docking layout's shares: the 3-D view beside a column of rows (text, the fork cameras,
#: the stage errors, the forks' bars, legs and plungers); the browser test reads its panels by them.
DOCK_COLUMN_SHARES = (3, 2)
DOCK_ROW_SHARES = (1, 3, 2, 2, 2)


def dock(scene, docked_at=None, timeline: str = "sim_time") -> rrb.Blueprint:
    """What the docking achieved, in words (`reports/sign_off`), above the fork cameras; the
    cell in 3-D beside them; the errors per phase at their own scale (the approach in mm, the
    global and the local stage in µm with the predicted 95 %), the forks before and after, leg
    lengths and plungers."""
    return rrb.Blueprint(
        rrb.Horizontal(
            cell_view(docked_at),
            rrb.Vertical(
                rrb.TextLogView(origin="/sign_off", name="what the docking achieved"),
                rrb.Horizontal(*[rrb.Spatial2DView(origin="/" + scene.camera_path(c), name=f"fork {k}")
                                 for k, c in enumerate(DOCK_CAMERAS, start=1)]),
                rrb.Horizontal(
                    rrb.TimeSeriesView(origin="/errors/global", name="global stage errors (µm)"),
                    rrb.TimeSeriesView(origin="/errors/local", name="local stage errors (µm)"),
                ),
                rrb.Horizontal(
                    rrb.BarChartView(origin="/forks/before", name="forks before (µm, m°)"),
                    rrb.BarChartView(origin="/forks/after", name="forks after (µm, m°)"),
                ),
                rrb.Horizontal(
                    rrb.TimeSeriesView(origin="/legs/length", name="leg lengths (mm)"),
                    rrb.TimeSeriesView(origin="/plungers", name="plungers (mm)"),
                ),
                row_shares=list(DOCK_ROW_SHARES),
            ),
            column_shares=list(DOCK_COLUMN_SHARES),
        ),
        time_panel(timeline),
        collapse_panels=True,
    )


def inspect(scene) -> rrb.Blueprint:
    """The cell in 3-D (skin, AGV, gantry, tracker, measured points coloured by their
    manufacturing error) beside the deviation map, the error per point, the tracker's
    residuals and the AGV's track."""
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="/cell", name="cell"),
            rrb.Vertical(
                rrb.Spatial2DView(origin="/deviation_map", name="deviation map (measured | true)"),
                rrb.TimeSeriesView(origin="/errors/manufacturing", name="manufacturing error per point (mm)"),
                rrb.Horizontal(
                    rrb.TimeSeriesView(origin="/tracker", name="tracker residuals (µm)"),
                    rrb.Spatial2DView(origin="/agv_track", name="AGV track (plan view, m)"),
                ),
                row_shares=[3, 2, 2],
            ),
            column_shares=[3, 2],
        ),
        time_panel(),
        collapse_panels=True,
    )
