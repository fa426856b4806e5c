"""The docking cell's switchable error sources, for `twin budget`: each with the scenario
keys that switch it off (docs/error-sources.md gives every magnitude and its source), and the
random streams a Sobol budget redraws (`twin.kernel.seeding.Streams`)."""

from __future__ import annotations

from twin.jobs import Decision, Repeated, Source
from twin.kernel.transforms import ARCSEC

SOURCES = (
    Source("igps_noise", "iGPS angle noise, new every sweep", {"igps.angle_noise_arcsec": 0.0}),
    Source("igps_field", "iGPS transmitters' systematic angle field (does not average)", {"igps.field_arcsec": 0.0}),
    Source("igps_calibration", "iGPS network calibration residual (transmitter poses)",
           {"igps.calibration_position_error_mm": 0.0, "igps.calibration_angle_error_arcsec": 0.0}),
    Source("plungers", "plunger reading noise and friction hysteresis",
           {"plungers.noise_um": 0.0, "plungers.hysteresis_um": 0.0}),
    Source("plunger_mounts", "plunger sleeves as machined: position, zero, axis tilt",
           {"as_built.plunger_mount_um": 0.0, "as_built.plunger_zero_um": 0.0, "as_built.plunger_tilt_deg": 0.0}),
    Source("cameras", "cameras: lens distortion, intrinsic and hand-eye calibration, pixel noise",
           {"camera.distortion": [0.0, 0.0, 0.0, 0.0], "camera.calibration_focal_ppm": 0.0,
            "camera.calibration_principal_px": 0.0, "camera.calibration_distortion": 0.0,
            "camera.calibration_position_error_mm": 0.0, "camera.calibration_angle_error_deg": 0.0,
            "camera.pixel_noise": 0.0}),
    Source("fixture_pose", "fork fixture installed off its design pose",
           {"as_built.fixture_position_mm": 0.0, "as_built.fixture_angle_deg": 0.0}),
    Source("features", "lugs and fork ears as machined (bores and faces)",
           {"as_built.feature_position_um": 0.0, "as_built.feature_angle_deg": 0.0}),
    Source("receiver_nests", "iGPS receivers' optical centres against their CAD points",
           {"as_built.receiver_mount_um": 0.0}),
    Source("hexapod", "hexapod as built (anchors, leg zeros) and its legs' compliance",
           {"hexapod.anchor_error_mm": 0.0, "hexapod.leg_zero_error_mm": 0.0, "hexapod.leg_stiffness_n_per_um": 0.0}),
    Source("agv", "docking AGV: parking offset and scatter, compliance of its wheels",
           {"agv.parking_error_mm": [0.0, 0.0, 0.0], "agv.parking_error_deg": [0.0, 0.0, 0.0],
            "agv.parking_scatter_mm": 0.0, "agv.parking_scatter_deg": 0.0, "agv.wheel_stiffness_n_per_um": 0.0}),
    Source("bending", "the wing box bending under gravity and its support", {"part.structure": "rigid"}),
    Source("thermal", "shop temperature: offset from 20 °C and drift over the run",
           {"thermal.offset_k": 0.0, "thermal.drift_k_per_h": 0.0, "thermal.band_k": 0.0,
            "thermal.drift_band_k_per_h": 0.0}),
)

#: The sources a run log observes by repetition (`twin calibrate`): the iGPS's sweeps of a part
#: held still (20 at the fixture, 20 at each local pitch reading; 40 Hz) and the plungers'
#: averaged reads (20 at 1 kHz). Each is the source's white noise; its field, its calibration
#: and the plungers' friction are fixed over the repeats. The other sources are fixed within a
#: run, and a run log cannot tell them from each other by repetition.
REPEATED = (Repeated("igps_noise", r"igps\d+", "igps.angle_noise_arcsec", ARCSEC, 0.03, 10),
            Repeated("plungers", r"fork\d+_plunger\d+", "plungers.noise_um", 1e-6, 0.03, 10, "plungers.resolution_um"))

#: The random streams a Sobol budget redraws (its factors), with what each one draws. The
#: sources above without a stream (bending, offsets) are fixed for a scenario: they carry no
#: variance, only their bias, which the `oat` budget's mean square counts. The shop's
#: temperature is both: a source (`oat` switches it off) and, within its band, a stream.
STREAMS = {
    "igps": "iGPS calibration residual and angle noise",
    "igps_field": "iGPS transmitters' systematic field",
    "plungers": "plunger reading noise",
    "cameras": "camera calibration residuals and pixel noise",
    "as_built": "the cell as built: fixture pose, lugs and forks, receiver nests, plunger sleeves",
    "hexapod_geometry": "hexapod anchors and leg zeros",
    "agv_stop": "the AGV's parking scatter",
    "thermal": "the shop's temperature and drift within their band",
}

#: What a budget decomposes: the true error after each stage; the global stage's figures as the
#: paper measured them (the iGPS re-measurement, eq. 20–22), for the validation (issue 24).
METRICS = ("global.true.position_error_mm", "global.true.rotation_deg",
           "global.estimated.position_error_mm", "global.estimated.angle_error_deg",
           "final.true.position_error_mm", "final.true.rotation_deg",
           # what the engineer signs off (issue 23): will the pins go in, are the KCs in tolerance
           "final.joints.true_worst_coaxiality_mm", "final.kc.true_worst_mm")

#: What the cell decides from its readings (`twin capability`): each joint's coaxiality, the
#: binding figure of the three a pin needs (tilt and gap are proven with it, `solvers.joints`),
#: and the worst key characteristic.
DECISIONS = tuple(
    Decision(f"joint {k}", f"fork {k}: the lug-hole axis's radial offset from the ears' at its worse face",
             f"final.joint{k}.measured_coaxiality_mm", f"final.joint{k}.coaxiality_95_mm",
             f"final.joint{k}.true_coaxiality_mm", "final.joints.requirement_mm", f"joint {k}") for k in (1, 2, 3)) + (
    Decision("worst KC", "the evaluation point farthest from its design position", "final.kc.believed_worst_mm",
             "final.kc.believed_worst_95_mm", "final.kc.true_worst_mm", "final.kc.tolerance_mm"),) + tuple(
    Decision(f"joint {k}, bore probe", f"fork {k}'s coaxiality as the bore probe reads it (`[bore_probe]`)",
             f"final.joint{k}.probe_coaxiality_mm", f"final.joint{k}.probe_coaxiality_95_mm",
             f"final.joint{k}.probe_true_coaxiality_mm", "final.joints.requirement_mm", f"joint {k}") for k in (1, 2, 3))

#: The instruments' random errors, as the redraws of a type-1 study (`twin.kernel.seeding.streams`):
#: the iGPS's and the cameras' noise without their calibration, the plungers' noise, the tracker,
#: the watches' and the re-measurement's readings, the bore probe's (its noise and its mandrel's
#: centring, new at every insertion). Everything else is the cell as built that day.
RANDOM = ("igps.noise", "cameras.noise", "plungers", "tracker", "in_position", "remeasure", "bore_probe")
