"""The joint estimator (issue 14): one weighted nonlinear least-squares adjustment over every raw
observation of the docking's local measurement, where the paper's pipeline (SPEC §4.4–4.6) runs
sequential weighted averages, each stage discarding the others' information.

Observations, each with its stated 1σ:
- the averaged iGPS azimuth and elevation of every receiver-transmitter pair, on the fixed
  fixture (P_F) and on the part (P_A, P_R);
- every plunger's averaged travel;
- every measurement camera's hole centre in the (undistorted) image.

Parameters: the fixture's pose in the iGPS world X and the part's pose in the fixture E (what
the docking wants), and nuisance parameters with zero-mean priors at their calibrated values,
their 1σ the calibration's or the drawing's:
- each transmitter's calibrated pose (a residual about the rotor: shared by every receiver it
  sees, so the angles' errors correlate);
- each receiver's optical centre against its CAD point (its nest);
- each lug-in-fork's as-machined deviation (the fork's bores and faces and the lug's hole
  and faces, combined: the local sensors see only the lug relative to its fork);
- each measurement camera's hand-eye pose and principal point.

The forward models are the design's, as the paper's pipeline uses them: the part rigid, at
its CAD shape. Blunders: iterative data snooping (Baarda): the observation with the largest
w-test beyond `BLUNDER` is named and left out, and the adjustment repeated. (A robust loss was
tried first: soft-L1 cannot say which of a fork's four plungers is wrong — they fit one plane
with a single redundancy, so a chip under one tip shows on all four alike; the w-test, through
the priors that break that symmetry, can.) The final Jacobian gives the covariance
Σ = (JᵀJ)⁻¹ of the whitened problem.

The error convention is `uncertainty`'s: E_true = E·exp(ε), ε = (rotation vector, translation)."""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.optimize import least_squares

from twin.errors import SolverError
from twin.solvers.rays import azimuth_elevation
from twin.transforms import inv_T, make_T, rotvec_to_matrix

#: An observation whose w-test exceeds this is a blunder (1-D: p = 6e-7; 2-D: χ²₂ > 25, p = 4e-6,
#: so that over ~150 tests a run names a good observation about once in a thousand).
BLUNDER = 5.0
#: Data snooping stops after this many blunders: beyond, the observations are not worth a pose.
MAX_BLUNDERS = 10
#: The plungers' measuring axis, fork frame (the hole axis).
AXIS = np.array([0.0, 1.0, 0.0])


@dataclasses.dataclass(frozen=True)
class Fork:
    """One fork and its local instruments, as designed and calibrated (fork axes = fixture axes)."""

    origin: np.ndarray         # the fork's hole centre in the fixture frame (= the lug's in the part at E = I)
    mounts: np.ndarray         # (4, 3) plunger mounts, fork frame; each measures along +y
    zero_reach: float          # tip front from the mount at reading 0 [m]
    half_thickness: float      # the lug's [m]
    K: np.ndarray              # the measurement camera's calibrated intrinsics (undistorted image)
    T_fixture_cam: np.ndarray  # its calibrated pose in the fixture frame (hand-eye, against the fork)


@dataclasses.dataclass(frozen=True)
class Sigmas:
    """1σ of every observation and prior (SI; pixels for the image). 0 switches a prior off
    (the parameter is then held at its calibrated value)."""

    angle_fixture: float       # an averaged angle of a fixture receiver [rad]
    angle_part: float          # of a part receiver [rad]
    travel: float              # an averaged plunger reading [m]
    centre_px: float           # a hole centre in the image, per axis [px]
    tx_position: float         # a transmitter's calibrated position, per axis [m]
    tx_angle: float            # its orientation, per axis [rad]
    mount: float               # a receiver's optical centre against CAD, per axis [m]
    feature_position: float    # a lug relative to its fork as machined, per axis [m]
    feature_angle: float       # [rad]
    cam_position: float        # a camera's hand-eye position, per axis [m]
    cam_angle: float           # [rad]
    principal_px: float        # its principal point, per axis [px]


@dataclasses.dataclass(frozen=True)
class Design:
    """What the estimator may know: the calibrated transmitters, the CAD receivers and forks."""

    tx: dict[str, np.ndarray]                  # transmitter → calibrated T_world_tx
    receivers_fixture: dict[str, np.ndarray]   # P_F → CAD point, fixture frame
    receivers_part: dict[str, np.ndarray]      # P_A, P_R → CAD point, part frame
    forks: tuple[Fork, ...]
    sigmas: Sigmas


@dataclasses.dataclass(frozen=True)
class Observations:
    angles_fixture: dict[str, dict[str, np.ndarray]]   # receiver → {transmitter: (az, el)}, averaged
    angles_part: dict[str, dict[str, np.ndarray]]
    travel: np.ndarray                                 # (forks, 4)
    centre_px: np.ndarray                              # (forks, 2)


@dataclasses.dataclass(frozen=True)
class Result:
    T_world_fixture: np.ndarray
    E: np.ndarray                  # the part in the fixture frame
    cov: np.ndarray                # (6, 6) of E's error ε
    blunders: list[str]            # the observations named and left out
    chi2_per_dof: float            # of the final pass (≈ 1 when the stated σ are right)
    iterations: int


def _exp(e: np.ndarray) -> np.ndarray:
    return make_T(rotvec_to_matrix(e[:3]), e[3:6])


def _exp_batch(e: np.ndarray) -> np.ndarray:
    """(n, 4, 4) transforms of (n, ≥ 6) small-pose vectors (rotation vector, translation): Rodrigues,
    with sin θ/θ and (1 − cos θ)/θ² as sinc, exact at θ = 0."""
    w = e[:, :3]
    theta = np.sqrt(np.sum(w * w, axis=1))[:, None, None]
    Wx = np.zeros((len(e), 3, 3))
    Wx[:, 0, 1], Wx[:, 0, 2], Wx[:, 1, 2] = -w[:, 2], w[:, 1], -w[:, 0]
    Wx -= np.transpose(Wx, (0, 2, 1))
    T = np.zeros((len(e), 4, 4))
    T[:, :3, :3] = np.eye(3) + np.sinc(theta / np.pi) * Wx + 0.5 * np.sinc(theta / (2.0 * np.pi)) ** 2 * (Wx @ Wx)
    T[:, :3, 3] = e[:, 3:6]
    T[:, 3, 3] = 1.0
    return T


class _Problem:
    """The whitened residual vector and its sparsity, for one set of observations."""

    def __init__(self, obs: Observations, d: Design, X0: np.ndarray, E0: np.ndarray):
        s = d.sigmas
        self.d, self.X0, self.E0 = d, X0, E0
        self.tx_names = list(d.tx)
        self.rec_names, rec_pts, rec_body = [], [], []   # body 0 fixture, 1 part
        pairs, labels, ang, sig = [], [], [], []
        for body, (angles, design, sigma) in enumerate(((obs.angles_fixture, d.receivers_fixture, s.angle_fixture),
                                                        (obs.angles_part, d.receivers_part, s.angle_part))):
            for name, seen in angles.items():
                if name not in design or len(seen) < 2:
                    continue
                i = len(self.rec_names)
                self.rec_names.append(name)
                rec_pts.append(design[name])
                rec_body.append(body)
                for t, ae in seen.items():
                    pairs.append((i, self.tx_names.index(t)))
                    labels.append(f"iGPS {name} / {t}")
                    ang.append(ae)
                    sig.append(sigma)
        if not sigma_ok(sig):
            raise SolverError("the iGPS angles need a positive 1σ")
        self.rec_pts, self.rec_body = np.array(rec_pts).reshape(-1, 3), np.array(rec_body, int)
        self.pairs = np.array(pairs, int).reshape(-1, 2)
        self.ang, self.ang_sigma = np.array(ang).reshape(-1, 2), np.array(sig)
        self.travel = np.asarray(obs.travel, float)
        self.centre = np.asarray(obs.centre_px, float)
        self.labels = (labels + [f"plunger {k + 1}.{j + 1}" for k in range(len(d.forks)) for j in range(4)]
                       + [f"camera {k + 1}" for k in range(len(d.forks))])
        # the parameter blocks: (name, size per item, items, prior 1σ per component or None)
        nf = len(d.forks)
        blocks = [("X", 6, 1, None), ("E", 6, 1, None)]
        if s.tx_position or s.tx_angle:
            blocks.append(("tx", 6, len(self.tx_names), [s.tx_angle] * 3 + [s.tx_position] * 3))
        if s.mount:
            blocks.append(("mount", 3, len(self.rec_names), [s.mount] * 3))
        if s.feature_position or s.feature_angle:
            blocks.append(("feature", 6, nf, [s.feature_angle] * 3 + [s.feature_position] * 3))
        if s.cam_position or s.cam_angle or s.principal_px:
            blocks.append(("cam", 8, nf, [s.cam_angle] * 3 + [s.cam_position] * 3 + [s.principal_px] * 2))
        self.slices, start, prior_sigma = {}, 0, []
        for name, size, items, ps in blocks:
            self.slices[name] = (start, size, items)
            if ps is not None:
                prior_sigma += list(ps) * items
            start += size * items
        self.n = start
        self.prior_sigma = np.array(prior_sigma)
        self.prior_start = 12
        self.free_prior = self.prior_sigma > 0
        self.free = np.r_[np.ones(12, bool), self.free_prior]
        self.n_obs_rows = 2 * len(self.pairs) + 4 * nf + 2 * nf
        self.set_weights(np.ones(len(self.labels)))
        self.T_tx = np.array([d.tx[t] for t in self.tx_names])
        self.origins = np.array([f.origin for f in d.forks])
        self.mounts = np.array([f.mounts for f in d.forks])
        self.half = np.array([f.half_thickness for f in d.forks])
        self.zero_reach = np.array([f.zero_reach for f in d.forks])
        self.T_fc = np.array([f.T_fixture_cam for f in d.forks])
        self.Ks = np.array([f.K for f in d.forks])

    def set_weights(self, weights: np.ndarray) -> None:
        """Per labelled observation: 1 in use, 0 left out, between: a robust pass's weight."""
        self.weights = np.asarray(weights, float)
        self.row_keep = np.concatenate([np.repeat(self.weights[:len(self.pairs)], 2),
                                        self.weights[len(self.pairs):len(self.pairs) + 4 * len(self.d.forks)],
                                        np.repeat(self.weights[len(self.pairs) + 4 * len(self.d.forks):], 2)])

    def block(self, x: np.ndarray, name: str) -> np.ndarray | None:
        """A parameter block of a batch x (b, n): (b, items, size)."""
        if name not in self.slices:
            return None
        start, size, items = self.slices[name]
        return x[:, start:start + size * items].reshape(len(x), items, size)

    def _obs_rows(self) -> list[np.ndarray]:
        """The residual rows of each labelled observation (2 per angle pair, 1 per plunger, 2 per camera)."""
        rows, r = [], 0
        for lab in self.labels:
            n = 1 if lab.startswith("plunger") else 2
            rows.append(np.arange(r, r + n))
            r += n
        return rows

    def residuals(self, x: np.ndarray) -> np.ndarray:
        return self.residuals_batch(x[None])[0]

    def residuals_batch(self, x: np.ndarray) -> np.ndarray:
        """Whitened residuals (b, rows) of a batch of parameter vectors (b, n): one call for a
        whole finite-difference Jacobian."""
        s, b = self.d.sigmas, len(x)
        X = self.X0 @ _exp_batch(x[:, 0:6])
        E = self.E0 @ _exp_batch(x[:, 6:12])
        # iGPS: each receiver in world, seen from each (calibrated, corrected) transmitter
        pts = np.broadcast_to(self.rec_pts, (b,) + self.rec_pts.shape)
        mount = self.block(x, "mount")
        if mount is not None:
            pts = pts + mount
        T_body = np.stack([X, X @ E], axis=1)[:, self.rec_body]           # (b, receivers, 4, 4)
        w = np.einsum("bnij,bnj->bni", T_body[..., :3, :3], pts) + T_body[..., :3, 3]
        T_tx = np.broadcast_to(self.T_tx, (b,) + self.T_tx.shape)
        txd = self.block(x, "tx")
        if txd is not None:
            T_tx = T_tx @ _exp_batch(txd.reshape(-1, 6)).reshape(T_tx.shape)
        i, j = self.pairs[:, 0], self.pairs[:, 1]
        T_j = T_tx[:, j]
        v = np.einsum("bnji,bnj->bni", T_j[..., :3, :3], w[:, i] - T_j[..., :3, 3])
        az, el = azimuth_elevation(v)
        daz = (az - self.ang[:, 0] + np.pi) % (2.0 * np.pi) - np.pi
        r_ang = np.stack([daz, el - self.ang[:, 1]], axis=-1) / self.ang_sigma[:, None]
        # per fork: the lug in its fork (E moved to the fork's origin, then the as-machined
        # deviation), the plungers' travel to its far face and the camera's near hole centre
        o, nf = self.origins, len(self.origins)
        R_E, t_E = E[:, :3, :3], E[:, :3, 3]
        R = np.broadcast_to(R_E[:, None], (b, nf, 3, 3))
        c = np.einsum("bij,kj->bki", R_E, o) + t_E[:, None] - o
        feat, cam = self.block(x, "feature"), self.block(x, "cam")
        if feat is not None:
            D = _exp_batch(feat.reshape(-1, 6)).reshape(b, nf, 4, 4)
            c = c + np.einsum("bkij,bkj->bki", R, D[..., :3, 3])
            R = R @ D[..., :3, :3]
        n = R[..., 1]                                          # R @ AXIS
        reach = ((np.sum(n * c, axis=-1) - self.half)[..., None]
                 - np.einsum("kmj,bkj->bkm", self.mounts, n)) / n[..., 1:2]
        r_pl = (reach - self.zero_reach[:, None] - self.travel) / s.travel
        T_fc = np.broadcast_to(self.T_fc, (b,) + self.T_fc.shape)
        K = np.broadcast_to(self.Ks, (b,) + self.Ks.shape)
        if cam is not None:
            T_fc = T_fc @ _exp_batch(cam[..., :6].reshape(-1, 6)).reshape(b, nf, 4, 4)
            K = K.copy()
            K[..., 0, 2] += cam[..., 6]
            K[..., 1, 2] += cam[..., 7]
        near = o + c + self.half[:, None] * n
        q = np.einsum("bkji,bkj->bki", T_fc[..., :3, :3], near - T_fc[..., :3, 3])
        uvw = np.einsum("bkij,bkj->bki", K, q)
        r_cam = (uvw[..., :2] / uvw[..., 2:3] - self.centre) / s.centre_px
        r = np.concatenate([r_ang.reshape(b, -1), r_pl.reshape(b, -1), r_cam.reshape(b, -1)], axis=1) * self.row_keep
        prior = x[:, self.prior_start:][:, self.free_prior] / self.prior_sigma[self.free_prior]
        return np.concatenate([r, prior], axis=1)

    def full(self, z: np.ndarray) -> np.ndarray:
        """The whole parameter vector from the free ones (a component with a 0 prior is held)."""
        x = np.zeros(np.shape(z)[:-1] + (self.n,))
        x[..., self.free] = z
        return x

    def sparsity(self) -> np.ndarray:
        """Which free parameters each residual row depends on (bool): the column groups of the
        finite-difference Jacobian."""
        nf, npairs = len(self.d.forks), len(self.pairs)
        A = np.zeros((self.n_obs_rows + int(self.free_prior.sum()), self.n), bool)
        ang = np.arange(2 * npairs).reshape(npairs, 2)
        A[:2 * npairs, 0:6] = True                          # every receiver sees the fixture's pose
        part = np.repeat(self.rec_body[self.pairs[:, 0]] == 1, 2)
        A[:2 * npairs, 6:12] = part[:, None]                # the part's receivers see E
        A[2 * npairs:self.n_obs_rows, 6:12] = True          # the local sensors see only E
        for name, idx, size in (("tx", self.pairs[:, 1], 6), ("mount", self.pairs[:, 0], 3)):
            if name in self.slices:
                cols = self.slices[name][0] + size * idx[:, None] + np.arange(size)     # (pairs, size)
                A[ang[:, :, None], cols[:, None, :]] = True
        base = 2 * npairs
        for k in range(nf):
            pl = slice(base + 4 * k, base + 4 * k + 4)
            cm = slice(base + 4 * nf + 2 * k, base + 4 * nf + 2 * k + 2)
            if "feature" in self.slices:
                st = self.slices["feature"][0] + 6 * k
                A[pl, st:st + 6] = A[cm, st:st + 6] = True
            if "cam" in self.slices:
                st = self.slices["cam"][0] + 8 * k
                A[cm, st:st + 8] = True
        prior_cols = self.prior_start + np.flatnonzero(self.free_prior)
        A[self.n_obs_rows + np.arange(len(prior_cols)), prior_cols] = True
        return A[:, self.free]


def _column_groups(A: np.ndarray) -> list[np.ndarray]:
    """Columns of the sparsity pattern A that share no row, greedily: one finite difference
    moves a whole group at once (Curtis–Powell–Reid)."""
    groups, used = [], np.zeros((0, A.shape[0]), bool)
    for j in range(A.shape[1]):
        free = np.flatnonzero(~np.any(used & A[:, j], axis=1))
        if len(free):
            groups[free[0]].append(j)
            used[free[0]] |= A[:, j]
        else:
            groups.append([j])
            used = np.vstack([used, A[:, j]])
    return [np.array(g) for g in groups]


def _jacobian(fun_batch, A: np.ndarray, groups: list[np.ndarray], step: float = 1e-7):
    """The Jacobian of a batched residual function by forward differences, each column group
    moved at once and all groups evaluated in one batch."""
    owner = np.zeros(A.shape[1], int)
    for g, cols in enumerate(groups):
        owner[cols] = g
    rows, cols = np.nonzero(A)

    def jac(z: np.ndarray) -> np.ndarray:
        Z = np.repeat(z[None], len(groups) + 1, axis=0)
        for g, c in enumerate(groups, start=1):
            Z[g, c] += step
        F = fun_batch(Z)
        D = (F[1:] - F[0]) / step
        J = np.zeros((F.shape[1], len(z)))
        J[rows, cols] = D[owner[cols], rows]
        return J
    return jac


def sigma_ok(values) -> bool:
    v = np.asarray(values, float)
    return bool(np.all(np.isfinite(v)) and np.all(v > 0))


def solve(obs: Observations, design: Design, X0: np.ndarray, E0: np.ndarray) -> Result:
    """The adjustment from first guesses X0 (the fixture in the iGPS world) and E0 (the part in
    the fixture), e.g. the paper pipeline's. `SolverError` when it cannot be solved."""
    s = design.sigmas
    if not sigma_ok([s.travel, s.centre_px]):
        raise SolverError("the plungers' and the cameras' 1σ must be positive")
    pb = _Problem(obs, design, X0, E0)
    if len(pb.pairs) < 6:
        raise SolverError(f"too few iGPS observations for a joint solve: {len(pb.pairs)} receiver-transmitter pairs")
    A = pb.sparsity()
    fun = lambda z: pb.residuals(pb.full(z))  # noqa: E731
    jac = _jacobian(lambda Z: pb.residuals_batch(pb.full(Z)), A, _column_groups(A))
    # each parameter on the scale of its prior (the pose: 0.1 mrad, 0.1 mm)
    scale = np.r_[np.full(12, 1e-4), pb.prior_sigma[pb.free_prior]]
    rows = pb._obs_rows()
    nfev = 0

    def adjust(z):
        nonlocal nfev
        out = least_squares(fun, z, jac=jac, x_scale=scale, method="lm", xtol=1e-10, ftol=1e-10, gtol=1e-10,
                            max_nfev=200)
        nfev += out.nfev
        return out

    def w_tests(z, J):
        """Baarda's w-test of each observation in use: its residual normalised by its own
        redundancy (the block of I − H, H the hat matrix), √(rᵀ R⁻¹ r) — a blunder that the
        nuisance parameters half absorb still stands out."""
        r = fun(z)
        M = J @ np.linalg.inv(J.T @ J)
        w = np.zeros(len(rows))
        for g, rr in enumerate(rows):
            if pb.weights[g]:
                R = np.eye(len(rr)) - M[rr] @ J[rr].T
                w[g] = np.sqrt(max(float(r[rr] @ np.linalg.solve(R, r[rr])), 0.0))
        return w

    z = adjust(np.zeros(int(pb.free.sum()))).x
    blunders = []
    while True:
        J = jac(z)
        if np.linalg.matrix_rank(J.T @ J) < J.shape[1]:
            raise SolverError("the joint adjustment is singular: the observations do not fix the pose")
        w = w_tests(z, J)
        g = int(np.argmax(w))
        if w[g] <= BLUNDER or len(blunders) >= MAX_BLUNDERS:
            break
        # iterative data snooping: the worst observation out, the adjustment again
        blunders.append(pb.labels[g])
        weights = pb.weights.copy()
        weights[g] = 0.0
        pb.set_weights(weights)
        z = adjust(z).x
    if not np.all(np.isfinite(z)):
        raise SolverError("the joint adjustment diverged")
    cov_all = np.linalg.inv(J.T @ J)
    keep = pb.weights > 0
    r = fun(z)
    dof = max(int(np.sum([len(rr) for rr, k in zip(rows, keep) if k])) - 12, 1)  # each nuisance has its prior
    X = X0 @ _exp(z[0:6])
    E = E0 @ _exp(z[6:12])
    return Result(X, E, cov_all[6:12, 6:12], blunders, float(r @ r / dof), nfev)
