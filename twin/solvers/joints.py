"""Will the pin go in? Each fork–lug joint against its requirement (issue 23).

A lug sits in its fork by its pose in the fork frame: the hole centre's offset Δ = (Δa, Δb,
Δc) and the face normal n = Rz(γ) Rx(α) ŷ (`plane_angles`), which is also the lug hole's
axis. From those:

- coaxiality at each face: the radial offset of the lug-hole axis from the fork's hole axis
  where the axis crosses the lug's two faces, y = Δb ± t/2. A pin passes the three bores
  (ear, lug, ear) when both are inside the fit's least clearance;
- axis tilt: the angle between the two hole axes;
- axial centring: the gap left on each side between a lug face and its ear, the fork's
  clearance shared out by Δb and closed by the tilt over the face's half-width;
- whether all three meet the requirement, and by what margin;
- for an estimate, whether its readings prove it (`proven`): ISO 14253-1's rule for proving
  conformity, each figure inside its limit by its expanded uncertainty U (95 %).

Pure geometry: the same function rates the truth (reports) and the estimate (what the cell
believes, with its predicted 95 %).
"""

from __future__ import annotations

import dataclasses

import numpy as np

#: √χ²₂(0.95): a 2-D Gaussian offset of σ per axis is inside this many σ 95 % of the time.
RADIAL_95 = 2.447746830680816


@dataclasses.dataclass(frozen=True)
class Requirement:
    """What a joint needs so that its pin goes in [m, rad]."""

    coaxiality: float     # the lug-hole axis from the fork's, radially, at each lug face, at most
    tilt: float           # the angle between the hole axes, at most
    gap: float            # the gap left between each lug face and its ear, at least
    source: str = ""      # what sets it, in words (the pin's fit)
    kind: str = "fit"     # "fit": the pin into finished bores; "ream": the holes line-reamed after positioning


def requirement_of(fit, lug_thickness: float, gap: float) -> Requirement:
    """The requirement a pin fit (`fits.PinFit`) or a ream allowance (`fits.ReamAllowance`) sets:
    its radial offset at each face, the tilt the same allows across the lug, and the stated gap."""
    return Requirement(fit.radial_offset, fit.tilt(lug_thickness), gap, fit.text, fit.kind)


@dataclasses.dataclass(frozen=True)
class LugGeometry:
    """The lug and the fork's gap, as drawn [m]."""

    thickness: float      # the lug between its faces
    clearance: float      # fork gap minus lug thickness
    face_half_width: float  # how far a face reaches from the hole axis (its tilt closes the gap there)


def axis(alpha: float, gamma: float) -> np.ndarray:
    """The lug's face normal, its hole axis, in the fork frame (`plane_angles`)."""
    ca = np.cos(alpha)
    return np.array([-np.sin(gamma) * ca, np.cos(gamma) * ca, np.sin(alpha)])


def figures(delta: np.ndarray, alpha: float, gamma: float, lug: LugGeometry) -> dict:
    """The joint's figures [m, rad]: coaxiality at the faces (−y, +y), tilt, gaps (−y, +y)."""
    coax, tilt, gaps = figure_arrays(np.asarray(delta, float), alpha, gamma, lug)
    return {"coaxiality": [float(v) for v in coax], "tilt": float(tilt), "gaps": [float(v) for v in gaps]}


def figure_arrays(delta: np.ndarray, alpha, gamma, lug: LugGeometry) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`figures` of many joints at once: `delta` (3, …), α and γ (…) → the coaxiality at the
    faces (2, …), the tilt (…) and the gaps (2, …)."""
    n = axis(alpha, gamma)
    coax = face_coaxiality(delta, n, lug)
    tilt = np.arccos(np.clip(n[1], -1.0, 1.0))
    close = lug.face_half_width * np.tan(tilt)
    return coax, tilt, np.array([lug.clearance / 2.0 + delta[1] - close, lug.clearance / 2.0 - delta[1] - close])


def face_coaxiality(delta: np.ndarray, n: np.ndarray, lug: LugGeometry) -> np.ndarray:
    """(2, …) the radial offset of the lug-hole axis (through the centre offset `delta`, along
    `n`; both (3, …)) from the fork's at the lug's two faces (−y, +y)."""
    out = []
    for s in (-1.0, 1.0):
        p = delta + s * lug.thickness / 2.0 / n[1] * n
        out.append(np.hypot(p[0], p[2]))
    return np.array(out)


def rate(fig: dict, req: Requirement, lug: LugGeometry) -> dict:
    """Margins [m, rad] (negative: out), the share of the requirement used (the worst of the
    three; 1 is on the limit) and whether the joint meets its requirement."""
    margins = {"coaxiality": req.coaxiality - max(fig["coaxiality"]), "tilt": req.tilt - fig["tilt"],
               "gap": min(fig["gaps"]) - req.gap}
    free = lug.clearance / 2.0 - req.gap   # what centring may use of a side's gap
    shares = (max(fig["coaxiality"]) / req.coaxiality if req.coaxiality > 0 else np.inf,
              fig["tilt"] / req.tilt if req.tilt > 0 else np.inf,
              (lug.clearance / 2.0 - min(fig["gaps"])) / free if free > 0 else np.inf)
    return {"margins": margins, "meets": bool(all(v >= 0.0 for v in margins.values())), "used": float(max(shares))}


def coaxiality_95(sd_delta: np.ndarray, sd_angles: np.ndarray, lug: LugGeometry) -> float:
    """Predicted 95 % of a face's coaxiality error from the estimate's 1σ of (Δa, Δc) and of
    (α, γ): the radial error of a 2-D offset whose axes carry the centre's σ and the tilt's
    lever over half the lug, at their RMS (independent errors assumed)."""
    sa, sc = float(sd_delta[0]), float(sd_delta[1])
    lever = lug.thickness / 2.0
    per_axis = np.sqrt((sa ** 2 + sc ** 2 + lever ** 2 * (float(sd_angles[0]) ** 2 + float(sd_angles[1]) ** 2)) / 2.0)
    return float(RADIAL_95 * per_axis)


def tilt_95(sd_angles: np.ndarray) -> float:
    """Predicted 95 % of the axis tilt's error from the estimate's 1σ of (α, γ): the radial
    error of a 2-D angle at their RMS (independent errors assumed, as `coaxiality_95`)."""
    return float(RADIAL_95 * np.sqrt((float(sd_angles[0]) ** 2 + float(sd_angles[1]) ** 2) / 2.0))


def expanded(sd_delta: np.ndarray, sd_angles: np.ndarray, lug: LugGeometry) -> dict:
    """Each figure's expanded uncertainty U (95 %) [m, rad] from the estimate's 1σ of (Δa, Δb,
    Δc) and (α, γ): the coaxiality's (`coaxiality_95`), the tilt's (`tilt_95`), and the
    gaps': Δb's 1.96σ plus the tilt's U over the face's half-width (added, not combined: a
    bound)."""
    sd_delta, sd_angles = np.asarray(sd_delta, float), np.asarray(sd_angles, float)
    tilt = tilt_95(sd_angles)
    return {"coaxiality": coaxiality_95(sd_delta[[0, 2]], sd_angles, lug), "tilt": tilt,
            "gap": float(1.96 * sd_delta[1] + lug.face_half_width * np.tan(tilt))}


def proven(fig: dict, u: dict, req: Requirement) -> bool:
    """Whether an estimated joint's readings prove that it meets its requirement, by ISO
    14253-1's rule for proving conformity: each figure inside its limit by its expanded
    uncertainty U (`expanded`). A joint that meets its requirement but lies within U of a limit
    is not proven in; with U above a limit, no reading can prove it."""
    return bool(max(fig["coaxiality"]) + u["coaxiality"] <= req.coaxiality and fig["tilt"] + u["tilt"] <= req.tilt
                and min(fig["gaps"]) - u["gap"] >= req.gap)
