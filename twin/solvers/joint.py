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
- each measurement camera's hand-eye pose and principal point;
- the part's and the fixture's thermal scale (CTE × the shop's stated temperature band): the
  part grows about its mounting face, the fixture about its forks' centroid.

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

from twin.kernel.errors import SolverError
from twin.solvers import variance_components
from twin.solvers.joint_model import Design, Fork, Observations, Problem, Sigmas, column_groups, exp, jacobian
from twin.solvers.uncertainty import pose_log
from twin.kernel.transforms import inv_T

__all__ = ["Design", "Fork", "Observations", "Result", "Sigmas", "applied", "propagated_covariance", "solve"]

#: An observation whose w-test exceeds this is a blunder (1-D: p = 6e-7; 2-D: χ²₂ > 25, p = 4e-6,
#: so that over ~150 tests a run names a good observation about once in a thousand).
BLUNDER = 5.0
#: Data snooping stops after this many blunders: beyond, the observations are not worth a pose.
MAX_BLUNDERS = 10

@dataclasses.dataclass(frozen=True)
class Result:
    T_world_fixture: np.ndarray
    E: np.ndarray                  # the part in the fixture frame
    cov: np.ndarray                # (6, 6) of E's error ε
    blunders: list[str]            # the observations named and left out
    chi2_per_dof: float            # of the final pass (≈ 1 when the stated σ are right)
    iterations: int
    by_source: dict[str, np.ndarray]  # E's covariance split by source (they sum to `cov`)
    global_test: variance_components.GlobalTest   # of the model under the stated σ
    components: list[variance_components.Component] | None = None   # with `with_components`


def solve(obs: Observations, design: Design, X0: np.ndarray, E0: np.ndarray, with_components: bool = False) -> Result:
    """The adjustment from first guesses X0 (the fixture in the iGPS world) and E0 (the part in
    the fixture), e.g. the paper pipeline's. `with_components`: each group's variance factor
    estimated from the residuals (`variance_components`) and the weights and the prediction
    scaled by it. `SolverError` when it cannot be solved."""
    pb = Problem(obs, design, X0, E0)
    if len(pb.pairs) < 6:
        raise SolverError(f"too few iGPS observations for a joint solve: {len(pb.pairs)} receiver-transmitter pairs")
    A = pb.sparsity()
    fun = lambda z: pb.residuals(pb.full(z))
    jac = jacobian(lambda Z: pb.residuals_batch(pb.full(Z)), A, column_groups(A))
    # each parameter on the scale of its prior (the pose: 0.1 mrad, 0.1 mm)
    scale = np.r_[np.full(12, 1e-4), pb.prior_sigma[pb.free_prior]]
    rows = pb.obs_rows()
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

    def components(z):
        """Helmert's variance components at z, linearised under the stated σ (over the rows in
        use), applied to the weights, the adjustment again: twice, so that the factors are
        those of the re-weighted solution."""
        comps = []
        all_groups = pb.groups(per_transmitter=True)
        for _ in range(2):
            pb.row_scale[:] = 1.0
            keep = pb.rows_in_use()
            where = np.cumsum(keep) - 1
            groups = {g: where[rr[keep[rr]]] for g, rr in all_groups.items()}
            comps = variance_components.estimate(jac(z)[keep], fun(z)[keep], groups)
            pb.row_scale[:] = variance_components.row_scale(len(pb.row_scale), all_groups, applied(comps))
            z = adjust(z).x
        return z, comps

    z = adjust(np.zeros(int(pb.free.sum()))).x
    comps = None
    if with_components:
        z, comps = components(z)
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
    if with_components and blunders:   # the factors again without the blunders
        z, comps = components(z)
        J = jac(z)
    if not np.all(np.isfinite(z)):
        raise SolverError("the joint adjustment diverged")
    cov_all = np.linalg.inv(J.T @ J)
    scale = pb.row_scale.copy()
    pb.row_scale[:] = 1.0   # the global test of the model as stated
    test = variance_components.global_test(fun(z)[pb.rows_in_use()], J.shape[1])
    pb.row_scale[:] = scale
    r = fun(z)
    dof = max(int(np.sum([len(rr) for rr, k in zip(rows, pb.weights > 0) if k])) - 12, 1)  # each nuisance has its prior
    X = X0 @ exp(z[0:6])
    E = E0 @ exp(z[6:12])
    return Result(X, E, cov_all[6:12, 6:12], blunders, float(r @ r / dof), nfev, _by_source(pb, J, cov_all),
                  test, comps)


def applied(comps) -> dict[str, float]:
    """The factors the prediction takes: a separable group's estimate where it is worse than
    stated. A datasheet is a bound the cell's readings may raise but not lower: a factor below
    1 from a few dozen redundancies is as often chance as a better instrument."""
    return {c.name: max(c.factor, 1.0) for c in comps if c.separable}


def _by_source(pb: Problem, J: np.ndarray, cov_all: np.ndarray) -> dict[str, np.ndarray]:
    """E's covariance as the sum over sources of K_g K_gᵀ, K = Σ Jᵀ the estimate's gain on
    each whitened residual row: each instrument's observations, each prior block."""
    K = (cov_all @ J.T)[6:12]
    return {g: K[:, r] @ K[:, r].T for g, r in pb.groups().items()}


#: Finite-difference steps of an estimator's inputs: an angle [rad], a travel [m], a pixel.
STEPS = {"angle": 1e-7, "travel": 1e-8, "px": 1e-4}


def observation_vector(pb: Problem) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every observation as one vector in the residuals' order, its 1σ and its FD step."""
    nf = len(pb.d.forks)
    y = np.r_[pb.ang.ravel(), pb.travel.ravel(), pb.centre.ravel()]
    sig = np.r_[np.repeat(pb.ang_sigma, 2), np.full(4 * nf, pb.d.sigmas.travel), np.full(2 * nf, pb.d.sigmas.centre_px)]
    step = np.r_[np.full(2 * len(pb.pairs), STEPS["angle"]), np.full(4 * nf, STEPS["travel"]), np.full(2 * nf, STEPS["px"])]
    return y, sig, step


def observations_from(pb: Problem, y: np.ndarray) -> Observations:
    nf, npairs = len(pb.d.forks), len(pb.pairs)
    ang = y[:2 * npairs].reshape(npairs, 2)
    bodies: tuple[dict, dict] = ({}, {})
    for p, (i, j) in enumerate(pb.pairs):
        bodies[pb.rec_body[i]].setdefault(pb.rec_names[i], {})[pb.tx_names[j]] = ang[p]
    travel = y[2 * npairs:2 * npairs + 4 * nf].reshape(nf, 4)
    return Observations(bodies[0], bodies[1], travel, y[2 * npairs + 4 * nf:].reshape(nf, 2))


def estimator_gain(estimator, pb: Problem, obs: Observations) -> np.ndarray:
    """(6, observations): ∂ε/∂y of any estimator `estimator(observations) → E` at `obs`, ε its
    pose's change (E·exp(ε)), by finite differences of the estimator itself."""
    y, _, step = observation_vector(pb)
    iE0 = inv_T(estimator(obs))
    G = np.zeros((6, len(y)))
    for i in range(len(y)):
        yi = y.copy()
        yi[i] += step[i]
        G[:, i] = pose_log(iE0 @ estimator(observations_from(pb, yi))) / step[i]
    return G


def propagated_covariance(estimator, obs: Observations, design: Design, X: np.ndarray, E: np.ndarray) -> np.ndarray:
    """(6, 6) covariance of any estimator's error ε (E_true = E_est·exp(ε)) to first order —
    the paper's pipeline's, by linear propagation: its sensitivity to every observation (finite
    differences of `estimator(observations) → E` itself), applied to the observations' own noise
    and to every prior's deviation as this model carries it into the observations (at X, E)."""
    pb = Problem(obs, design, X, E)
    A = pb.sparsity()
    J = jacobian(lambda Z: pb.residuals_batch(pb.full(Z)), A, column_groups(A))(np.zeros(int(pb.free.sum())))
    Jn = J[:pb.n_obs_rows, 12:] * pb.prior_sigma[pb.free_prior]   # whitened, per prior 1σ
    y, sig, _ = observation_vector(pb)
    Gw = estimator_gain(estimator, pb, obs) * sig
    return Gw @ (np.eye(len(y)) + Jn @ Jn.T) @ Gw.T
