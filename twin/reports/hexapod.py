"""The terminal summary of `twin hexapod-check`: simulated against predicted error."""

from __future__ import annotations

import numpy as np


def _mm_deg(pose):
    return [*(np.asarray(pose[:3]) * 1e3).tolist(), *np.degrees(pose[3:]).tolist()]


def pose_rows(poses) -> list[dict]:
    return [{"commanded_mm_deg": _mm_deg(p.commanded), "true_mm_deg": _mm_deg(p.true),
             "position_error_um": p.position_error * 1e6, "angle_error_urad": p.angle_error * 1e6,
             "predicted_position_error_um": p.predicted_position_error * 1e6,
             "predicted_angle_error_urad": p.predicted_angle_error * 1e6} for p in poses]


def print_hexapod_check(summary: dict, report, translation_mm: float, rotation_deg: float) -> None:
    print(f"hexapod check: {summary['poses']} poses within ±{translation_mm:g} mm / "
          f"±{rotation_deg:g}° of home, controller geometry '{report.geometry}', seed {summary['seed']}")
    print(f"{'':28s}{'simulated (truth)':>20s}{'predicted by kinematics':>26s}")
    # lengths in mm and angles in degrees, as every table and figure of the twin (JSON keeps µm, µrad)
    print(f"{'max position error':28s}{summary['max_position_error_um'] * 1e-3:17.5f} mm"
          f"{summary['max_predicted_position_error_um'] * 1e-3:23.5f} mm")
    print(f"{'max angle error':28s}{np.degrees(summary['max_angle_error_urad'] * 1e-6):18.6f}°"
          f"{np.degrees(max(p.predicted_angle_error for p in report.poses)):25.6f}°")
    ax = lambda v, f: " / ".join(format(x, f) for x in v)  # noqa: E731
    print(f"per axis X / Y / Z: largest {ax(summary['max_abs_error_xyz_mm'], '.4f')} mm, RMS "
          f"{ax(summary['rms_error_xyz_mm'], '.4f')} mm; largest {ax(summary['max_abs_error_xyz_deg'], '.5f')}°, RMS "
          f"{ax(summary['rms_error_xyz_deg'], '.5f')}° (the paper's calibrated machine, §4: 0.0045 / 0.0033 / "
          "0.0047 mm, 0.0040 / 0.0030 / 0.0046°)")
    c = summary.get("calibration")
    if c:
        print(f"calibration: {c['poses_measured']} poses read by the tracker ({c['poses_skipped']} with fewer than "
              f"3 platform nests in view), base registered on {c['base_nests_read']} nests; leg residual RMS "
              f"{c['leg_residual_rms_mm']:.5f} mm; {c['parameters_separated']} of 42 parameters separated")
        for g in c["not_separated"]:
            print(f"  not separated by these poses (kept at the drawing's values): {', '.join(g)}")
    print(f"max leg-joint constraint residual {summary['max_joint_residual_um'] * 1e-3:.5f} mm; "
          f"simulated {summary['sim_time_s']:.1f} s in {summary['wall_time_s']:.1f} s wall")
