"""The simulated cell: scenario → layout → composed MuJoCo model and its state.

`build_cell(scenario)` is the one entry point. The returned `Cell` owns the model and
data, the run's random streams, and the ground truth (true poses straight from MuJoCo).
Jobs and instruments read the world through it; solvers get measurements only.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from twin.cell.compose import compile_spec, compose_cell
from twin.cell.layout import CellLayout, build_layout
from twin.errors import ModelError
from twin.seeding import streams
from twin.transforms import T_from_mujoco, inv_T


@dataclasses.dataclass
class Cell:
    scenario: object
    seed: int
    layout: CellLayout
    spec: mujoco.MjSpec
    model: mujoco.MjModel
    data: mujoco.MjData
    rng: dict[str, np.random.Generator]

    def __post_init__(self) -> None:
        m = self.model
        # Names resolved to ids once, never inside the loop.
        self.platform_body = m.body("hexapod/platform").id
        self.part_body = m.body("part/part").id
        self.leg_top_sites = np.array([m.site(f"hexapod/leg{k}_top").id for k in range(1, 7)])
        self.platform_anchor_sites = np.array(
            [m.site(f"hexapod/platform_anchor{k}").id for k in range(1, 7)])

    # ------------------------------------------------------------------ stepping

    def step(self, n: int = 1) -> None:
        """Advance the physics n steps; any MuJoCo warning is a `ModelError`."""
        mujoco.mj_step(self.model, self.data, nstep=n)
        self.raise_on_warning()

    def raise_on_warning(self) -> None:
        counts = self.data.warning.number
        if counts.any():
            names = [mujoco.mjtWarning(i).name for i, c in enumerate(counts) if c]
            raise ModelError(f"MuJoCo warning at t = {self.data.time:.3f} s: {', '.join(names)}")

    # ------------------------------------------------------------------ ground truth

    def T_world_platform_true(self) -> np.ndarray:
        d = self.data
        return T_from_mujoco(d.xpos[self.platform_body], d.xmat[self.platform_body])

    def T_world_part_true(self) -> np.ndarray:
        d = self.data
        return T_from_mujoco(d.xpos[self.part_body], d.xmat[self.part_body])

    def T_base_platform_true(self) -> np.ndarray:
        """True platform pose in the true (as-parked) base frame."""
        return inv_T(self.layout.T_world_base_true) @ self.T_world_platform_true()

    def leg_joint_residual(self) -> float:
        """Largest gap [m] between a leg's top and its platform ball (constraint violation)."""
        x = self.data.site_xpos
        return float(np.max(np.linalg.norm(x[self.leg_top_sites] - x[self.platform_anchor_sites], axis=1)))


def build_cell(scenario, *, seed: int | None = None) -> Cell:
    """Compose and compile the cell for `scenario` (its seed unless `seed` is given)."""
    seed = scenario.seed if seed is None else seed
    rng = streams(seed)
    layout = build_layout(scenario, rng["hexapod_geometry"], rng["agv"])
    spec = compose_cell(scenario, layout)
    model = compile_spec(spec, scenario.path)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    cell = Cell(scenario, seed, layout, spec, model, data, rng)
    if cell.leg_joint_residual() > 1e-9:
        raise ModelError(f"{scenario.path}: composed hexapod does not close at home "
                         f"({cell.leg_joint_residual():.3g} m)")
    return cell


__all__ = ["Cell", "build_cell"]
