"""What a docking cell will achieve, predicted from its design alone (issue 25): no run, no
draw of the world. The scenario's cell is composed as designed and posed docked (a scratch
state of the model: nothing runs on it), and from it

- the layout's constraints: each iGPS receiver seen by at least k transmitters, by MuJoCo's
  ray casting in the composed model (`instruments.sight`, as the iGPS reads it), inside their
  range and fan beams; the plungers' tips and sleeves on the lug's face and the ear, clear of
  the holes; the measurement camera's window holding the hole's rim with the global stage's
  lateral margin; the lugs on the part's root face; the hexapod's workspace;
- the chain's prediction (`solvers.chain`): the local stage's own estimator, differentiated,
  on the instruments' design readings, with every stated 1σ of `design.joint_design`.

It is the objective `twin design` optimises, and `twin design` proves it by Monte Carlo."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from twin.cell.base import compiled
from twin.cell.compose import compose_cell
from twin.cell.layout import FIXTURE_SURFACES, build_layout, check_reachable, fixture_surface
from twin.kernel.errors import ScenarioError, TwinError
from twin.instruments import sight
from twin.instruments.cameras import intrinsics_from_model
from twin.instruments.suite import FIXTURE_RECEIVERS, RECEIVERS
from twin.jobs.dock.design import dock_design
from twin.jobs.dock.local_stage import paper_estimator
from twin.solvers import chain, joint
from twin.solvers.rays import azimuth_elevation
from twin.kernel.transforms import T_MJCAM_CVCAM, T_from_mujoco, inv_T, quat_wxyz_from_matrix

#: A plunger's sleeve, radius [m] (models/mjcf/fork_fixture: the sleeve geoms).
SLEEVE_RADIUS = 0.006
#: The lateral misplacement the measurement camera's window keeps in view beyond the hole's
#: rim [m]: 6× the global stage's p95 at the lugs (0.6 mm); the default's window keeps 4.8.
WINDOW_MARGIN = 0.004


@dataclasses.dataclass(frozen=True)
class View:
    """The docked cell as designed: what each instrument would see."""

    layout: object                              # `cell.layout.CellLayout`, as designed
    tx: dict[str, np.ndarray]                   # design T_world_tx
    seen: dict[str, dict[str, list[str]]]       # body → receiver → the transmitters that see it
    Ks: list[np.ndarray]
    T_world_cams: list[np.ndarray]


def view(s) -> View:
    """The cell composed as designed, the part docked at its design target."""
    layout = build_layout(s, np.random.default_rng(0))   # the hexapod's draw is irrelevant here
    m, d = compiled(compose_cell(s, layout), s.path)
    # the part where it docks: the platform's free joint set on a scratch state (no run)
    T_world_platform = layout.T_world_part_target @ inv_T(layout.T_platform_part)
    adr = m.jnt_qposadr[m.body("hexapod/platform").jntadr[0]]
    d.qpos[adr:adr + 3] = T_world_platform[:3, 3]
    d.qpos[adr + 3:adr + 7] = quat_wxyz_from_matrix(T_world_platform[:3, :3])
    mujoco.mj_kinematics(m, d)
    mujoco.mj_camlight(m, d)
    ig = s.igps
    tx, bodies = {}, {}
    k = 1
    while True:
        try:
            b = m.body(f"igps{k}/transmitter").id
        except KeyError:
            break
        tx[f"igps{k}"], bodies[f"igps{k}"] = T_from_mujoco(d.xpos[b], d.xmat[b]), b
        k += 1
    el_max = np.radians(ig.elevation_limit_deg)
    seen: dict[str, dict[str, list[str]]] = {"fixture": {}, "part": {}}
    for body, names in (("fixture", FIXTURE_RECEIVERS), ("part", RECEIVERS)):
        prefix = "fixture/" if body == "fixture" else "part/"
        P = np.array([d.site_xpos[m.site(prefix + n).id] for n in names])
        for t, T in tx.items():
            local = (P - T[:3, 3]) @ T[:3, :3]
            _, el = azimuth_elevation(local)
            dist = np.linalg.norm(local, axis=1)
            ok = ((dist >= ig.range_m[0]) & (dist <= ig.range_m[1]) & (np.abs(el) <= el_max)
                  & sight.clear(m, d, T[:3, 3], P, exclude_body=bodies[t]))
            for n, v in zip(names, ok):
                seen[body].setdefault(n, [])
                if v:
                    seen[body][n].append(t)
    Ks, cams = [], []
    for k in (1, 2, 3):
        c = m.camera(f"fixture/fork{k}_measure").id
        W, H = (int(round(v * s.camera.downscale)) for v in m.cam_resolution[c])
        Ks.append(intrinsics_from_model(m, c, W, H))
        cams.append(T_from_mujoco(d.cam_xpos[c], d.cam_xmat[c]) @ T_MJCAM_CVCAM)
    return View(layout, tx, seen, Ks, cams)


def violations(s, v: View, min_transmitters: int = 2) -> list[str]:
    """Why this layout cannot be built or will not measure, one line each (none: feasible)."""
    out = []
    for body in ("fixture", "part"):
        for n, txs in v.seen[body].items():
            if len(txs) < min_transmitters:
                out.append(f"receiver {n} is seen by {len(txs)} transmitter(s) ({', '.join(txs) or 'none'}), "
                           f"fewer than {min_transmitters}")
    p, f, cam = s.part, s.forks, s.camera
    r, hw = f.plunger_radius_mm * 1e-3, p.lug_width_mm / 2e3
    if r - SLEEVE_RADIUS < f.hole_diameter_mm / 2e3:
        out.append(f"forks.plunger_radius_mm {f.plunger_radius_mm:g}: the sleeves ({SLEEVE_RADIUS * 1e3:g} mm) "
                   f"cut into the ear's hole (Ø{f.hole_diameter_mm:g} mm)")
    if r / np.sqrt(2.0) + SLEEVE_RADIUS > hw:
        out.append(f"forks.plunger_radius_mm {f.plunger_radius_mm:g}: the tips and sleeves leave the lug's face "
                   f"and the ear ({p.lug_width_mm:g} mm wide)")
    depth = f.camera_distance_mm * 1e-3 - p.lug_thickness_mm / 2e3
    f_px = cam.focal_mm / cam.pixel_um * 1e3 * cam.downscale
    need = 2.0 * f_px * (p.hole_diameter_mm / 2e3 + WINDOW_MARGIN) / depth
    # the AOI as the camera reads it out (clipped to the sensor), its shorter side
    window = min(cam.aoi_px if all(cam.aoi_px) else (cam.width_px, cam.height_px)) * cam.downscale
    window = min(window, cam.height_px * cam.downscale)
    if need > window:
        out.append(f"forks.camera_distance_mm {f.camera_distance_mm:g}: the hole's rim and {WINDOW_MARGIN * 1e3:g} mm "
                   f"of margin need {need:.0f} px, the camera's window has {window:.0f}")
    z_lo, z_hi = p.height_m - p.wing_thickness_m + hw, p.height_m - hw
    # the parametric part's root face; a part from CAD (`points_file`) has its lug holes from the
    # file, and its lug_yz_m and box dimensions say nothing about it
    for k, (y, z) in enumerate(() if p.points_file else p.lug_yz_m, start=1):
        if not (z_lo - 1e-9 <= z <= z_hi + 1e-9 and abs(y) <= p.chord_m / 2.0 - hw + 1e-9):
            out.append(f"part.lug_yz_m[{k - 1}] ({y:g}, {z:g}) m: the lug leaves the root face "
                       f"(y within ±{p.chord_m / 2.0 - hw:g}, z {z_lo:g}–{z_hi:g} m)")
    if not f.receivers_file:   # the parametric fixture's own surfaces (a CAD file's points are the CAD's)
        for k, pt in enumerate(f.receivers_m):
            if fixture_surface(np.asarray(pt, float)) is None:
                out.append(f"forks.receivers_m[{k}] {list(pt)} m: not on a post on the fixture's wall or foot "
                           f"({'; '.join(n for n, *_ in FIXTURE_SURFACES)})")
    try:
        check_reachable(s)
    except ScenarioError as exc:
        out.append(f"the hexapod's workspace: {exc}")
    return out


@dataclasses.dataclass(frozen=True)
class Prediction:
    predicted: chain.Predicted
    violations: list[str]
    seen: dict
    observed: dict | None = None   # instrument → the 1σ it alone gives each DOF (`chain.observability`)
    alone: dict | None = None      # source group → its prediction with only it on (`chain.by_group`)

    def as_dict_mm(self) -> dict:
        p = self.predicted
        return {"worst_coaxiality_p95_mm": p.worst_coaxiality * 1e3,
                "floor_worst_coaxiality_p95_mm": p.floor_worst_coaxiality * 1e3,
                "coaxiality_above_floor_p95_mm": p.coaxiality_above_floor * 1e3,
                "worst_kc_p95_mm": p.worst_kc * 1e3, "floor_worst_kc_p95_mm": p.floor_worst_kc * 1e3,
                "coaxiality_p95_per_fork_mm": [v * 1e3 for v in p.coaxiality_per_fork],
                # µrad for the rotations, µm for the translations; None: not observed
                "observed_1sigma_urad_um": {g: dict(zip(chain.DOFS, (None if not np.isfinite(x) else x * 1e6
                                                                      for x in v)))
                                            for g, v in (self.observed or {}).items()},
                # what limits it: each source group alone (worst coaxiality, worst KC)
                "alone_p95_mm": {g: {"worst_coaxiality": a.worst_coaxiality * 1e3, "worst_kc": a.worst_kc * 1e3}
                                 for g, a in (self.alone or {}).items()}}


def predict(s, min_transmitters: int = 2, detail: bool = False) -> Prediction:
    """The cell's predicted p95s (`solvers.chain`), or the reasons it is infeasible (then
    nothing is predicted). `detail`: also each source group alone (what limits it)."""
    if s.dock.fixture_reference != "measured":
        raise TwinError(f"{s.path}: a prediction needs dock.fixture_reference = \"measured\" (the fixture's "
                        "receivers fix its pose in the chain)")
    v = view(s)
    bad = violations(s, v, min_transmitters)
    if bad:
        return Prediction(None, bad, v.seen)
    dd = dock_design(s, v.layout)
    jd = dd.joint_design(v.tx, v.Ks, v.T_world_cams)
    X = dd.T_world_target
    obs = chain.nominal_observations(jd, v.seen, X, np.eye(4))
    if s.dock.estimator == "joint":
        estimator = lambda o: joint.solve(o, jd, X, np.eye(4)).E  # noqa: E731
    else:
        estimator = paper_estimator(jd, dd, s.dock)
    ch = chain.linearise(estimator, jd, obs, X, dd.lug, dd.requirement)
    kc = dd.features.evaluation
    return Prediction(chain.predict(ch, kc), [], v.seen, ch.observed, chain.by_group(ch, kc) if detail else None)
