"""The docking chain linearised, from the design alone (issue 25): every error source the joint
model holds (`joint_model`: the instruments' noise, the transmitters' calibration and field,
the receivers' nests, the lugs and forks as machined, the cameras' calibration, the thermal
scale), through the local stage's estimator and the move it commands, to what an engineer
signs off — each lug in its fork, the key characteristics — and to the best these parts
allow (`floor`'s hole-on-hole fit), each as a linear map of the sources' whitened draws.

- The world: the model's own forward (`joint_model.Problem`) at the docked design pose, so the
  observations of a source's draw are the model's, exact.
- The estimator: any function of the observations (the paper's pipeline, the joint
  adjustment), differentiated by finite differences, as `joint.propagated_covariance` does.
- The docking: the stage moves the part by the inverse of its estimate, so the part ends at
  E = Ê⁻¹ (the truth at the target; to first order the start does not matter). Its tolerance
  and the hexapod's last small move are left out (both ≤ 10 µm in the default).

The p95s are quantiles over a fixed set of draws of the linear maps (no simulation: a few
thousand matrix columns), so that an optimiser sees a deterministic, smooth objective."""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.solvers import floor, joints
from twin.solvers.joint import estimator_gain, observation_vector, observations_from
from twin.solvers.joint_model import Design, Observations, Problem, column_groups, jacobian
from twin.solvers.uncertainty import pose_exp
from twin.kernel.transforms import make_T, rotvec_from_matrix

#: Draws of the whitened sources the p95s are taken over (fixed: the same for every layout).
DRAWS = 4000
DRAW_SEED = 25


def nominal_observations(design: Design, seen: dict[str, dict[str, list[str]]], X: np.ndarray,
                         E: np.ndarray) -> Observations:
    """What every instrument reads with no error at (X, E): `seen` names, per body ("fixture",
    "part"), which transmitters see each receiver. The model's residual is (model − reading)/σ,
    so a reading of 0 gives the model's value back."""
    zero = {body: {r: {t: np.zeros(2) for t in txs} for r, txs in seen[body].items()} for body in ("fixture", "part")}
    nf = len(design.forks)
    obs = Observations(zero["fixture"], zero["part"], np.zeros((nf, 4)), np.zeros((nf, 2)))
    pb = Problem(obs, design, X, E)
    y, sig, _ = observation_vector(pb)
    r = pb.residuals(np.zeros(pb.n))[:pb.n_obs_rows]
    return observations_from(pb, y + sig * r)


@dataclasses.dataclass(frozen=True)
class Chain:
    """Linear maps of the whitened sources w (observations' noise, then the priors; ~N(0, I))."""

    final: np.ndarray      # (6, n_w): the part's pose error after the docking, ε = (ω, t) in the fixture frame
    lugs: np.ndarray       # (6 · forks, n_w): each lug's rotation vector and hole offset in its fork after it
    floor_move: np.ndarray  # (6, 6 · forks): the hole-on-hole fit's rigid move from the lugs' offsets
    lug_by_pose: np.ndarray  # (6 · forks, 6): how a rigid move of the part moves the lugs in their forks
    groups: dict[str, np.ndarray]  # each source group's columns of w
    lug: joints.LugGeometry
    observed: dict[str, list[float]]  # each instrument: the 1σ it alone gives each DOF of E (`observability`)


def linearise(estimator, design: Design, obs: Observations, X: np.ndarray, lug: joints.LugGeometry,
              requirement: joints.Requirement) -> Chain:
    """The chain at the docked design pose (E = I) for the estimator `estimator(obs) → E`."""
    E0 = np.eye(4)
    pb = Problem(obs, design, X, E0)
    A = pb.sparsity()
    J = jacobian(lambda Z: pb.residuals_batch(pb.full(Z)), A, column_groups(A))(np.zeros(int(pb.free.sum())))
    Jn = J[:pb.n_obs_rows, 12:] * pb.prior_sigma[pb.free_prior]     # the observations by each whitened prior
    y, sig, _ = observation_vector(pb)
    n_obs = len(y)
    estimate = (estimator_gain(estimator, pb, obs) * sig) @ np.hstack([np.eye(n_obs), Jn])   # ε of the estimate by w
    final = -estimate
    # the lugs in their forks by the part's pose and by every prior (finite differences of the model)
    free = np.flatnonzero(pb.free)
    h = 1e-7

    def offsets(x):
        R, c = pb.lugs_in_forks(x)
        return np.concatenate([np.r_[rotvec_from_matrix(Rk), ck] for Rk, ck in zip(R[0], c[0])])

    base = offsets(np.zeros((1, pb.n)))
    L = np.zeros((len(base), len(free)))
    for j, col in enumerate(free):
        x = np.zeros((1, pb.n))
        x[0, col] = h
        L[:, j] = (offsets(x) - base) / h
    L_pose, L_prior = L[:, 6:12], L[:, 12:] * pb.prior_sigma[pb.free_prior]
    lugs = L_pose @ final + np.hstack([np.zeros((len(base), n_obs)), L_prior])
    # each group's columns of w: the observations' rows are theirs, a prior's follow them
    cols = {g: (rows if rows.size and rows.max() < pb.n_obs_rows else rows - pb.n_obs_rows + n_obs)
            for g, rows in pb.groups().items() if rows.size}
    return Chain(final, lugs, _hole_on_hole_map(pb.origins, lug, requirement), L_pose, cols, lug,
                 observability(pb, J))


#: The degrees of freedom of E in the fixture's (= every fork's) axes, as `observability` names them.
DOFS = ("rotation about x", "rotation about y (β, the hole axis)", "rotation about z",
        "x (Δa)", "y (Δb, along the holes)", "z (Δc)")
#: A DOF an instrument leaves this uncertain (10 mm, 10 mrad) is one it does not observe.
UNSEEN = 1e-2


def observability(pb: Problem, J: np.ndarray) -> dict[str, list[float]]:
    """Which instrument observes which degree of freedom of the part's pose E, and how well:
    from the Jacobian of the joint model, each instrument's observations (the iGPS's of both
    bodies together: E is the part against the fixture) with every prior, so that its own
    systematic errors count (the field, the calibrations, the machining); the 1σ it alone gives
    each DOF of E, marginal over every other parameter [rad, m], the translations at the lug
    holes' centroid; ∞ where it does not see it."""
    groups = pb.groups()
    priors = np.arange(pb.n_obs_rows, J.shape[0])
    sets = {"iGPS": np.r_[groups["iGPS angles, fixture"], groups["iGPS angles, part"]],
            "plungers": groups["plungers"], "cameras": groups["cameras"]}
    # the translations at the lug holes' centroid, where the joints are (E's own origin is the
    # part's mounting face: a rotation's lever there would read as translation)
    p = pb.origins.mean(axis=0)
    A = np.eye(6)
    A[3:, :3] = -np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])
    out = {}
    for g, rows in sets.items():
        Js = J[np.r_[rows, priors]]
        info = Js.T @ Js
        info[np.arange(12), np.arange(12)] += 1e-8      # X and E otherwise free: a 10 km / 10⁴ rad prior
        cov = np.linalg.inv(info)[6:12, 6:12]
        sd = np.sqrt(np.diag(A @ cov @ A.T))
        out[g] = [float(v) if v < UNSEEN else float("inf") for v in sd]
    return out


def _hole_on_hole_map(origins: np.ndarray, lug: joints.LugGeometry, req: joints.Requirement) -> np.ndarray:
    """(6, 6 · forks): the rigid move ξ of `floor.hole_on_hole` from the lugs' offsets in their
    forks (linear: finite differences of the fit itself)."""
    T_forks = np.array([make_T(p=o) for o in origins])

    def fit(o):
        lugs = np.array([Tf @ pose_exp(o[6 * k:6 * k + 6]) for k, Tf in enumerate(T_forks)])
        s = floor.Setting(np.eye(4), lugs, T_forks, origins[:1], origins[:1], lug, req)
        return floor.hole_on_hole(s)[0]

    n = 6 * len(origins)
    h = 1e-6
    return np.array([fit(h * np.eye(n)[j]) / h for j in range(n)]).T


@dataclasses.dataclass(frozen=True)
class Predicted:
    """p95s [m] over the fixed draws: the docking's and the floor's."""

    worst_coaxiality: float
    floor_worst_coaxiality: float
    worst_kc: float
    floor_worst_kc: float
    coaxiality_per_fork: list[float]

    @property
    def coaxiality_above_floor(self) -> float:
        return self.worst_coaxiality - self.floor_worst_coaxiality


def coaxiality(o: np.ndarray, lug: joints.LugGeometry) -> np.ndarray:
    """(forks, draws) worst face coaxiality of each lug from its offsets o (6 · forks, draws)."""
    nf = o.shape[0] // 6
    out = []
    for k in range(nf):
        w, c = o[6 * k:6 * k + 3], o[6 * k + 3:6 * k + 6]
        n = np.array([-w[2], np.ones_like(w[0]), w[0]])       # R ŷ to first order
        out.append(np.max(joints.face_coaxiality(c, n, lug), axis=0))
    return np.array(out)


def kc_distances(eps: np.ndarray, kc: np.ndarray) -> np.ndarray:
    """(points, draws) |ω × p + t| of each key characteristic p (part frame) under pose errors ε (6, draws)."""
    w, t = eps[:3], eps[3:]
    return np.linalg.norm(np.cross(w.T[:, None, :], kc[None]) + t.T[:, None, :], axis=2).T


def by_group(ch: Chain, kc: np.ndarray, q: float = 0.95, draws: int = DRAWS) -> dict[str, Predicted]:
    """What limits the prediction: each source group alone on (the others' draws zero), as the
    oat budget's "alone" settings do in simulation."""
    out = {}
    for g, cols in ch.groups.items():
        keep = np.zeros(ch.final.shape[1], bool)
        keep[cols] = True
        out[g] = predict(ch, kc, q, draws, keep)
    return out


def predict(ch: Chain, kc: np.ndarray, q: float = 0.95, draws: int = DRAWS, keep: np.ndarray | None = None) -> Predicted:
    """The p95s of the worst joint's coaxiality and the worst KC, the docking's and the floor's
    (`keep`: only these sources' draws)."""
    W = np.random.default_rng(DRAW_SEED).standard_normal((ch.final.shape[1], draws))
    if keep is not None:
        W[~keep] = 0.0
    o = ch.lugs @ W
    xi = ch.floor_move @ o
    o_floor = o + ch.lug_by_pose @ xi
    eps = ch.final @ W
    coax, coax_floor = coaxiality(o, ch.lug), coaxiality(o_floor, ch.lug)
    kc_d, kc_floor = kc_distances(eps, kc).max(axis=0), kc_distances(eps + xi, kc).max(axis=0)
    p = 100.0 * q
    return Predicted(float(np.percentile(coax.max(axis=0), p)), float(np.percentile(coax_floor.max(axis=0), p)),
                     float(np.percentile(kc_d, p)), float(np.percentile(kc_floor, p)),
                     [float(v) for v in np.percentile(coax, p, axis=1)])
