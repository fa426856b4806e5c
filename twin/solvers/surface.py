"""Measured points against a triangulated CAD surface (gantry paper eq. 13–17, SPEC §5.7).

The closest-point projection itself is `twin.kernel.mesh`; here are the paper's manufacturing
error u, its Table 2 bands and the positioning accuracy.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.kernel.mesh import TriangleMesh
from twin.kernel.paper import BANDS


@dataclasses.dataclass(frozen=True)
class ManufacturingError:
    projected: np.ndarray     # P' (n, 3)
    error: np.ndarray         # u = signed |P − P'| − r along the outward normal [m]
    noise: np.ndarray         # (n,) bool: |u| > δ, excluded from the statistics
    positioning: np.ndarray   # Δ = Q − P (n, 3) against the offset targets [m]
    band_counts: np.ndarray   # points of |u| per band of `BANDS`, noise excluded


def manufacturing_error(mesh: TriangleMesh, measured: np.ndarray, targets: np.ndarray,
                        smr_radius: float, noise_threshold: float) -> ManufacturingError:
    """Eq. 13–17 for measured SMR centres P against the CAD mesh and offset targets Q."""
    P = np.asarray(measured, float)
    proj = mesh.project(P)
    u = proj.distance - smr_radius
    noise = np.abs(u) > noise_threshold
    counts, _ = np.histogram(np.abs(u[~noise]), bins=np.array(BANDS))
    return ManufacturingError(projected=proj.points, error=u, noise=noise,
                              positioning=np.asarray(targets, float) - P, band_counts=counts)


def positioning_accuracy(delta: np.ndarray) -> tuple[float, float]:
    """(norm of the mean signed error — the paper's Table 1 statistic —, RMS 3-D error) [m]."""
    d = np.asarray(delta, float)
    return float(np.linalg.norm(d.mean(axis=0))), float(np.sqrt(np.mean(np.sum(d * d, axis=1))))
