"""Gantry-paper solvers against seeded synthetic truth (SPEC §5)."""

from pathlib import Path

import numpy as np
import pytest

from twin.kernel.errors import SolverError
from twin.kernel.mesh import TriangleMesh, closest_point_on_triangles
from twin.kernel.paper import BANDS
from twin.solvers import gantry_plan, helmert, surface, tour, tsplib

TSPLIB = Path(__file__).resolve().parents[2] / "shared" / "data" / "tsplib"
ARCSEC = np.pi / (180 * 3600)


def _random_params(rng):
    return (rng.uniform(-100, 100, 3), rng.uniform(-2000, 2000, 3) * ARCSEC, rng.uniform(-50, 50) * 1e-6)


@pytest.mark.parametrize("convention", helmert.CONVENTIONS)
def test_bursa_wolf_agrees_with_pyproj(convention):
    """Our Bursa–Wolf against PROJ's exact Helmert in the same convention, 1e-9 relative."""
    import pyproj  # test-only reference implementation (the "test" extra)
    rng = np.random.default_rng(20)
    for _ in range(20):
        t, r, s = _random_params(rng)
        pts = rng.uniform(-5, 5, (10, 3))
        bw = helmert.BursaWolf(translation=t, angles=r, scale=s, convention=convention)
        x, y, z, rx, ry, rz, ppm = (repr(float(v)) for v in (*t, *(r / ARCSEC), s * 1e6))
        tr = pyproj.Transformer.from_pipeline(
            f"+proj=helmert +x={x} +y={y} +z={z} +rx={rx} +ry={ry} +rz={rz} +s={ppm} "
            f"+exact +convention={convention}")
        ref = np.column_stack(tr.transform(pts[:, 0], pts[:, 1], pts[:, 2]))
        ours = bw.apply(pts)
        assert np.abs(ours - ref).max() < 1e-9 * np.abs(ref).max()


def test_bursa_wolf_conventions_are_distinct():
    rng = np.random.default_rng(21)
    t, r, s = _random_params(rng)
    pts = rng.uniform(-5, 5, (10, 3))
    pv = helmert.BursaWolf(t, r, s, "position_vector").apply(pts)
    cf = helmert.BursaWolf(t, r, s, "coordinate_frame").apply(pts)
    assert np.abs(pv - cf).max() > 1e-4
    # the same transform in the other convention has the opposite angles (to first order) and
    # exactly the transposed rotation
    assert np.allclose(helmert.rotation(r, "coordinate_frame"), helmert.rotation(r, "position_vector").T)
    with pytest.raises(SolverError, match="convention"):
        helmert.rotation(r, "bursa")


@pytest.mark.parametrize("convention", helmert.CONVENTIONS)
def test_bursa_wolf_fit_recovers_parameters(convention):
    rng = np.random.default_rng(22)
    for _ in range(20):
        t, r, s = _random_params(rng)
        r = r * 100  # large rotations too: the fit is seeded by Umeyama
        truth = helmert.BursaWolf(t, r, s, convention)
        P = rng.uniform(-2, 2, (8, 3))
        fit = helmert.fit_bursa_wolf(P, truth.apply(P), convention)
        assert np.abs(fit.translation - t).max() < 1e-9 * 100
        assert np.abs(fit.angles - r).max() < 1e-9
        assert abs(fit.scale - s) < 1e-12
        assert fit.rms < 1e-9


def test_bursa_wolf_fit_noise_matches_monte_carlo_scale():
    """Scale error std ≈ σ / √(Σ|p − p̄|²) (the radial component of the noise)."""
    rng = np.random.default_rng(23)
    P = rng.uniform(-1, 1, (12, 3))
    truth = helmert.BursaWolf(np.array([1.0, 2, 3]), np.array([1e-3, -2e-3, 3e-3]), 20e-6, "position_vector")
    sigma = 10e-6
    s = [helmert.fit_bursa_wolf(P, truth.apply(P) + rng.normal(0, sigma, P.shape)).scale for _ in range(2000)]
    expected = sigma / np.sqrt(np.sum((P - P.mean(0)) ** 2))
    assert np.std(s) == pytest.approx(expected, rel=0.08)
    assert abs(np.mean(s) - 20e-6) < 4 * expected / np.sqrt(2000)


# --- tours ----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def optima():
    return tsplib.read_solutions(TSPLIB / "solutions")


@pytest.mark.parametrize("name", ["eil51", "berlin52", "kroA100", "ch150", "d198"])
def test_default_tour_within_two_percent_of_optimal(name, optima):
    _, xy = tsplib.read_tsp(TSPLIB / f"{name}.tsp")
    D = tour.distance_matrix(xy, "nint")
    result = tour.solve(D, rng=np.random.default_rng(1))
    assert sorted(result.order.tolist()) == list(range(len(xy)))
    assert result.length == pytest.approx(tour.tour_length(D, result.order))
    assert result.length <= 1.02 * optima[name]


def test_tour_is_deterministic_under_a_seed_and_optimal_on_small_sets():
    import itertools

    rng = np.random.default_rng(24)
    pts = rng.uniform(0, 1, (8, 3))
    D = tour.distance_matrix(pts)
    best = min(tour.tour_length(D, (0, *p)) for p in itertools.permutations(range(1, 8)))
    for method in tour.METHODS:
        a = tour.solve(D, method, np.random.default_rng(5))
        b = tour.solve(D, method, np.random.default_rng(5))
        assert np.array_equal(a.order, b.order)
        if method != "nn":
            assert a.length == pytest.approx(best, rel=1e-12)
    with pytest.raises(SolverError, match="method"):
        tour.solve(D, "lkh")


# --- stations and offsets -------------------------------------------------------------

def test_smr_offset_and_stations():
    rng = np.random.default_rng(25)
    p = rng.uniform(0, 1, (50, 3))
    n = rng.normal(size=(50, 3)) * 3
    q = gantry_plan.smr_offset(p, n, 0.01905)
    assert np.allclose(np.linalg.norm(q - p, axis=1), 0.01905)
    assert np.allclose(np.cross(q - p, n), 0, atol=1e-15)
    with pytest.raises(SolverError, match="normal"):
        gantry_plan.smr_offset(p[:2], np.zeros((2, 3)), 0.01)
    x = np.array([-0.99, -0.5, 0.0, 0.01, 1.0, 1.5, 2.0, 2.2])
    st = gantry_plan.partition_stations(np.column_stack([x, np.zeros((8, 2))]), [0.0, 0, 0], 1.0)
    # eq. 3: station k covers x_0 + (k−2)d < x ≤ x_0 + (k−1)d
    assert st.of_point.tolist() == [1, 1, 1, 2, 2, 3, 3, 4]
    assert np.allclose(st.positions[:, 0], [0, 1, 2, 3])
    with pytest.raises(SolverError, match="before the first"):
        gantry_plan.partition_stations(np.array([[-1.5, 0, 0]]), [0.0, 0, 0], 1.0)


# --- CAD projection and manufacturing error -------------------------------------------

def _grid_mesh(f, nx=40, ny=20, size=(1.5, 0.5)):
    x, y = np.meshgrid(np.linspace(0, size[0], nx), np.linspace(0, size[1], ny))
    V = np.column_stack([x.ravel(), y.ravel(), f(x.ravel(), y.ravel())])
    F = []
    for j in range(ny - 1):
        for i in range(nx - 1):
            a = j * nx + i
            F += [[a, a + 1, a + nx + 1], [a, a + nx + 1, a + nx]]
    return TriangleMesh(V, np.array(F))


def test_closest_point_on_triangle_against_dense_sampling():
    rng = np.random.default_rng(26)
    for _ in range(30):
        a, b, c = rng.normal(size=(3, 3))
        p = rng.normal(size=3) * 2
        q = closest_point_on_triangles(p, a, b, c)
        uv = rng.uniform(0, 1, (20000, 2))
        uv = np.where(uv.sum(1, keepdims=True) > 1, 1 - uv, uv)
        t = np.linspace(0, 1, 5001)[:, None]
        samples = np.concatenate([a + uv[:, :1] * (b - a) + uv[:, 1:] * (c - a),   # interior,
                                  a + t * (b - a), b + t * (c - b), c + t * (a - c)])  # and rim
        d_min = np.linalg.norm(samples - p, axis=1).min()
        assert np.linalg.norm(q - p) <= d_min + 1e-12
        assert np.linalg.norm(q - p) >= d_min - 0.01 * max(np.linalg.norm(b - a), np.linalg.norm(c - a))


def test_manufacturing_error_recovers_planted_deviation():
    """On a flat CAD plate, an SMR centre placed r + u above the surface gives back u exactly;
    bands, noise marking and the positioning statistic follow."""
    rng = np.random.default_rng(27)
    mesh = _grid_mesh(lambda x, y: 0.1 + 0 * x)
    r = 0.01905
    xy = rng.uniform(0.05, 1.45, (300, 2)) * [1, 1 / 3]
    u = rng.uniform(-1e-3, 1e-3, 300)
    u[:3] = [5e-3, -4e-3, 6e-3]  # noise points
    P = np.column_stack([xy, 0.1 + r + u])
    targets = np.column_stack([xy, np.full(300, 0.1 + r)])
    me = surface.manufacturing_error(mesh, P, targets, r, noise_threshold=2e-3)
    assert np.allclose(me.error, u, atol=1e-12)
    assert me.noise.tolist() == [True] * 3 + [False] * 297
    expected, _ = np.histogram(np.abs(u[3:]), bins=np.array(BANDS))
    assert me.band_counts.tolist() == expected.tolist()
    mean_norm, rms = surface.positioning_accuracy(me.positioning)
    assert rms == pytest.approx(np.sqrt(np.mean(u ** 2)), rel=1e-9)
    assert mean_norm == pytest.approx(abs(np.mean(u)), rel=1e-9)


def test_projection_onto_curved_mesh_is_exact_closest_point():
    rng = np.random.default_rng(28)
    mesh = _grid_mesh(lambda x, y: 0.05 * np.sin(2 * x) + 0.02 * y ** 2)
    p = np.column_stack([rng.uniform(0, 1.5, 200), rng.uniform(0, 0.5, 200), rng.uniform(-0.1, 0.2, 200)])
    proj = mesh.project(p)
    tri = mesh.vertices[mesh.faces]
    brute = closest_point_on_triangles(p[:, None, :], tri[None, :, 0], tri[None, :, 1], tri[None, :, 2])
    d = np.linalg.norm(brute - p[:, None, :], axis=2).min(axis=1)
    assert np.allclose(np.abs(proj.distance), d, atol=1e-12)
    with pytest.raises(SolverError, match="degenerate"):
        TriangleMesh(np.zeros((3, 3)), np.array([[0, 1, 2]]))
