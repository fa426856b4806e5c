"""The docking paper's published per-fork numbers (§4, Tables 2 and 3), for side-by-side
reports. OCR'd (SPEC §9): kept as printed; the paper gives magnitudes only."""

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
#: §3.1.3 / abstract: composite errors after the global and the local stage.
GLOBAL = (0.16, 0.02)
LOCAL = (0.058, 0.009)
