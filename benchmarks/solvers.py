"""Time per call and accuracy of every solver (issue 4), on one core.

    python benchmarks/solvers.py [--quick]

Prints, for each solver, the median wall time per call over many calls; for the circle
detectors, bias and RMS of the centre on area-sampled full-resolution (2588 × 1940) hole
images at known sub-pixel centres, side by side with OpenCV's HoughCircles and fitEllipse;
for the tours, the length against TSPLIB's optimum and the time per instance, for the
default method, the paper's pure GA–ACO and nearest neighbour + local search.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from twin.cell.layout import build_layout, feature_points
from twin.scenario import load_scenario
from twin.solvers import (compensation, docking_metrics, gantry_plan, helmert, legs, monocular,
                          plane_angles, rays, registration, surface, tour, tsplib)
from twin.solvers.circle import find_circle
from twin.kernel.synthetic import hole_image
from twin.kernel.transforms import make_T, transform_points

ROOT = Path(__file__).resolve().parents[1]
TSPLIB = ROOT.parent / "shared" / "data" / "tsplib"


def per_call(fn, repeats: int = 200) -> float:
    """Median seconds per call of fn() over `repeats` timed batches of calls."""
    fn()
    batch, times = 1, []
    t = time.perf_counter()
    fn()
    one = time.perf_counter() - t
    batch = max(1, int(2e-3 / max(one, 1e-9)))
    for _ in range(max(5, repeats // batch)):
        t = time.perf_counter()
        for _ in range(batch):
            fn()
        times.append((time.perf_counter() - t) / batch)
    return statistics.median(times)


def bench_calls() -> None:
    rng = np.random.default_rng(0)
    M = np.column_stack([rng.uniform(-6, 6, 6), rng.uniform(-5, 5, 6), rng.uniform(3.5, 4.5, 6)])
    P = np.array([0.2, 0.1, 1.6])
    u = P - M
    a6 = rng.uniform(-2, 2, (6, 3))
    T = make_T(Rotation.from_rotvec([0.1, -0.2, 0.3]).as_matrix(), [1, 2, 3])
    b6 = transform_points(T, a6) + rng.normal(0, 1e-4, a6.shape)
    a14 = rng.uniform(-2, 2, (14, 3))
    b14 = transform_points(T, a14) + rng.normal(0, 1e-4, a14.shape)
    b14[[2, 9]] += 2e-3
    contacts = np.column_stack([[-0.02, 0.02, 0.02, -0.02], rng.normal(0, 1e-6, 4), [-0.02, -0.02, 0.02, 0.02]])
    K = monocular.intrinsics(2588, 1940, 2.2e-6, 8e-3)
    theory = np.array([[-2.1, -0.7, 1.2], [-2.1, 0.0, 1.4], [-2.1, 0.7, 1.2]])
    s = load_scenario(ROOT / "scenarios" / "fork_lug_docking.toml")
    f = feature_points(s)
    geo = build_layout(s, np.random.default_rng(0)).hexapod_nominal
    T1 = geo.T_base_home @ make_T(Rotation.from_rotvec([1e-3, 0, 0]).as_matrix(), [1e-3, 0, 0])
    x, y = np.meshgrid(np.linspace(0, 1.5, 150), np.linspace(0, 0.5, 50))
    V = np.column_stack([x.ravel(), y.ravel(), 0.05 * np.sin(2 * x.ravel())])
    F = np.array([[j * 150 + i, j * 150 + i + 1, (j + 1) * 150 + i + 1] for j in range(49) for i in range(149)]
                 + [[j * 150 + i, (j + 1) * 150 + i + 1, (j + 1) * 150 + i] for j in range(49) for i in range(149)])
    mesh = surface.TriangleMesh(V, F)
    q204 = np.column_stack([rng.uniform(0, 1.5, 204), rng.uniform(0, 0.5, 204), rng.uniform(0.01, 0.03, 204)])

    cases = [
        ("rays.intersect_rays (6 rays)", lambda: rays.intersect_rays(M, u)),
        ("registration.fit_transform (6 points)", lambda: registration.fit_transform(a6, b6)),
        ("registration.robust_fit (6 points)", lambda: registration.robust_fit(a6, b6)),
        ("registration.robust_fit (14 points, 2 blunders)", lambda: registration.robust_fit(a14, b14)),
        ("helmert.fit_bursa_wolf (14 points)", lambda: helmert.fit_bursa_wolf(a14, b14)),
        ("plane_angles.face_angles (4 plungers)", lambda: plane_angles.face_angles(contacts)),
        ("monocular.back_project_plane", lambda: monocular.back_project_plane(
            K, np.array([[1300.0, 950.0]]), np.eye(4), [0, 0, 0.15], [0, 0, 1])),
        ("compensation.correction (3 forks, with β)", lambda: compensation.correction(
            1e-4, -2e-4, theory + 1e-4, theory, [1 / 3] * 3)),
        ("docking_metrics.docking_quality", lambda: docking_metrics.docking_quality(
            T, f.attitude, f.evaluation, f.lug_holes, 1e-5, 1e-5)),
        ("legs.leg_increments", lambda: legs.leg_increments(geo, geo.T_base_home, T1)),
        ("gantry_plan.smr_offset + partition (204 points)", lambda: gantry_plan.partition_stations(
            gantry_plan.smr_offset(q204, np.tile([0, 0, 1.0], (204, 1)), 0.019), [0.5, 0, 0], 0.5)),
        ("surface.manufacturing_error (204 points, 14.7k triangles)", lambda: surface.manufacturing_error(
            mesh, q204, q204, 0.019, 2e-3)),
    ]
    print(f"{'solver':58s}{'median per call':>18s}")
    for name, fn in cases:
        print(f"{name:58s}{per_call(fn) * 1e6:15.1f} µs", flush=True)


def _hough(img, r):
    g = cv2.GaussianBlur(img, (9, 9), 2)
    c = cv2.HoughCircles(g, cv2.HOUGH_GRADIENT, dp=1, minDist=1000, param1=100, param2=30,
                         minRadius=int(0.9 * r), maxRadius=int(1.1 * r))
    return None if c is None else c[0, 0, :2].astype(float)


def _ellipse(img, r):
    _, binary = cv2.threshold(img, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    contours, _ = cv2.findContours(binary, cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
    best = min(contours, key=lambda c: abs(cv2.arcLength(c, True) - 2 * np.pi * r))
    (u, v), _, _ = cv2.fitEllipse(best)
    # fitEllipse fits the boundary pixels (inside the bright region); its centre is what
    # a user of OpenCV alone gets
    return np.array([u, v])


def bench_circles(count: int) -> None:
    r = 15e-3 * (8e-3 / 2.2e-6) / 0.15      # = 363.6 px for the 30 mm hole at 150 mm
    detectors = {
        "twin geometric": lambda img: find_circle(img, radius_px=r, method="geometric").centre,
        "twin paper (radius fixed)": lambda img: find_circle(img, radius_px=r, method="paper").centre,
        "cv2.HoughCircles": lambda img: _hough(img, r),
        "cv2.fitEllipse (contour)": lambda img: _ellipse(img, r),
    }
    print(f"\ncircle centre, 2588×1940, r = {r:.1f} px, pixel noise σ = 3 grey levels, {count} images per case")
    print(f"{'case':10s}{'detector':28s}{'bias px':>10s}{'RMS px':>10s}{'ms/image':>10s}{'failed':>8s}")
    rng = np.random.default_rng(1)
    for kind in ("full", "arc", "occluder", "clutter"):
        errs = {k: [] for k in detectors}
        times = {k: [] for k in detectors}
        fails = {k: 0 for k in detectors}
        for _ in range(count):
            c = np.array([1293.5 + rng.uniform(-3, 3), 969.5 + rng.uniform(-3, 3)])
            kw = {"noise": 3.0, "rng": rng}
            if kind == "arc":
                a0 = rng.uniform(0, 2 * np.pi)
                kw["arc"] = (a0, a0 + np.radians(rng.uniform(180, 240)))
            elif kind == "occluder":
                kw["occluder"] = (c[0] - 500, c[1] - 60, c[0] + 500, c[1] + 60)
            elif kind == "clutter":
                kw["clutter_circle"] = (c[0] + 10, c[1] - 6, 1.2 * r)
            img = hole_image(2588, 1940, tuple(c), r, **kw)
            for k, det in detectors.items():
                t = time.perf_counter()
                try:
                    est = det(img)
                except Exception:
                    est = None
                times[k].append(time.perf_counter() - t)
                if est is None:
                    fails[k] += 1
                else:
                    errs[k].append(est - c)
        for k in detectors:
            e = np.array(errs[k]) if errs[k] else np.full((1, 2), np.nan)
            bias = np.linalg.norm(e.mean(axis=0))
            rms = np.sqrt(np.mean(np.sum(e ** 2, axis=1)))
            print(f"{kind:10s}{k:28s}{bias:10.4f}{rms:10.4f}{statistics.median(times[k]) * 1e3:10.1f}"
                  f"{fails[k]:8d}", flush=True)


def bench_tours() -> None:
    optima = tsplib.read_solutions(TSPLIB / "solutions")
    print("\ntours on TSPLIB (nint distances), seed 1")
    print(f"{'instance':10s}{'optimum':>9s}" + "".join(f"{m:>24s}" for m in ("ga-aco+ls (default)", "ga-aco (paper)", "nn+ls")))
    for name in ("eil51", "berlin52", "kroA100", "ch150", "d198"):
        _, xy = tsplib.read_tsp(TSPLIB / f"{name}.tsp")
        D = tour.distance_matrix(xy, "nint")
        row = f"{name:10s}{optima[name]:9d}"
        for m in ("ga-aco+ls", "ga-aco", "nn+ls"):
            t = time.perf_counter()
            res = tour.solve(D, m, np.random.default_rng(1))
            dt = time.perf_counter() - t
            row += f"{(res.length / optima[name] - 1) * 100:+8.2f} % in {dt:6.2f} s   "
        print(row, flush=True)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="fewer images per circle case")
    args = ap.parse_args()
    bench_calls()
    bench_circles(4 if args.quick else 12)
    bench_tours()


if __name__ == "__main__":
    main()
