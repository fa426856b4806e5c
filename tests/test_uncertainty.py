"""The global stage's predicted uncertainty (issue 14) against a Monte Carlo of its own
sources on a synthetic iGPS network: the covariance must be right, not only its size."""

import numpy as np
import pytest

from twin.instruments.calibration import calibrated_pose
from twin.solvers import uncertainty as U
from twin.solvers.rays import azimuth_elevation
from twin.kernel.transforms import ARCSEC, inv_T, make_T, rotvec_to_matrix, transform_points

RNG = np.random.default_rng(2024)
TX = {f"t{i}": make_T(rotvec_to_matrix(np.array([0.0, 0.0, yaw])), pos) for i, (yaw, pos) in enumerate(
    [(0.5, [-5.0, -4.0, 4.0]), (-0.5, [-5.0, 4.0, 4.2]), (2.5, [5.0, -4.0, 4.3]), (-2.5, [5.0, 4.0, 3.9])])}
FIX = {f"F{i}": p for i, p in enumerate(np.array([[-0.3, -1.1, 1.7], [-0.3, 1.1, 1.7], [-0.2, -1.1, 0.9],
                                                   [-0.2, 1.1, 0.9]]))}
PART = {f"A{i}": p for i, p in enumerate(np.array([[x, y, 1.55] for x in (-1.8, 0.0, 1.8) for y in (-0.8, 0.8)]))}
T_F_TRUE = make_T(rotvec_to_matrix(np.array([0.0, 0.0, 0.01])), [-2.0, 0.0, 0.0])
T_P_TRUE = make_T(rotvec_to_matrix(np.array([0.001, -0.002, 0.003])), [0.1, 0.05, 0.2])
SRC = U.Sources(angle_fixture=4 * ARCSEC / np.sqrt(2), angle_part=4 * ARCSEC, tx_position=30e-6,
                tx_angle=1 * ARCSEC, mount=25e-6)


def _observe(T_body, design, sigma, mounts):
    obs = {}
    for name, p in design.items():
        x = transform_points(T_body, (p + mounts[name])[None])[0]
        obs[name] = {t: np.array(azimuth_elevation(transform_points(inv_T(T), x[None])[0])) + RNG.normal(0, sigma, 2)
                     for t, T in TX.items()}
    return obs


def _draw():
    cal = {t: calibrated_pose(T, RNG, SRC.tx_position, SRC.tx_angle) for t, T in TX.items()}
    mounts = {n: RNG.normal(0, SRC.mount, 3) for n in {**FIX, **PART}}
    return (_observe(T_F_TRUE, FIX, SRC.angle_fixture, mounts), _observe(T_P_TRUE, PART, SRC.angle_part, mounts), cal)


def test_the_predicted_covariance_matches_a_monte_carlo_of_its_sources():
    """Over 300 draws of every source: the mean NEES is 6 (χ²(6)) within its sampling error, and
    the predicted 95 % ΔP bound holds in 95 ± 3.5 % of the draws — neither over- nor
    under-confident."""
    E_true = inv_T(T_F_TRUE) @ T_P_TRUE
    groups = [np.array(list(PART.values()))]
    Q = U.dp_form(groups, np.array([1.0]))
    scores, inside = [], []
    for _ in range(300):
        of, op, cal = _draw()
        E, cov = U.relative_pose_covariance(of, op, cal, FIX, PART, SRC)
        eps = U.pose_log(inv_T(E) @ E_true)
        scores.append(U.nees(eps, cov))
        _, p95 = U.quadratic_form_quantiles(Q, cov, (U.ONE_SIGMA, 0.95))
        inside.append(np.sqrt(eps @ Q @ eps) <= p95)
    print(f"mean NEES {np.mean(scores):.2f} (6), ΔP inside its predicted 95 %: {np.mean(inside) * 100:.1f} %")
    assert abs(np.mean(scores) - 6.0) < 5 * np.sqrt(12.0 / 300)
    assert abs(np.mean(inside) - 0.95) < 0.035


def test_welch_satterthwaite_quantiles_of_a_known_form():
    """ΔP² = εᵀQε with Q = I₃ on the translation and cov = σ²I: exactly σ²χ²(3)."""
    from scipy.stats import chi2

    Q = np.diag([0, 0, 0, 1.0, 1.0, 1.0])
    cov = np.eye(6) * (2e-5) ** 2
    q68, q95 = U.quadratic_form_quantiles(Q, cov, (U.ONE_SIGMA, 0.95))
    assert q95 == pytest.approx(2e-5 * np.sqrt(chi2.ppf(0.95, 3)), rel=1e-9)
    assert q68 == pytest.approx(2e-5 * np.sqrt(chi2.ppf(U.ONE_SIGMA, 3)), rel=1e-9)


def test_the_forks_predicted_covariance_matches_a_monte_carlo_of_its_sources():
    """One fork, its 4 plungers and its camera 150 mm out along the hole axis: over 400 draws of
    the plunger readings, the hole centre in the image, the camera's hand-eye pose and principal
    point, the estimate's error has the predicted covariance (mean NEES 5 for 5 components)."""
    from twin.cell.compose import PLUNGER_TIP_RADIUS, plunger_geometry, plunger_mounts
    from twin.scenario import load_scenario
    from twin.solvers import lug_in_fork as L
    from twin.solvers.monocular import intrinsics, project
    from pathlib import Path

    s = load_scenario(Path(__file__).resolve().parents[1] / "scenarios" / "fork_lug_docking.toml")
    t_half = s.part.lug_thickness / 2.0
    g = L.ForkGeometry(plunger_mounts(s.part, s.forks), np.array([0.0, 1.0, 0.0]),
                       plunger_geometry(s.forks, s.plungers)["tip_centre"] + PLUNGER_TIP_RADIUS, t_half, np.eye(3), np.zeros(3))
    K = intrinsics(s.camera.width_px, s.camera.height_px, s.camera.pixel_um * 1e-6, s.camera.focal_mm * 1e-3)
    # camera on +y looking at the hole along −y (its optical z), its x along the fork's x
    R_cam = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    T_cam = make_T(R_cam, [0.0, s.forks.camera_distance, 0.0])
    truth = np.array([0.0, 0.0, 0.0, 0.0, 0.0])
    travel0 = (-t_half - g.mounts[:, 1]) - g.zero_reach        # the tips on the far face at y = −t/2
    uv0 = project(K, transform_points(inv_T(T_cam), np.array([[0.0, t_half, 0.0]])))[0]
    src = L.Sources(travel=2e-6, centre_px=0.4, cam_position=10e-6, cam_angle=np.radians(0.005), principal_px=0.5)
    x_nominal = L.estimate(travel0, uv0, K, T_cam, g).vector()
    assert np.allclose(x_nominal, truth, atol=1e-9)              # the geometry closes
    scores = []
    for _ in range(400):
        tr = travel0 + RNG.normal(0, src.travel, 4)
        uv = uv0 + RNG.normal(0, src.centre_px, 2)
        Kd = K.copy()
        Kd[:2, 2] += RNG.normal(0, src.principal_px, 2)
        Td = T_cam @ make_T(rotvec_to_matrix(RNG.normal(0, src.cam_angle, 3)), RNG.normal(0, src.cam_position, 3))
        cov = L.covariance(tr, uv, Kd, Td, g, src)
        err = L.estimate(tr, uv, Kd, Td, g).vector() - truth
        scores.append(float(err @ np.linalg.solve(cov, err)))
    print(f"fork estimate: mean NEES {np.mean(scores):.2f} (5)")
    assert abs(np.mean(scores) - 5.0) < 5 * np.sqrt(10.0 / 400)


def test_quantiles_without_scipy_stats_equal_scipy_stats():
    """The order-statistic and Clopper–Pearson intervals' quantiles (twin.solvers.quantiles,
    from scipy.special: a study pays no scipy.stats import) are scipy.stats' own numbers."""
    from scipy import stats

    from twin.solvers import quantiles as Q

    for n in (2, 7, 59, 60, 200, 299, 1000):
        for p in (0.5, 0.95, 0.99):
            for q in (0.025, 0.975):
                assert Q.binom_ppf(q, n, p) == int(stats.binom.ppf(q, n, p)), (q, n, p)
        for k in (1, n // 2, n - 1):
            for q in (0.025, 0.975):
                assert Q.beta_ppf(q, k, n - k + 1) == pytest.approx(stats.beta.ppf(q, k, n - k + 1), rel=1e-12)
    assert Q.chi2_ppf(0.95, 3) == pytest.approx(stats.chi2.ppf(0.95, 3), rel=1e-12)
    assert Q.f_ppf(0.95, 3, 40) == pytest.approx(stats.f.ppf(0.95, 3, 40), rel=1e-12)
