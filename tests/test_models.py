"""Every MJCF scene and every scenario compiles and steps without warnings; the cell's
element counts are pinned; scenario numbers reach the compiled model."""


import mujoco
import numpy as np
import pytest

from conftest import DEFAULT, ROOT, SCENARIOS
from twin.cell import build_cell
from twin.cell.counts import model_counts
from twin.cell.layout import feature_points, hexapod_nominal
from twin.scenario import parse_scenario

SCENES = sorted((ROOT / "models" / "mjcf").glob("*/scene.xml"))


def _step_without_warnings(model, data, seconds=1.0):
    mujoco.mj_step(model, data, nstep=int(round(seconds / model.opt.timestep)))
    assert not data.warning.number.any(), data.warning.number
    assert np.all(np.isfinite(data.qpos))


@pytest.mark.parametrize("scene", SCENES, ids=lambda p: p.parent.name)
def test_scene_compiles_and_steps(scene):
    model = mujoco.MjModel.from_xml_path(str(scene))
    data = mujoco.MjData(model)
    _step_without_warnings(model, data)
    names = [model.body(i).name for i in range(1, model.nbody)]
    assert all(names), "every body is named"


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.name)
def test_scenario_cell_steps_and_holds(path):
    from twin.scenario import load_scenario

    scenario = load_scenario(path)
    if scenario.job == "inspect":
        from twin.cell.inspection import build_inspection_cell

        cell = build_inspection_cell(scenario)
        cell.park(True)
        cell.step(int(round(1.0 / cell.model.opt.timestep)))  # raises on any MuJoCo warning
        # the parked AGV holds still with its gantry at rest
        assert np.abs(cell.data.qvel).max() < 1e-3
        return
    cell = build_cell(scenario)
    T0 = cell.T_world_part_true()
    _step_without_warnings(cell.model, cell.data, 1.0 + scenario.agv.settle_s)
    T1 = cell.T_world_part_true()
    _step_without_warnings(cell.model, cell.data, 0.5)
    # With every set-point at 0 the loaded hexapod holds its initial pose: exactly with rigid
    # legs on a welded AGV; otherwise it settles by the legs' static deflection (~20 µm) and the
    # AGV's on its wheels (2.2 t on 4 × 5 N/µm: 1.1 mm; tests/test_physical_world.py), then
    # holds still.
    rigid = not scenario.hexapod.leg_stiffness_n_per_um and not scenario.agv.wheel_stiffness_n_per_um
    assert np.linalg.norm(T1[:3, 3] - T0[:3, 3]) < (1e-6 if rigid else 1.5e-3)
    assert np.linalg.norm(cell.T_world_part_true()[:3, 3] - T1[:3, 3]) < 1e-6
    assert cell.leg_joint_residual() < 1e-6


def test_cell_counts_pinned(default_scenario):
    counts = model_counts(build_cell(default_scenario).model)
    assert counts == {
        # world, 6 transmitters, tracker, hexapod base + 6 × (leg, rod) + platform,
        # part + its root and tip halves + 3 lugs, fixture + 3 forks + 12 plungers
        "bodies": 44,
        # 6 × (2 universal hinges + slide + series spring) + platform free joint + 12 plunger
        # slides + 2 × 3 wing hinges + the AGV's 6 on its wheels
        "joints": 49,
        "dofs": 54,
        "actuators": 18,   # leg servos (pid) + plunger air retracts
        "controls": 24,    # position + velocity set-point per pid, one per air retract
        "equalities": 6,   # leg-to-platform ball joints
        "cameras": 6,      # 3 measurement + 3 monitoring
        "sensors": 18,     # leg encoders + plunger readings
        "sites": 56,        # + the fixture's iGPS receivers P_F1..4
        "geoms": 99,       # + 12 plunger rods and 12 tips; the wing box in 3 (centre, root, tip)
        "meshes": 2,
    }


def test_standalone_hexapod_is_the_default_machine(default_scenario):
    """models/mjcf/hexapod/hexapod.xml carries the default nominal geometry."""
    model = mujoco.MjModel.from_xml_path(str(ROOT / "models/mjcf/hexapod/hexapod.xml"))
    g = hexapod_nominal(default_scenario.hexapod)
    for k in range(6):
        np.testing.assert_allclose(model.body_pos[model.body(f"leg{k + 1}").id], g.base_anchors[k], atol=1e-8)
        np.testing.assert_allclose(model.site_pos[model.site(f"platform_anchor{k + 1}").id],
                                   g.platform_anchors[k], atol=1e-8)


def test_scenario_numbers_reach_the_model():
    text = DEFAULT.read_text()
    base = build_cell(parse_scenario(text))
    changed = build_cell(parse_scenario(
        text.replace("mass_kg = 400.0", "mass_kg = 550.0")
            .replace("hole_diameter_mm = 30.0", "hole_diameter_mm = 26.0")
            .replace('"30 f7"', '"26 f7"').replace('"30 H8"', '"26 H8"')   # the joint's fit follows its holes
            .replace("camera_distance_mm = 150.0", "camera_distance_mm = 120.0")))
    part = lambda c: c.model.body("part/part").id
    assert np.isclose(changed.model.body_subtreemass[part(changed)] - base.model.body_subtreemass[part(base)], 150.0)
    # The lug mesh's bore radius follows the scenario: the closest vertex to the hole
    # axis (through P_R1 along the part's y) sits at the new hole radius.
    m, d = changed.model, changed.data
    mid, geom = m.mesh("part/lug").id, m.geom("part/lug1_visual").id
    verts = m.mesh_vert[m.mesh_vertadr[mid]: m.mesh_vertadr[mid] + m.mesh_vertnum[mid]]
    world = verts @ d.geom_xmat[geom].reshape(3, 3).T + d.geom_xpos[geom]
    axis = d.xmat[m.body("part/lug1").id].reshape(3, 3)[:, 1]  # the lug's hole axis, as built
    rel = world - d.site_xpos[m.site("part/P_R1").id]
    radii = np.linalg.norm(rel - np.outer(rel @ axis, axis), axis=1)
    assert np.isclose(radii.min(), 0.013, atol=1e-6)
    cam = lambda c: c.model.cam_pos[c.model.camera("fixture/fork1_measure").id]
    assert np.isclose(np.linalg.norm(cam(changed)), 0.120) and np.isclose(np.linalg.norm(cam(base)), 0.150)


def test_feature_sites_match_layout(ideal_scenario):
    cell = build_cell(ideal_scenario)
    f = feature_points(ideal_scenario)
    T = cell.T_world_part_true()
    for name, p in f.named().items():
        x = cell.data.site_xpos[cell.model.site(f"part/{name}").id]
        np.testing.assert_allclose(x, T[:3, :3] @ p + T[:3, 3], atol=1e-12)
