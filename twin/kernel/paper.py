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
#: Table 3's hole-centre offsets after compensation, radially (Δa and Δc across the hole axis,
#: Δb along it, as the twin reads the tables) [mm]: what the paper's docking left at each joint.
TABLE3_AFTER_RADIAL_MM = tuple(round(float(np.hypot(v["after"][0], v["after"][2])), 4) for v in CENTRES_MM.values())
#: §3.1.3 / abstract: composite errors [mm, deg] after the global and the local stage.
GLOBAL = (0.16, 0.02)
LOCAL = (0.058, 0.009)
#: Fig. 10: the 3-D deviation analysis's range [mm] (theoretical against actual model, fitted
#: through common points), after the global and after the local stage.
DEVIATION_RANGE_MM = {"global": 0.175, "local": 0.075}
#: Table 1: the six attitude reference points P1..P6 [mm], as printed: measured in the assembly
#: frame (the iGPS's) before the global move, and designed in the moving part's frame.
TABLE1_ASSEMBLY_MM = np.array([[2574.619, 845.850, 162.656], [2272.205, 827.698, 32.148],
                               [2390.252, 454.690, 62.055], [2106.246, 15.124, -31.793],
                               [2521.592, 161.841, -306.642], [2627.613, 649.994, -303.400]])
TABLE1_MOVING_MM = np.array([[-139.258, 782.754, -150.531], [-337.265, 554.236, -195.716],
                             [11.407, 377.364, -100.384], [148.475, -154.245, -194.172],
                             [313.827, 266.476, -468.073], [39.408, 683.888, -465.489]])
#: The two columns are one rigid motion apart only after three OCR slips (SPEC §9), found from
#: the points' pairwise distances (scenarios/paper_cell/README.md): P2's assembly z and P4's
#: assembly y lost their minus sign; P1's moving z is not its rigid image (the other five put it
#: at 0.000 mm). Corrected, the five agree to 1.4 µm, the print's rounding.
TABLE1_ASSEMBLY_CORRECTED_MM = TABLE1_ASSEMBLY_MM * np.array([[1, 1, 1], [1, 1, -1], [1, 1, 1], [1, -1, 1],
                                                              [1, 1, 1], [1, 1, 1]])
#: The points (1-based) whose two columns agree, once corrected: the starting pose is fitted to these.
TABLE1_CONSISTENT = (2, 3, 4, 5, 6)

# --------------------------------------------------------------------------- inspection (Han et al. 2016)

#: Manufacturing-error bands of Table 2 [m] (|u| in 0.2 mm steps, the last one open).
BANDS = (0.0, 0.2e-3, 0.4e-3, 0.6e-3, 0.8e-3, np.inf)
#: Table 2: share of the points per band [%].
BAND_SHARES_PERCENT = (19.12, 43.63, 25.98, 7.35, 3.92)
#: Table 1: SMR positioning accuracy [mm] (the norm of the mean signed error).
POSITIONING_MM = 0.0555
#: Table 1's twelve points P1..P12 [mm]: the offset theoretical centre (x, y, z), then the
#: measured one. Its printed means (0.0443, −0.0098, −0.0319 mm) and their norm are the
#: theoretical less the measured, over these twelve.
TABLE1_POSITIONING_MM = np.array([
    [1599.6086, 12223.1160, 325.4241, 1599.4228, 12223.0621, 325.4039],
    [1549.3665, 12130.5962, 386.7530, 1549.3746, 12130.5721, 386.8046],
    [1471.4198, 12097.2049, 430.4361, 1471.3658, 12097.1657, 430.4877],
    [1478.0346, 12002.0452, 459.1199, 1478.0671, 12002.0698, 459.0899],
    [1410.9553, 12043.4065, 482.3446, 1410.9637, 12043.4587, 482.3811],
    [1414.9430, 11980.8546, 511.5199, 1414.9191, 11980.8121, 511.5656],
    [1360.7014, 12000.3392, 524.0457, 1360.7146, 12000.4538, 524.0779],
    [1397.9772, 11940.0244, 582.7670, 1397.9358, 11940.1129, 582.8101],
    [1300.2025, 11924.6758, 636.0514, 1300.0757, 11924.6551, 636.0892],
    [1302.9640, 11869.2843, 695.4863, 1302.9531, 11869.3239, 695.5303],
    [1281.1213, 11807.5968, 735.9440, 1281.0491, 11807.6314, 735.9864],
    [1231.4351, 11824.9692, 788.6270, 1231.3566, 11824.9134, 788.6757]])
#: The RMS 3-D error of those twelve [mm] (0.103), which the paper does not print: the figure
#: the twin's RMS compares with (its |mean| shrinks with the number of points as well).
POSITIONING_RMS_MM = float(np.sqrt(np.mean(np.sum((TABLE1_POSITIONING_MM[:, :3] - TABLE1_POSITIONING_MM[:, 3:]) ** 2,
                                                 axis=1))))
#: §4: points measured per minute.
POINTS_PER_MINUTE = (50, 100)
