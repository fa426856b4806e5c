"""The docking cell: scenario → layout → composed MuJoCo model and its state.

`build_cell(scenario)` is the one entry point. The returned `Cell` owns the model and
data, the run's random streams, and the ground truth (true poses straight from MuJoCo).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.cell.base import CellBase, compiled
from twin.cell.compose import compose_cell
from twin.cell.layout import CellLayout, build_layout, check_reachable
from twin.kernel.errors import ModelError
from twin.kernel.seeding import resolve_seed, streams
from twin.kernel.transforms import T_from_mujoco, inv_T


@dataclasses.dataclass
class Cell(CellBase):
    layout: CellLayout

    def __post_init__(self) -> None:
        super().__post_init__()
        m = self.model
        # Names resolved to ids once, never inside the loop.
        self.platform_body = m.body("hexapod/platform").id
        self.base_body = m.body("hexapod/base").id
        self.part_body = m.body("part/part").id
        self.leg_top_sites = np.array([m.site(f"hexapod/leg{k}_top").id for k in range(1, 7)])
        self.platform_anchor_sites = np.array(
            [m.site(f"hexapod/platform_anchor{k}").id for k in range(1, 7)])
        self._leg_ends = np.stack([self.leg_top_sites, self.platform_anchor_sites])

    # ------------------------------------------------------------------ ground truth

    def T_world_platform_true(self) -> np.ndarray:
        d = self.data
        return T_from_mujoco(d.xpos[self.platform_body], d.xmat[self.platform_body])

    def T_world_part_true(self) -> np.ndarray:
        d = self.data
        return T_from_mujoco(d.xpos[self.part_body], d.xmat[self.part_body])

    def T_world_base_true(self) -> np.ndarray:
        """Where the hexapod base really is now: as parked, and settled on the AGV's wheels."""
        d = self.data
        return T_from_mujoco(d.xpos[self.base_body], d.xmat[self.base_body])

    def T_base_platform_true(self) -> np.ndarray:
        """True platform pose in the true base frame (where the base is now)."""
        return inv_T(self.T_world_base_true()) @ self.T_world_platform_true()

    def leg_joint_residual(self) -> float:
        """Largest gap [m] between a leg's top and its platform ball (constraint violation)."""
        top, ball = self.data.site_xpos[self._leg_ends]
        d = top - ball
        return float(np.sqrt(np.max(np.sum(d * d, axis=1))))   # the largest norm, one root


def build_cell(scenario, *, seed: int | None = None, edit=None, redraw: dict | None = None) -> Cell:
    """Compose and compile the docking cell for `scenario` (its seed unless `seed` is
    given). `edit(spec)`, if given, changes the composed spec before it is compiled (tests
    add markers and obstacles this way). `redraw`: `seeding.streams`'."""
    check_reachable(scenario)
    seed = resolve_seed(scenario.seed, seed)
    rng = streams(seed, redraw)
    layout = build_layout(scenario, rng.hexapod_geometry, rng.agv_stop, rng.as_built, rng.thermal)
    spec = compose_cell(scenario, layout)
    if edit is not None:
        edit(spec)
    model, data = compiled(spec, scenario.path)
    cell = Cell(scenario, seed, spec, model, data, rng, layout)
    if cell.leg_joint_residual() > 1e-9:
        raise ModelError(f"{scenario.path}: composed hexapod does not close at home "
                         f"({cell.leg_joint_residual():.3g} m)")
    return cell
