"""The two papers' published figures and definitions, in one place, for side-by-side
reports, the Monte Carlo summary and the Table 2 bands (SPEC §4, §5; OCR'd per SPEC §9,
kept as printed — the docking paper gives magnitudes only)."""

from __future__ import annotations

import numpy as np

# --------------------------------------------------------------------------- docking (Huang et al. 2020)

#: Table 2: α, γ [deg] per fork, before and after angle compensation.
ANGLES_DEG = {
    1: {"before": (0.0162, 0.0234), "after": (0.0046, 0.0034)},
    2: {"before": (0.0112, 0.0066), "after": (0.0034, 0.0032)},
    3: {"before": (0.0158, 0.0186), "after": (0.0039, 0.0042)},
}
#: Table 3: Δa, Δb, Δc [mm] per hole centre, before and after position compensation.
CENTRES_MM = {
    1: {"before": (0.095, 0.089, 0.087), "after": (0.026, 0.028, 0.029)},
    2: {"before": (0.091, 0.087, 0.086), "after": (0.024, 0.027, 0.031)},
    3: {"before": (0.098, 0.092, 0.085), "after": (0.028, 0.029, 0.028)},
}
#: §3.1.3 / abstract: composite errors [mm, deg] after the global and the local stage.
GLOBAL = (0.16, 0.02)
LOCAL = (0.058, 0.009)
#: Fig. 10: the 3-D deviation analysis's range [mm] (theoretical against actual model, fitted
#: through common points), after the global and after the local stage.
DEVIATION_RANGE_MM = {"global": 0.175, "local": 0.075}

# --------------------------------------------------------------------------- inspection (Han et al. 2016)

#: Manufacturing-error bands of Table 2 [m] (|u| in 0.2 mm steps, the last one open).
BANDS = (0.0, 0.2e-3, 0.4e-3, 0.6e-3, 0.8e-3, np.inf)
#: Table 2: share of the points per band [%].
BAND_SHARES_PERCENT = (19.12, 43.63, 25.98, 7.35, 3.92)
#: Table 1: SMR positioning accuracy [mm] (the norm of the mean signed error).
POSITIONING_MM = 0.0555
#: §4: points measured per minute.
POINTS_PER_MINUTE = (50, 100)
