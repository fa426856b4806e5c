"""The best a part and a fixture allow (issue 23): two poses of the part, from given lug and
fork poses, against which a docking's achieved pose is measured.

- **hole on hole**: the pose whose three lug-hole axes fit the three fork-hole axes best, in
  least squares: each lug's axis at its two faces onto its fork's axis, each lug centred in
  its gap. What a perfect docking to these joints would leave at the key characteristics.
- **best KCs**: the pose that puts the key characteristics (points of the part) nearest their
  design positions, in least squares, while every joint still meets its requirement
  (`joints`); or none, when no pose meets every requirement.

Both act on the part as a rigid body: ξ = (ω, t), a small rotation vector and a translation
in the part's frame, moves it to T_world_part · exp(ξ) and every lug with it. Pure: the
caller gives the poses (for a report, the simulation's true ones).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.optimize import least_squares, minimize
from scipy.spatial.transform import Rotation

from twin.solvers import joints, plane_angles
from twin.kernel.transforms import inv_T, transform_points

#: The optimiser's variables: ξ in µrad and µm, so that both are O(1..100) at a docking's scale.
SCALE = 1e-6
#: The step of the best-KC fit's central differences, in those variables (1 nm, 1 nrad). SLSQP's
#: own forward differences, at √ε ≈ 1.5e-8 on objectives of 1e3–1e6 µm², lose ~1e-5 of a
#: gradient to round-off (ε·f/h) and end its line search short of the optimum (status 8): up to
#: 0.015 µm away at the worst KC, and elsewhere on another processor. Central ones at 1e-3 lose
#: ~1e-10 to round-off and ~1e-6 of the curvature's change to truncation.
FD_STEP = 1e-3


@dataclasses.dataclass(frozen=True)
class Setting:
    """What the floor is computed from [m]: the part's pose, each lug's and each fork's pose
    (world), the key characteristics (part frame, design) and where they belong (world)."""

    T_world_part: np.ndarray
    T_world_lugs: np.ndarray      # (3, 4, 4)
    T_world_forks: np.ndarray     # (3, 4, 4)
    kc_part: np.ndarray           # (n, 3) design points on the part
    kc_world: np.ndarray          # (n, 3) their design positions in the fixed part's frame, in world
    lug: joints.LugGeometry
    requirement: joints.Requirement


@dataclasses.dataclass(frozen=True)
class Pose:
    T_world_part: np.ndarray
    joints: list[dict]            # per lug: `joints.figures` and `joints.rate`
    kc: np.ndarray                # (n,) each KC's distance from its design position [m]

    @property
    def all_in(self) -> bool:
        return all(j["meets"] for j in self.joints)


def _moved(s: Setting, xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(T_world_part, (3, 4, 4) lug-in-fork poses) of the part moved by ξ [SI]."""
    T, T_fl = _moved_many(s, np.asarray(xi, float)[None])
    return T[0], T_fl[0]


def _figures(s: Setting, T_fl: np.ndarray) -> list[dict]:
    out = []
    for T in T_fl:
        a, g = plane_angles.normal_angles(T[:3, :3])
        out.append(joints.figures(T[:3, 3], a, g, s.lug))
    return out


def evaluate(s: Setting, xi: np.ndarray | None = None) -> Pose:
    """The joints and KCs of the part moved by ξ (none: where it is)."""
    T, T_fl = _moved(s, np.zeros(6) if xi is None else xi)
    figs = _figures(s, T_fl)
    rated = [f | joints.rate(f, s.requirement, s.lug) for f in figs]
    kc = np.linalg.norm(transform_points(T, s.kc_part) - s.kc_world, axis=1)
    return Pose(T, rated, kc)


def _hole_residuals(s: Setting, x: np.ndarray) -> np.ndarray:
    _, T_fl = _moved(s, x * SCALE)
    r = []
    for T in T_fl:
        n = T[:3, 1]   # the lug's hole axis in the fork frame
        c = T[:3, 3]
        for sgn in (-1.0, 1.0):
            p = c + sgn * s.lug.thickness / 2.0 / n[1] * n
            r += [p[0], p[2]]
        r.append(c[1])  # centred in its gap
    return np.array(r) / SCALE


def hole_on_hole(s: Setting) -> tuple[np.ndarray, Pose]:
    """ξ and the pose of the least-squares fit of the lug holes onto the fork holes."""
    # central differences: with forward ones (√ε on residuals of ~1e3 µm) the fit, weakly
    # determined about the line through the holes, stopped up to 1 µm from the optimum at the
    # KCs, and 0.9 µm apart from starts 1 nm apart; now 2 nm
    sol = least_squares(lambda x: _hole_residuals(s, x), np.zeros(6), method="lm", xtol=1e-14, ftol=1e-14,
                        jac="3-point")
    xi = sol.x * SCALE
    return xi, evaluate(s, xi)


def _moved_many(s: Setting, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`_moved` of m moves at once: X (m, 6) [SI] → (m, 4, 4) part poses, (m, 3, 4, 4)."""
    E = np.tile(np.eye(4), (len(X), 1, 1))
    E[:, :3, :3] = Rotation.from_rotvec(X[:, :3]).as_matrix()
    E[:, :3, 3] = X[:, 3:]
    T = s.T_world_part @ E
    move = T @ inv_T(s.T_world_part)
    forks_inv = np.array([inv_T(Tf) for Tf in s.T_world_forks])
    return T, forks_inv[None] @ move[:, None] @ s.T_world_lugs[None]


def _kc_sq(s: Setting, X: np.ndarray) -> np.ndarray:
    """(m,) the KCs' mean square distance from their design positions [µm²], X (m, 6) [µrad, µm]."""
    T, _ = _moved_many(s, X * SCALE)
    d = (np.einsum("mij,nj->mni", T[:, :3, :3], s.kc_part) + T[:, None, :3, 3] - s.kc_world) / SCALE
    return np.sum(d * d, axis=(1, 2)) / len(s.kc_part)


def _slack(s: Setting, X: np.ndarray) -> np.ndarray:
    """(m, 5 per joint) ≥ 0 where every joint meets its requirement [µm, µrad], X (m, 6): per
    joint the coaxiality at each face, the tilt and each gap against their limits."""
    req = s.requirement
    _, T_fl = _moved_many(s, X * SCALE)
    alpha, gamma = plane_angles.axis_angles(T_fl[..., :3, 1])   # each lug's hole axis in its fork's frame
    coax, tilt, gaps = joints.figure_arrays(np.moveaxis(T_fl[..., :3, 3], -1, 0), alpha, gamma, s.lug)
    out = np.stack([req.coaxiality - coax[0], req.coaxiality - coax[1], req.tilt - tilt,
                    gaps[0] - req.gap, gaps[1] - req.gap], axis=-1)   # (m, joints, 5)
    return out.reshape(len(X), -1) / SCALE


def _gradient(many, x: np.ndarray) -> np.ndarray:
    """(k, 6) central differences of `many` ((m, 6) → (m, k)) at x, all twelve in one call."""
    step = np.eye(len(x)) * FD_STEP
    F = many(np.vstack([x + step, x - step]))
    return ((F[:len(x)] - F[len(x):]) / (2.0 * FD_STEP)).T


def best_kcs(s: Setting, start: np.ndarray) -> Pose | None:
    """The pose nearest the KCs' design positions with every joint meeting its requirement,
    from ξ = `start` (the hole-on-hole fit); None when the constrained fit finds none."""
    def kc(X):
        return _kc_sq(s, X)[:, None]

    def slack(X):
        return _slack(s, X)

    sol = minimize(lambda x: float(kc(x[None])[0, 0]), start / SCALE, method="SLSQP",
                   jac=lambda x: _gradient(kc, x)[0],
                   constraints=[{"type": "ineq", "fun": lambda x: slack(x[None])[0], "jac": lambda x: _gradient(slack, x)}],
                   options={"maxiter": 500, "ftol": 1e-12})
    if slack(sol.x[None])[0].min() < -1e-3:   # a thousandth of a µm over: no pose meets every requirement
        return None
    return evaluate(s, sol.x * SCALE)
