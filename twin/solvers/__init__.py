"""The measurement solvers of both papers (SPEC §4, §5): pure functions of measurements.

Nothing here touches MuJoCo or ground truth. Each module is one step of a pipeline:

docking paper (§4)                         gantry paper (§5)
- `rays`: iGPS ray intersection (4.1)        - `gantry_plan`: SMR offset, stations (5.2–5.3)
- `registration`: SVD fit, gross errors (4.2) - `tour`: GA–ACO and local search (5.4)
- `legs`: leg increments (4.6)               - `helmert`: Bursa–Wolf by Gauss–Newton (5.5)
- `plane_angles`: α, γ from plungers (4.4)   - `surface`: projection onto CAD, errors (5.7)
- `circle`: lug-hole circle in an image (4.5)
- `monocular`: centre back-projection (4.5)
- `compensation`: the correction pose (4.6)
- `docking_metrics`: ΔP, Δθ, λ, η, χ (4.7)
"""
