"""The joint estimator's model (`joint`): its inputs — the design and calibration it may know, the
stated 1σ, the observations — and the whitened residuals of every observation and prior as a
function of the parameters, batched so that a whole finite-difference Jacobian is one call."""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.kernel import igps_field
from twin.kernel.errors import SolverError
from twin.solvers.rays import azimuth_elevation
from twin.kernel.transforms import make_T, rotvec_to_matrix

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
    field: float = 0.0         # each coefficient of a transmitter's systematic field (`twin.kernel.igps_field`) [rad]
    part_strain: float = 0.0   # the part's thermal scale − 1 (CTE × the shop's temperature band)
    fixture_strain: float = 0.0  # the fixture's


@dataclasses.dataclass(frozen=True)
class Design:
    """What the estimator may know: the calibrated transmitters, the CAD receivers and forks."""

    tx: dict[str, np.ndarray]                  # transmitter → calibrated T_world_tx
    receivers_fixture: dict[str, np.ndarray]   # P_F → CAD point, fixture frame
    receivers_part: dict[str, np.ndarray]      # P_A, P_R → CAD point, part frame
    forks: tuple[Fork, ...]
    sigmas: Sigmas
    fixture_anchor: np.ndarray | None = None   # the fixture grows about this point (fixture frame);
    # the part about its own origin (the mounting face). None: the forks' centroid
    elevation_limit: float = np.radians(30.0)   # the fan beams' ±E_max, for the field's basis [rad]


@dataclasses.dataclass(frozen=True)
class Observations:
    angles_fixture: dict[str, dict[str, np.ndarray]]   # receiver → {transmitter: (az, el)}, averaged
    angles_part: dict[str, dict[str, np.ndarray]]
    travel: np.ndarray                                 # (forks, 4)
    centre_px: np.ndarray                              # (forks, 2)


def exp(e: np.ndarray) -> np.ndarray:
    return make_T(rotvec_to_matrix(e[:3]), e[3:6])


def exp_batch(e: np.ndarray) -> np.ndarray:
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


class Problem:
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
        if not sigma_ok([s.travel, s.centre_px]):
            raise SolverError("the plungers' and the cameras' 1σ must be positive")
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
        if s.field:  # per transmitter: the azimuth's coefficients, then the elevation's
            blocks.append(("field", 2 * igps_field.SIZE, len(self.tx_names), [s.field] * (2 * igps_field.SIZE)))
        if s.mount:
            blocks.append(("mount", 3, len(self.rec_names), [s.mount] * 3))
        if s.feature_position or s.feature_angle:
            blocks.append(("feature", 6, nf, [s.feature_angle] * 3 + [s.feature_position] * 3))
        if s.cam_position or s.cam_angle or s.principal_px:
            blocks.append(("cam", 8, nf, [s.cam_angle] * 3 + [s.cam_position] * 3 + [s.principal_px] * 2))
        if s.part_strain or s.fixture_strain:
            blocks.append(("scale", 2, 1, [s.part_strain, s.fixture_strain]))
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
        self.row_scale = np.ones(self.n_obs_rows + int(self.free_prior.sum()))  # 1/√θ per row (variance components)
        self.T_tx = np.array([d.tx[t] for t in self.tx_names])
        self.origins = np.array([f.origin for f in d.forks])
        self.anchor = self.origins.mean(axis=0) if d.fixture_anchor is None else np.asarray(d.fixture_anchor, float)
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

    def rows_in_use(self) -> np.ndarray:
        """(rows,) bool: every residual row not left out (observations in use, and every prior)."""
        return np.r_[self.row_keep > 0, np.ones(len(self.row_scale) - self.n_obs_rows, bool)]

    def block(self, x: np.ndarray, name: str) -> np.ndarray | None:
        """A parameter block of a batch x (b, n): (b, items, size)."""
        if name not in self.slices:
            return None
        start, size, items = self.slices[name]
        return x[:, start:start + size * items].reshape(len(x), items, size)

    def obs_rows(self) -> list[np.ndarray]:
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
        X = self.X0 @ exp_batch(x[:, 0:6])
        E = self.E0 @ exp_batch(x[:, 6:12])
        # iGPS: each receiver in world, seen from each (calibrated, corrected) transmitter
        pts = np.broadcast_to(self.rec_pts, (b,) + self.rec_pts.shape)
        o, a = self.origins, self.anchor
        o_lug, o_fork = self._origins(x)
        grown = self._growth(x)
        if grown is not None:   # the part about its origin, the fixture about its anchor
            gp, gf = grown
            pts = np.where((self.rec_body == 1)[None, :, None], gp * pts, a + gf * (pts - a))
        mount = self.block(x, "mount")
        if mount is not None:
            pts = pts + mount
        T_body = np.stack([X, X @ E], axis=1)[:, self.rec_body]           # (b, receivers, 4, 4)
        w = np.einsum("bnij,bnj->bni", T_body[..., :3, :3], pts) + T_body[..., :3, 3]
        T_tx = np.broadcast_to(self.T_tx, (b,) + self.T_tx.shape)
        txd = self.block(x, "tx")
        if txd is not None:
            T_tx = T_tx @ exp_batch(txd.reshape(-1, 6)).reshape(T_tx.shape)
        i, j = self.pairs[:, 0], self.pairs[:, 1]
        T_j = T_tx[:, j]
        v = np.einsum("bnji,bnj->bni", T_j[..., :3, :3], w[:, i] - T_j[..., :3, 3])
        az, el = azimuth_elevation(v)
        field = self.block(x, "field")
        if field is not None:   # the transmitters' systematic field where each beam points
            coef = field.reshape(b, len(self.tx_names), 2, igps_field.SIZE)[:, j]      # (b, pairs, 2, SIZE)
            sys = np.einsum("bpk,bpak->bpa", igps_field.basis(az, el, self.d.elevation_limit), coef)
            az, el = az + sys[..., 0], el + sys[..., 1]
        daz = (az - self.ang[:, 0] + np.pi) % (2.0 * np.pi) - np.pi
        r_ang = np.stack([daz, el - self.ang[:, 1]], axis=-1) / self.ang_sigma[:, None]
        # per fork: the lug in its fork, the plungers' travel to its far face and the camera's
        # near hole centre
        nf = len(o)
        R, c = self._lugs_in_forks(x, E, o_lug, o_fork)
        cam = self.block(x, "cam")
        n = R[..., 1]                                          # R @ AXIS
        reach = ((np.sum(n * c, axis=-1) - self.half)[..., None]
                 - np.einsum("kmj,bkj->bkm", self.mounts, n)) / n[..., 1:2]
        r_pl = (reach - self.zero_reach[:, None] - self.travel) / s.travel
        T_fc = np.broadcast_to(self.T_fc, (b,) + self.T_fc.shape)
        K = np.broadcast_to(self.Ks, (b,) + self.Ks.shape)
        if cam is not None:
            T_fc = T_fc @ exp_batch(cam[..., :6].reshape(-1, 6)).reshape(b, nf, 4, 4)
            K = K.copy()
            K[..., 0, 2] += cam[..., 6]
            K[..., 1, 2] += cam[..., 7]
        near = o_fork + c + self.half[:, None] * n
        q = np.einsum("bkji,bkj->bki", T_fc[..., :3, :3], near - T_fc[..., :3, 3])
        uvw = np.einsum("bkij,bkj->bki", K, q)
        r_cam = (uvw[..., :2] / uvw[..., 2:3] - self.centre) / s.centre_px
        r = np.concatenate([r_ang.reshape(b, -1), r_pl.reshape(b, -1), r_cam.reshape(b, -1)], axis=1) * self.row_keep
        prior = x[:, self.prior_start:][:, self.free_prior] / self.prior_sigma[self.free_prior]
        return np.concatenate([r, prior], axis=1) * self.row_scale

    def _lugs_in_forks(self, x, E, o_lug, o_fork) -> tuple[np.ndarray, np.ndarray]:
        """Each lug's pose in its fork, (b, forks, 3, 3) and (b, forks, 3): E moved to the fork's
        origin, then the as-machined deviation."""
        b, nf = len(x), len(self.origins)
        R_E, t_E = E[:, :3, :3], E[:, :3, 3]
        R = np.broadcast_to(R_E[:, None], (b, nf, 3, 3))
        c = np.einsum("bij,bkj->bki", R_E, o_lug) + t_E[:, None] - o_fork
        feat = self.block(x, "feature")
        if feat is not None:
            D = exp_batch(feat.reshape(-1, 6)).reshape(b, nf, 4, 4)
            c = c + np.einsum("bkij,bkj->bki", R, D[..., :3, 3])
            R = R @ D[..., :3, :3]
        return R, c

    def _growth(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """The part's and the fixture's thermal scale, (b, 1, 1) each, or None without the prior."""
        scale = self.block(x, "scale")
        if scale is None:
            return None
        return 1.0 + scale[:, 0, 0, None, None], 1.0 + scale[:, 0, 1, None, None]

    def _origins(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Each lug's hole centre on the grown part and each fork's on the grown fixture, (b, forks, 3)."""
        o = self.origins
        grown = self._growth(x)
        if grown is None:
            o = np.broadcast_to(o, (len(x),) + o.shape)
            return o, o
        gp, gf = grown
        return gp * o, self.anchor + gf * (o - self.anchor)

    def lugs_in_forks(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """What the joints truly are for a batch of parameter vectors (b, n) as this model holds
        the world: each lug's rotation and hole-centre offset in its fork (fork axes)."""
        return self._lugs_in_forks(x, self.E0 @ exp_batch(x[:, 6:12]), *self._origins(x))

    #: Each prior block's name as a group of the adjustment (and of its covariance's split).
    PRIOR_GROUPS = {"tx": "transmitter calibration", "field": "iGPS systematic field", "mount": "receiver nests",
                    "feature": "lug-in-fork machining", "cam": "camera calibration", "scale": "thermal scale"}

    def groups(self, per_transmitter: bool = False) -> dict[str, np.ndarray]:
        """The residual rows of each observation group and each prior block: the iGPS angles per
        body (or, `per_transmitter`, per transmitter), the plungers, the cameras."""
        npairs, nf = len(self.pairs), len(self.d.forks)
        if per_transmitter:
            tx = np.repeat(self.pairs[:, 1], 2)
            out = {f"iGPS angles, {t}": np.flatnonzero(tx == j) for j, t in enumerate(self.tx_names)}
        else:
            body = np.repeat(self.rec_body[self.pairs[:, 0]], 2)
            out = {"iGPS angles, fixture": np.flatnonzero(body == 0), "iGPS angles, part": np.flatnonzero(body == 1)}
        out["plungers"] = 2 * npairs + np.arange(4 * nf)
        out["cameras"] = 2 * npairs + 4 * nf + np.arange(2 * nf)
        row = self.n_obs_rows
        for name, (start, size, items) in self.slices.items():
            if name in self.PRIOR_GROUPS:
                n = int(self.free_prior[start - 12:start - 12 + size * items].sum())
                out[self.PRIOR_GROUPS[name]] = row + np.arange(n)
                row += n
        return out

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
        if "scale" in self.slices:                          # the growth moves every feature
            st = self.slices["scale"][0]
            A[:self.n_obs_rows, st:st + 2] = True
        for name, idx, size in (("tx", self.pairs[:, 1], 6), ("mount", self.pairs[:, 0], 3),
                                ("field", self.pairs[:, 1], 2 * igps_field.SIZE)):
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


def column_groups(A: np.ndarray) -> list[np.ndarray]:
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


def jacobian(fun_batch, A: np.ndarray, groups: list[np.ndarray], step: float = 1e-7):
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

