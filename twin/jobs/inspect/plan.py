"""Planning an inspection from the CAD (gantry paper eq. 1–4): points on chordwise feature
lines offset by the SMR radius along the normal, stations along x from the gantry's X
stroke, and per station a closed tour (the paper's GA–ACO, improved by local search by
default). Design data only: the nominal surface, the product's design pose, the gantry's
strokes."""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.solvers import gantry_plan, tour
from twin.kernel.transforms import transform_points

#: Reach kept free at each end of the X stroke for the AGV's stopping error [m].
STATION_MARGIN = 0.025


@dataclasses.dataclass
class PointResult:
    name: str
    station: int
    target: np.ndarray            # Q: offset target (world) [m]
    nominal: np.ndarray           # the CAD point (world)
    normal: np.ndarray            # CAD normal (world)
    measured: np.ndarray | None = None    # P: SMR centre at contact (tracker)
    standoff_error: np.ndarray | None = None  # S − P_S after the closed loop
    standoff_true_error: np.ndarray | None = None  # S − the true SMR centre there (truth)
    true_centre: np.ndarray | None = None     # truth, for the report
    fault: str | None = None
    tries: int = 0
    time: float = 0.0


@dataclasses.dataclass(frozen=True)
class Plan:
    points: list[PointResult]          # in measuring order
    order: list[tuple[int, np.ndarray]]  # (station, point indices in tour order)
    targets: np.ndarray                # (n, 3) offset targets, planning order
    tours: list[dict]
    station_x: dict[int, float]        # where each station's AGV stop is (world x)
    y_line: float                      # the AGV's line (world y)


def plan_inspection(cad, T_world_product: np.ndarray, axis_range: np.ndarray, plan, smr_radius: float,
                    rng: np.random.Generator) -> Plan:
    """`cad`: the nominal surface (product frame); `plan`: the scenario's `[plan]` table;
    `rng`: the tour's stream."""
    pts_p, normals_p, names = gantry_plan.feature_line_points(cad, plan.feature_lines, plan.points_per_line,
                                                              plan.edge_margin)
    T_wp = T_world_product
    targets = gantry_plan.smr_offset(transform_points(T_wp, pts_p), normals_p @ T_wp[:3, :3].T, smr_radius)
    nominal = transform_points(T_wp, pts_p)
    normals = normals_p @ T_wp[:3, :3].T
    # the station pitch d of eq. 2–3 is the gantry's X stroke, less a margin at each end
    # for the AGV's stopping error
    stroke = float(np.diff(axis_range[0])[0])
    d = stroke - 2 * STATION_MARGIN
    # the stations partition the SMR targets: a target can stand a little before its surface
    # point (r·n with n tilted back, as a product placed off its design pose is)
    x_min = float(min(nominal[:, 0].min(), targets[:, 0].min()))
    stations = gantry_plan.partition_stations(targets, [x_min - 1e-6 + d, 0.0, 0.0], d)
    tours, order = [], []
    for k in range(1, len(stations.positions) + 1):
        idx = np.flatnonzero(stations.of_point == k)
        if len(idx) == 0:
            continue
        D = tour.distance_matrix(targets[idx])
        tr = tour.solve(D, plan.tour_method, rng) if len(idx) > 2 else \
            tour.Tour(np.arange(len(idx)), tour.tour_length(D, np.arange(len(idx))), "trivial")
        tours.append({"station": k, "points": int(len(idx)), "method": tr.method, "length_mm": tr.length * 1e3})
        order.append((k, idx[tr.order]))
    points = [PointResult(names[i], k, targets[i], nominal[i], normals[i]) for k, idx in order for i in idx]
    station_x = {k: x_min + (k - 1) * d + d / 2.0 - 1e-6 for k, _ in order}
    return Plan(points, order, targets, tours, station_x, float(nominal[:, 1].mean()))
