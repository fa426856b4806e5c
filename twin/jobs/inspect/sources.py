"""The inspection cell's switchable error sources, for `twin budget` (magnitudes and their
sources: models/mjcf/aileron/README.md and the scenario's comments). The product's own
deviation field is the measurand, not an error, and stays on."""

from __future__ import annotations

from twin.jobs import Source

SOURCES = (
    Source("tracker", "laser tracker reading noise (AT901 MPE)",
           {"tracker.transverse_mpe_um": 0.0, "tracker.transverse_mpe_um_per_m": 0.0,
            "tracker.radial_mpe_um": 0.0, "tracker.radial_mpe_um_per_m": 0.0}),
    Source("agv_stop", "where the AGV comes to rest at each station",
           {"agv.stopping_error_mm": 0.0, "agv.stopping_error_deg": 0.0}),
    Source("product_pose", "the product's fixture set up off its design pose",
           {"as_built.product_position_mm": 0.0, "as_built.product_angle_deg": 0.0}),
    Source("tooling_points", "tooling-point nests as machined (the registration's references)",
           {"as_built.tooling_point_um": 0.0}),
    Source("gantry", "gantry axes out of square and off scale",
           {"as_built.gantry_squareness_deg": 0.0, "as_built.gantry_scale_ppm": 0.0}),
)

STREAMS = {
    "tracker": "laser tracker reading noise",
    "agv_stop": "the AGV's stopping error",
    "inspection_as_built": "product pose, tooling nests, gantry squareness and scale",
}

METRICS = ("positioning_rms_mm", "manufacturing_error_rms_diff_mm")
