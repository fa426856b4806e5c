"""What the inspection calls a defect (issue 45): `solvers.dents` on the measured points, with a
threshold the cell sets from what it states, before it measures anything.

The rule's null is simulated from stated data only: `NULL_PARTS` defect-free parts drawn from the
scenario's stated smooth field ([deviation]: amplitude and wavelength, the form error the shop
states for this product), each read at the plan's points with the tracker's stated noise along
the surface normal (its MPE at each point's range). A call needs the (1 − α) quantile of those
parts' largest |z|: a defect-free part is called with probability α, the stated false-call rate
(where the stated field and noise are the world's). The null's draws are the rule's own
(`NULL_SEED`), the same for every run of a plan: a threshold is a property of the plan."""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.cell.aileron import build_aileron
from twin.instruments.tracker import mpe_sigmas
from twin.kernel.transforms import inv_T, transform_points
from twin.solvers import dents

#: Defect-free parts of the rule's null; at α = 5 % its threshold's own spread is about 3 %.
NULL_PARTS = 400
#: The null's seed: the rule's, not the run's (every run of a plan calls by the same threshold).
NULL_SEED = 45
#: The stated false-call rate: a defect-free part is called with this probability.
FALSE_CALL_RATE = 0.05


@dataclasses.dataclass(frozen=True)
class Lines:
    """The plan's points as lines: `index` (B, m) into the points (−1: no point there)."""
    index: np.ndarray
    names: list[str]


def lines_of(names: list[str]) -> Lines:
    """The plan's feature lines from its point names (`LxxPyy`: line xx, point yy)."""
    pairs = [(int(n[1:3]) - 1, int(n[4:6]) - 1) for n in names]
    B, m = max(p[0] for p in pairs) + 1, max(p[1] for p in pairs) + 1
    index = np.full((B, m), -1)
    for i, (b, j) in enumerate(pairs):
        index[b, j] = i
    return Lines(index, list(names))


def normal_sigma(tracker, head: np.ndarray, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """The tracker's stated standard uncertainty along each surface normal [m]: its radial MPE
    along the beam, its transverse MPE across it (both /k, at the point's range)."""
    d = points - head
    rho = np.linalg.norm(d, axis=1)
    s_r, s_t = mpe_sigmas(tracker, rho)
    c2 = np.einsum("ij,ij->i", d / rho[:, None], normals) ** 2
    return np.sqrt(c2 * s_r ** 2 + (1.0 - c2) * s_t ** 2)


def _gather(values: np.ndarray, lines: Lines, fill: float) -> np.ndarray:
    """Point values (n,) as lines (B, m), `fill` where a line has no point."""
    return np.where(lines.index >= 0, np.asarray(values)[np.clip(lines.index, 0, None)], fill)


def chord_coordinate(cad, xy: np.ndarray) -> np.ndarray:
    """Each point's place along its chord, 0 at the leading edge and 1 at the trailing edge."""
    return xy[:, 1] / cad.chord(xy[:, 0])


@dataclasses.dataclass(frozen=True)
class Rule:
    lines: Lines
    s: np.ndarray          # (B, m) chord coordinates of the plan's points
    sigma: np.ndarray      # (B, m) their stated σ along the normal [m]
    tau: float             # the |z| a call needs
    false_call_rate: float
    null_parts: int

    def statistics(self, u: np.ndarray, measured: np.ndarray) -> np.ndarray:
        """Each point's z; a point not measured (`measured` False) weighs nothing and is 0."""
        valid = _gather(measured.astype(float), self.lines, 0.0) > 0
        U = np.where(valid, _gather(u, self.lines, 0.0), 0.0)
        S = np.where(valid, self.sigma, 1e3)   # a point not measured: a σ of a kilometre
        z = dents.line_statistics(self.s, U, S)
        return np.where(valid, z, 0.0)


def make_rule(part, deviation, tracker, head, xy: np.ndarray, points: np.ndarray, normals: np.ndarray,
              names: list[str], false_call_rate: float = FALSE_CALL_RATE, null_parts: int = NULL_PARTS) -> Rule:
    """The rule of a plan: its points (`xy` in the product frame, `points` and `normals` in the
    world, all design), the stated product (`part`, the smooth field of `deviation`: the scenario's
    [part] and [deviation]) and the `tracker`'s stated MPE at `head`."""
    lines = lines_of(names)
    rng = np.random.default_rng(NULL_SEED)
    cad = build_aileron(part, deviation, np.random.default_rng(0))   # its nominal chord only
    s = _gather(chord_coordinate(cad, xy), lines, 0.5)
    sigma = _gather(normal_sigma(tracker, head, points, normals), lines, 1e3)
    stated = dataclasses.replace(deviation, defects=())   # defect-free: the smooth field alone
    B, m = lines.index.shape
    U = np.empty((null_parts, B, m))
    for k in range(null_parts):
        skin = build_aileron(part, stated, rng)
        U[k] = _gather(skin.deviation(xy[:, 0], xy[:, 1]), lines, 0.0) + sigma * rng.standard_normal((B, m))
    Z = dents.line_statistics(np.broadcast_to(s, U.shape).reshape(-1, m), U.reshape(-1, m),
                              np.broadcast_to(sigma, U.shape).reshape(-1, m)).reshape(U.shape)
    maxima = np.max(np.abs(np.where(lines.index >= 0, Z, 0.0)).reshape(null_parts, -1), axis=1)
    return Rule(lines, s, sigma, dents.threshold(maxima, false_call_rate), false_call_rate, null_parts)


def detect(rule: Rule, u: np.ndarray, measured: np.ndarray, xy: np.ndarray) -> dict:
    """The calls of a run: each with its line, its points' names, where its peak is (product
    frame, as the registration puts it) and its z."""
    z = rule.statistics(u, measured)
    out = []
    for c in dents.calls(z, rule.tau):
        idx = [int(rule.lines.index[c.line, j]) for j in c.points]
        peak = int(rule.lines.index[c.line, c.peak])
        out.append({"line": c.line + 1, "points": [rule.lines.names[i] for i in idx], "point_indices": idx,
                    "x_mm": float(xy[peak, 0] * 1e3), "y_mm": float(xy[peak, 1] * 1e3), "z": c.z,
                    "kind": "dent" if c.z < 0 else "bump"})
    return {"rule": f"each feature line's robust degree-{dents.DEGREE} polynomial (Huber, then Tukey); a point's "
                    "residual over its stated σ against the largest of defect-free parts",
            "false_call_rate": rule.false_call_rate, "null_parts": rule.null_parts, "null_seed": NULL_SEED,
            "threshold": rule.tau,
            "calls": out}


def product_xy(T_world_product: np.ndarray, world: np.ndarray) -> np.ndarray:
    """World points (n, 3) in the product frame `T_world_product` puts them, x and y [m]."""
    return transform_points(inv_T(T_world_product), world)[:, :2]
