"""Docking-paper solvers against seeded synthetic truth (SPEC §4)."""

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from twin.kernel.errors import SolverError
from twin.solvers import compensation, docking_metrics, legs, monocular, plane_angles, rays, registration
from twin.kernel.transforms import make_T, pose_error, transform_points

ROOT = Path(__file__).resolve().parents[1]


def _random_T(rng, angle=np.pi, shift=1.0):
    return make_T(Rotation.from_rotvec(rng.normal(size=3) / np.sqrt(3) * rng.uniform(0, angle)).as_matrix(),
                  rng.uniform(-shift, shift, 3))


# --- iGPS rays ------------------------------------------------------------------------

def _transmitters(rng, k=6):
    ang = np.linspace(0, 2 * np.pi, k, endpoint=False) + rng.uniform(0, 0.3, k)
    return np.column_stack([6 * np.cos(ang), 5 * np.sin(ang), rng.uniform(3.5, 4.5, k)])


def test_ray_intersection_recovers_point_noise_free():
    rng = np.random.default_rng(1)
    for _ in range(50):
        M = _transmitters(rng)
        P = rng.uniform(-2, 2, 3) + [0, 0, 1.5]
        az, el = rays.azimuth_elevation(P - M)
        fix = rays.intersect_rays(M, rays.ray_direction(az, el))
        assert np.linalg.norm(fix.point - P) < 1e-9 * np.linalg.norm(P)
        assert fix.distances.max() < 1e-9


def test_ray_intersection_noise_matches_analytic_covariance():
    """Angle noise σ on A and E: ray i is displaced at the point by d_i σ along the elevation
    direction and d_i cos E_i σ along the azimuth direction, so to first order the estimate's
    covariance is S⁻¹ (Σ A_i C_i A_i) S⁻¹ with C_i = d_i² σ² (e_E e_Eᵀ + cos²E_i e_A e_Aᵀ)."""
    rng = np.random.default_rng(2)
    M = _transmitters(rng)
    P = np.array([0.3, -0.2, 1.5])
    az, el = rays.azimuth_elevation(P - M)
    sigma = 2.5 / 206265  # 2.5 arcsec
    errs = []
    for _ in range(2000):
        u = rays.ray_direction(az + rng.normal(0, sigma, 6), el + rng.normal(0, sigma, 6))
        errs.append(rays.intersect_rays(M, u).point - P)
    errs = np.array(errs)
    u = rays.ray_direction(az, el)
    A = np.eye(3)[None] - u[:, :, None] * u[:, None, :]
    S_inv = np.linalg.inv(A.sum(0))
    d2 = np.sum((P - M) ** 2, axis=1)
    e_az = np.column_stack([-np.sin(az), np.cos(az), np.zeros(6)])
    e_el = np.column_stack([-np.sin(el) * np.cos(az), -np.sin(el) * np.sin(az), np.cos(el)])
    C = sigma ** 2 * d2[:, None, None] * (e_el[:, :, None] * e_el[:, None, :]
                                          + (np.cos(el) ** 2)[:, None, None] * e_az[:, :, None] * e_az[:, None, :])
    cov = S_inv @ np.einsum("nij,njk,nlk->il", A, C, A) @ S_inv
    assert np.allclose(np.std(errs, axis=0), np.sqrt(np.diag(cov)), rtol=0.08)
    assert np.all(np.abs(errs.mean(0)) < 4 * np.sqrt(np.diag(cov) / len(errs)))


def test_ray_intersection_rejects_too_few_or_parallel_rays():
    with pytest.raises(SolverError, match="at least 2"):
        rays.intersect_rays([[0, 0, 0]], [[1, 0, 0]])
    with pytest.raises(SolverError, match="parallel"):
        rays.intersect_rays([[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 0, 0]])


# --- registration ---------------------------------------------------------------------

@pytest.mark.parametrize("model", ["rigid", "similarity"])
def test_registration_recovers_transform_noise_free(model):
    rng = np.random.default_rng(3)
    for _ in range(50):
        a = rng.uniform(-2, 2, (int(rng.integers(3, 15)), 3))
        T = _random_T(rng, shift=3.0)
        s = rng.uniform(0.9, 1.1) if model == "similarity" else 1.0
        b = s * a @ T[:3, :3].T + T[:3, 3]
        fit = registration.fit_transform(a, b, model)
        assert np.abs(fit.R - T[:3, :3]).max() < 1e-9
        assert np.abs(fit.t - T[:3, 3]).max() < 1e-9 * 3
        assert abs(fit.scale - s) < 1e-9
        assert np.linalg.det(fit.R) > 0


def test_registration_reflection_guard_on_coplanar_points():
    """Coplanar points admit a reflection with the same residual: the guard must refuse it."""
    rng = np.random.default_rng(4)
    a = np.column_stack([rng.uniform(-1, 1, (8, 2)), np.zeros(8)])
    T = _random_T(rng)
    fit = registration.fit_transform(a, transform_points(T, a))
    assert np.linalg.det(fit.R) == pytest.approx(1.0)
    assert np.abs(fit.R - T[:3, :3]).max() < 1e-9


def test_registration_noise_centroid_error_bound():
    """With per-axis noise σ on n points, the fitted centroid moves by σ/√n per axis."""
    rng = np.random.default_rng(5)
    a = rng.uniform(-2, 2, (6, 3))
    T = _random_T(rng)
    sigma = 50e-6
    errs = []
    for _ in range(2000):
        b = transform_points(T, a) + rng.normal(0, sigma, a.shape)
        fit = registration.fit_transform(a, b)
        errs.append(fit.apply(a.mean(0)) - transform_points(T, a.mean(0)[None])[0])
    assert np.allclose(np.std(errs, axis=0), sigma / np.sqrt(6), rtol=0.08)


def test_registration_names_planted_gross_errors():
    rng = np.random.default_rng(6)
    sigma = 20e-6
    for case in range(40):
        n = int(rng.integers(6, 15))
        bad_count = 1 if n < 8 else int(rng.integers(1, 3))
        a = rng.uniform(-2, 2, (n, 3))
        T = _random_T(rng)
        b = transform_points(T, a) + rng.normal(0, sigma, a.shape)
        bad = rng.choice(n, bad_count, replace=False)
        for i in bad:  # 0.5–3 mm blunders in random directions
            d = rng.normal(size=3)
            b[i] += d / np.linalg.norm(d) * rng.uniform(0.5e-3, 3e-3)
        result = registration.robust_fit(a, b)
        assert sorted(result.gross_errors.tolist()) == sorted(bad.tolist()), f"case {case}"
        dp, da = pose_error(T, make_T(result.fit.R, result.fit.t))
        assert dp < 10 * sigma and da < 10 * sigma
        assert result.fit_all.rms > result.fit.rms


def test_registration_with_clean_points_flags_nothing():
    rng = np.random.default_rng(7)
    flagged = 0
    for _ in range(100):
        a = rng.uniform(-2, 2, (10, 3))
        b = transform_points(_random_T(rng), a) + rng.normal(0, 20e-6, a.shape)
        flagged += len(registration.robust_fit(a, b, sigma=20e-6).gross_errors)
    assert flagged <= 5  # 0.1 % level per point × 1000 points, with margin


@pytest.mark.parametrize("pts,msg", [
    (np.zeros((2, 3)), "at least 3"),
    (np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2], [3, 3, 3.0]]), "collinear"),
    (np.array([[0, 0, 0], [1, 0, 0], [0, np.nan, 0]]), "finite"),
])
def test_registration_rejects_bad_point_sets(pts, msg):
    with pytest.raises(SolverError, match=msg):
        registration.fit_transform(pts, pts)


# --- plunger face angles --------------------------------------------------------------

TIPS_XZ = np.array([[-0.02, -0.02], [0.02, -0.02], [0.02, 0.02], [-0.02, 0.02]])


def _face_contacts(alpha, gamma, offset=0.0):
    """Where plungers along y at TIPS_XZ touch the face plane n·p = offset (n = Rz(γ)Rx(α) ŷ)."""
    n = Rotation.from_euler("xz", [alpha, gamma]).as_matrix() @ plane_angles.N1  # extrinsic x then z
    y = (offset - TIPS_XZ[:, 0] * n[0] - TIPS_XZ[:, 1] * n[2]) / n[1]
    return np.column_stack([TIPS_XZ[:, 0], y, TIPS_XZ[:, 1]])


def test_face_angles_recover_alpha_gamma_noise_free():
    rng = np.random.default_rng(8)
    for _ in range(100):
        alpha, gamma = rng.uniform(-0.05, 0.05, 2)
        f = plane_angles.face_angles(_face_contacts(alpha, gamma, 1e-4))
        assert abs(f.alpha - alpha) < 1e-9 and abs(f.gamma - gamma) < 1e-9
        R = Rotation.from_euler("xz", [alpha, gamma]).as_matrix()
        assert np.allclose(plane_angles.normal_angles(R), (alpha, gamma), atol=1e-12)


def test_face_angles_noise_bound():
    """Reading noise σ along y at 4 tips on a 40 mm square: σ_α = σ_γ = σ / √(Σ z²) = σ / 0.04."""
    rng = np.random.default_rng(9)
    sigma = 1e-6
    est = []
    for _ in range(2000):
        p = _face_contacts(0.001, -0.002)
        p[:, 1] += rng.normal(0, sigma, 4)
        f = plane_angles.face_angles(p)
        est.append((f.alpha, f.gamma))
    est = np.array(est) - [0.001, -0.002]
    assert np.allclose(est.std(axis=0), sigma / 0.04, rtol=0.08)


def test_fuse_weights_and_errors():
    assert plane_angles.fuse([1.0, 2.0, 3.0], [0.5, 0.25, 0.25]) == pytest.approx(1.75)
    with pytest.raises(SolverError):
        plane_angles.fuse([1.0, 2.0], [1.0, -1.0])
    with pytest.raises(SolverError, match="collinear"):
        plane_angles.face_angles(np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0.0]]))


# --- camera back-projection -----------------------------------------------------------

def test_back_projection_inverts_projection():
    rng = np.random.default_rng(10)
    K = monocular.intrinsics(2588, 1940, 2.2e-6, 8e-3)
    p = np.column_stack([rng.uniform(-0.02, 0.02, (20, 2)), rng.uniform(0.12, 0.18, 20)])
    uv = monocular.project(K, p)
    for i in range(20):
        assert np.allclose(monocular.back_project_depth(K, uv[i], p[i, 2])[0], p[i], atol=1e-12)
    T_w_c = _random_T(rng)
    pw = transform_points(T_w_c, p)
    n = rng.normal(size=3)
    back = monocular.back_project_plane(K, uv[:1], T_w_c, pw[0], n)
    assert np.allclose(back[0], pw[0], atol=1e-12)


def test_scaled_intrinsics_keep_the_pixel_centre_convention():
    K = monocular.intrinsics(2588, 1940, 2.2e-6, 8e-3)
    K4 = monocular.scaled_intrinsics(K, 0.25)
    assert np.allclose(K4, monocular.intrinsics(647, 485, 8.8e-6, 8e-3))
    p = np.array([[0.01, -0.004, 0.15]])
    # a point's pixel at full resolution maps to (u + 0.5)·f − 0.5 at scale f
    assert np.allclose(monocular.project(K4, p), (monocular.project(K, p) + 0.5) * 0.25 - 0.5)


# --- compensation ---------------------------------------------------------------------

def _lug_error(rng, angle=2e-3, shift=1e-3):
    return make_T(Rotation.from_rotvec(rng.uniform(-angle, angle, 3)).as_matrix(), rng.uniform(-shift, shift, 3))


#: Three lug-hole centres as the default part has them (part frame) [m].
THEORY = np.array([[-2.1, -0.7, 1.2], [-2.1, 0.0, 1.4], [-2.1, 0.7, 1.2]])


def _known_errors(seed: int, n: int = 50):
    """(T_err, the centres it measures, its face angles α, γ) for n random lug pose errors."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        T_err = _lug_error(rng)
        yield (T_err, transform_points(T_err, THEORY)) + tuple(plane_angles.normal_angles(T_err[:3, :3]))


def test_compensation_undoes_a_known_pose_error():
    theory = THEORY
    for T_err, measured, alpha, gamma in _known_errors(11):
        corr = compensation.correction(alpha, gamma, measured, theory, [1 / 3] * 3, solve_beta=True)
        T_after = corr.T @ T_err
        dp, da = pose_error(np.eye(4), T_after)
        assert da < 1e-12 and np.abs(transform_points(T_after, theory) - theory).max() < 1e-12


def test_tilt_from_the_centres_undoes_a_known_pose_error_whatever_the_faces_say():
    """With `tilt = "centres"` the correction takes α, γ from the hole centres' rigid fit: a known
    pose error is undone exactly even when the faces' angles passed in are wrong by 10 mrad."""
    theory = THEORY
    for T_err, measured, alpha, gamma in _known_errors(12):
        corr = compensation.correction(alpha + 0.01, gamma - 0.01, measured, theory, [1 / 3] * 3, solve_beta=True,
                                       tilt="centres")
        assert np.abs(transform_points(corr.T @ T_err, theory) - theory).max() < 1e-12
        # the faces' form would have kept the 10 mrad
        faces = compensation.correction(alpha + 0.01, gamma - 0.01, measured, theory, [1 / 3] * 3, solve_beta=True)
        assert np.abs(transform_points(faces.T @ T_err, theory) - theory).max() > 1e-3
    with pytest.raises(SolverError, match="tilt"):
        compensation.correction(0.0, 0.0, theory, theory, [1 / 3] * 3, tilt="plungers")


def test_compensation_paper_form_without_beta_leaves_only_pitch():
    """Without β, a pure α/γ/translation error is removed exactly; a pitch error is left as is."""
    theory = np.array([[-2.1, -0.7, 1.2], [-2.1, 0.0, 1.4], [-2.1, 0.7, 1.2]])
    R = Rotation.from_euler("xz", [1e-3, -2e-3]).as_matrix()
    T_err = make_T(R, [2e-4, -1e-4, 3e-4])
    measured = transform_points(T_err, theory)
    corr = compensation.correction(1e-3, -2e-3, measured, theory, [1 / 3] * 3, solve_beta=False)
    assert np.abs(transform_points(corr.T @ T_err, theory) - theory).max() < 1e-12
    assert np.allclose(corr.centre_error, (measured - theory).mean(0))
    T_pitch = make_T(Rotation.from_euler("y", 1e-3).as_matrix())
    corr = compensation.correction(0.0, 0.0, transform_points(T_pitch, theory), theory, [1 / 3] * 3,
                                   solve_beta=False)
    assert pose_error(np.eye(4), corr.T @ T_pitch)[1] == pytest.approx(1e-3, rel=1e-9)


# --- docking metrics ------------------------------------------------------------------

@pytest.fixture(scope="module")
def features(default_scenario):
    from twin.cell.layout import feature_points

    return feature_points(default_scenario)


def test_docking_metrics_of_known_errors(features):
    f = features
    q = docking_metrics.docking_quality(np.eye(4), f.attitude, f.evaluation, f.lug_holes, 0.0, 0.0)
    assert q.dP == 0 and q.dtheta == 0
    d = np.array([3e-5, -4e-5, 1.2e-4])
    q = docking_metrics.docking_quality(make_T(p=d), f.attitude, f.evaluation, f.lug_holes, 0.0, 0.0)
    assert q.dP_A == pytest.approx(np.linalg.norm(d), rel=1e-12)
    assert q.dP == pytest.approx(np.linalg.norm(d), rel=1e-12)
    assert q.deviation == pytest.approx(np.linalg.norm(d), rel=1e-12)   # a translation moves every point alike
    a = 1e-4
    for axis, name, sign in (("x", "d_lambda", 1), ("y", "d_eta", -1), ("z", "d_chi", -1)):
        T = make_T(Rotation.from_euler(axis, a).as_matrix())
        q = docking_metrics.docking_quality(T, f.attitude, f.evaluation, f.lug_holes, 2e-5, -1e-5)
        assert getattr(q, name) == pytest.approx(sign * a, rel=1e-9)
        others = {"d_lambda", "d_eta", "d_chi"} - {name}
        assert all(abs(getattr(q, o)) < 1e-12 for o in others)
        assert q.dtheta == pytest.approx(np.sqrt((a ** 2 + 2e-5 ** 2 + 1e-5 ** 2) / 5), rel=1e-9)
        # Fig. 10's range: the point furthest from the rotation axis moves furthest
        pts = np.vstack([f.attitude, f.evaluation, f.lug_holes])
        k = "xyz".index(axis)
        lever = np.max(np.linalg.norm(np.delete(pts, k, axis=1), axis=1))
        assert q.deviation == pytest.approx(2 * lever * np.sin(a / 2), rel=1e-9)


# --- leg increments -------------------------------------------------------------------

def test_leg_increments_reach_the_new_pose(default_scenario):
    from twin.cell.layout import build_layout
    from twin.kernel.hexapod_geometry import forward_kinematics, leg_lengths

    geo = build_layout(default_scenario, np.random.default_rng(0)).hexapod_nominal
    T0 = geo.T_base_home
    T1 = T0 @ make_T(Rotation.from_euler("xyz", [1e-3, -2e-3, 5e-4]).as_matrix(), [1e-3, 2e-3, -1e-3])
    K = legs.leg_increments(geo, T0, T1)
    poses = legs.compensation_poses(T0, T1, 5)
    assert len(poses) == 5 and max(pose_error(T1, poses[-1])) < 1e-15
    L = np.array([leg_lengths(geo, T) for T in poses])
    assert np.allclose(L[-1], leg_lengths(geo, T0) + K, atol=1e-12)
    T_fk = forward_kinematics(geo, L[-1], T_guess=T0)
    assert max(pose_error(T1, T_fk)) < 1e-9
    # stepping the pose is the paper's L + (b/B)·K to first order: for this 2.4 mm / 0.13°
    # move (far larger than a local compensation) the legs of the intermediate steps are
    # within 2 µm of the paper's, and not equal to them (second-order terms of the IK)
    paper = leg_lengths(geo, T0)[None] + np.arange(1, 6)[:, None] / 5 * K[None]
    dev = np.abs(L - paper).max()
    assert 1e-9 < dev < 2e-6, dev
    with pytest.raises(SolverError):
        legs.compensation_poses(T0, T1, 0)


def test_pose_vector_is_extrinsic_xyz():
    """The paper's eq. 4–5: R = Rz(εz) Ry(εy) Rx(εx), built here from elementary matrices."""
    from twin.kernel.transforms import T_from_pose_vector, pose_vector_from_T

    rng = np.random.default_rng(13)
    for _ in range(50):
        v = np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-1.5, 1.5, 3)])
        ex, ey, ez = v[3:]
        Rx = np.array([[1, 0, 0], [0, np.cos(ex), -np.sin(ex)], [0, np.sin(ex), np.cos(ex)]])
        Ry = np.array([[np.cos(ey), 0, np.sin(ey)], [0, 1, 0], [-np.sin(ey), 0, np.cos(ey)]])
        Rz = np.array([[np.cos(ez), -np.sin(ez), 0], [np.sin(ez), np.cos(ez), 0], [0, 0, 1]])
        T = T_from_pose_vector(v)
        assert np.allclose(T[:3, :3], Rz @ Ry @ Rx, atol=1e-14)
        assert np.allclose(pose_vector_from_T(T), v, atol=1e-12)


def test_plunger_contact_points_lie_on_a_known_face_and_give_its_angles_back():
    """Readings of plungers on a tilted face (α = 0.02°, γ = −0.015°, 0.1 mm out) → contact
    points on that plane → the face's angles and offset, from design mounts only."""
    alpha, gamma, offset = np.radians(0.02), np.radians(-0.015), 1e-4
    n = np.array([-np.sin(gamma) * np.cos(alpha), np.cos(gamma) * np.cos(alpha), np.sin(alpha)])
    r = 0.032
    mounts = np.array([[r * np.cos(a), -0.045, r * np.sin(a)] for a in np.pi / 4 + np.arange(4) * np.pi / 2])
    reach = 0.02
    # the face passes through (0, offset, 0) with normal n: the plunger along +y from each
    # mount touches it where n·(m + (reach + q) ŷ − (0, offset, 0)) = 0
    q = (offset * n[1] - mounts @ n) / n[1] - reach
    pts = plane_angles.contact_points(mounts, np.array([0.0, 1.0, 0.0]), reach, q)
    assert np.allclose((pts - [0.0, offset, 0.0]) @ n, 0.0, atol=1e-15)
    f = plane_angles.face_angles(pts)
    assert abs(f.alpha - alpha) < 1e-12 and abs(f.gamma - gamma) < 1e-12
    assert abs(f.offset - offset) < 1e-9


@pytest.mark.parametrize("axis, ratio", [(0, np.sqrt(2.5)), (1, np.sqrt(5.0)), (2, np.sqrt(2.5))])
def test_the_papers_angle_error_understates_a_rigid_rotation(axis, ratio):
    """Δθ (eq. 22) weights five angles equally; a rotation about a principal axis shows in two
    of them (one, about the chord), so |θ| / Δθ is √(5/2) or √5: the 1.6–2.2× of issue 13."""
    from twin.cell.layout import feature_points
    from twin.scenario import load_scenario
    from twin.kernel.transforms import rotvec_to_matrix

    f = feature_points(load_scenario(ROOT / "scenarios" / "fork_lug_docking.toml"))
    w = np.zeros(3)
    w[axis] = np.radians(0.01)
    R = rotvec_to_matrix(w)
    q = docking_metrics.docking_quality(make_T(R), f.attitude, f.evaluation, f.lug_holes, *plane_angles.normal_angles(R))
    assert q.rotation == pytest.approx(np.radians(0.01), rel=1e-9)
    assert q.rotation / q.dtheta == pytest.approx(ratio, rel=1e-3)


def test_registration_finds_the_consistent_subset_where_half_the_points_are_wrong():
    """Issue 41: with no σ, a fit where several of few points are wrong must still find the
    largest subset that agrees with one motion. Least median of squares broke down at half
    (the docking paper's Table 1, 3 of 6 wrong, fitted at 45.5 mm with none named). Planted:
    6–9 points at 1 µm noise, ⌊n/2⌋ − 0 … 1 of them moved 5–200 mm in one coordinate."""
    rng = np.random.default_rng(41)
    for case in range(30):
        n = int(rng.integers(6, 10))
        a = rng.uniform(-0.6, 0.6, (n, 3))
        T = _random_T(rng)
        b = transform_points(T, a) + rng.normal(0, 1e-6, a.shape)
        bad = rng.choice(n, n // 2 - int(rng.integers(0, 2)), replace=False)
        for i in bad:
            b[i, rng.integers(3)] += rng.choice([-1, 1]) * rng.uniform(5e-3, 0.2)
        result = registration.robust_fit(a, b)
        assert sorted(result.gross_errors.tolist()) == sorted(bad.tolist()), f"case {case}"
        dp, _ = pose_error(T, make_T(result.fit.R, result.fit.t))
        assert dp < 20e-6


def test_the_consensus_keeps_every_clean_point_without_a_sigma():
    """Two-sided: with no σ and no gross error the consensus is every point (it is not a
    tighter-than-the-noise subset), over 200 clean sets of 5–12 points."""
    rng = np.random.default_rng(42)
    dropped = 0
    for _ in range(200):
        n = int(rng.integers(5, 13))
        a = rng.uniform(-2, 2, (n, 3))
        b = transform_points(_random_T(rng), a) + rng.normal(0, 20e-6, a.shape)
        dropped += int((~registration.consensus(a, b)).sum())
    assert dropped == 0


def test_slips_name_a_lost_sign_and_a_misread_digit_and_nothing_else():
    """A gross error explained by one reading of one coordinate: a lost minus sign on the TO
    side, one digit misread on the FROM side; a point moved off in all three coordinates is
    explained by none."""
    from twin.solvers.slips import decimals, find_slips

    rng = np.random.default_rng(43)
    a_mm = np.round(rng.uniform(-900, 900, (8, 3)), 3)
    T = _random_T(rng)
    b_mm = np.round(transform_points(T, a_mm * 1e-3) * 1e3, 3)
    b_mm[1, 2] = -b_mm[1, 2]                      # the sign lost in print
    true_digit = a_mm[4, 0]
    text = f"{abs(true_digit):.3f}"
    k = next(i for i, c in enumerate(text) if c.isdigit() and c not in "07")   # a misread: 3 → 8 etc.
    slipped = float(text[:k] + ("7" if text[k] != "7" else "1") + text[k + 1:]) * np.sign(true_digit)
    a_mm[4, 0] = slipped
    b_mm[6] += [3.0, -4.0, 5.0]                    # no single slip
    a, b = a_mm * 1e-3, b_mm * 1e-3
    result = registration.robust_fit(a, b)
    assert sorted(result.gross_errors.tolist()) == [1, 4, 6]
    d_from, d_to = decimals(a_mm), decimals(b_mm)
    assert (d_from, d_to) == (3, 3)
    s1 = find_slips(a, b, 1, result.fit, result.threshold, d_from, d_to)
    assert (s1[0].side, s1[0].axis, s1[0].kind) == ("to", "z", "sign")
    assert s1[0].reads_mm == pytest.approx(-b_mm[1, 2])
    s4 = find_slips(a, b, 4, result.fit, result.threshold, d_from, d_to)
    assert (s4[0].side, s4[0].axis, s4[0].kind) == ("from", "x", "digit")
    assert s4[0].reads_mm == pytest.approx(true_digit)
    assert find_slips(a, b, 6, result.fit, result.threshold, d_from, d_to) == []
