"""What both cells share: compiling the composed spec, the run's seed and random streams,
stepping the physics with MuJoCo's warnings turned into errors."""

from __future__ import annotations

import dataclasses

import mujoco

from twin.kernel.errors import ModelError
from twin.kernel.seeding import Streams


def compile_spec(spec: mujoco.MjSpec, what: str) -> mujoco.MjModel:
    """Compile, turning MuJoCo's compiler errors into one-line `ModelError`s."""
    try:
        return spec.compile()
    except ValueError as exc:
        raise ModelError(f"{what}: MuJoCo could not compile the model: {exc}".replace("\n", " ")) from None


def compiled(spec: mujoco.MjSpec, what: str) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The compiled model and its data at the initial state (kinematics computed)."""
    model = compile_spec(spec, what)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


@dataclasses.dataclass
class CellBase:
    """A composed, compiled cell. Jobs and instruments read the world through it; the
    solvers get readings only."""

    scenario: object
    seed: int
    spec: mujoco.MjSpec
    model: mujoco.MjModel
    data: mujoco.MjData
    streams: Streams

    def __post_init__(self) -> None:
        #: called after every `step` call: instruments whose reading depends on the path, not
        #: only the state (a plunger's friction), follow it here
        self.observers: list = []
        # MuJoCo's warning counters, a live view: compared as bytes with all-zero after each
        # step (0.5 µs, where numpy's any() costs 5 µs, a tenth of a step)
        self._warnings = self.data.warning.number
        self._no_warnings = bytes(self._warnings.nbytes)

    def step(self, n: int = 1) -> None:
        """Advance the physics n steps; any MuJoCo warning is a `ModelError`."""
        mujoco.mj_step(self.model, self.data, nstep=n)
        self.raise_on_warning()
        for observe in self.observers:
            observe()

    def raise_on_warning(self) -> None:
        if self._warnings.tobytes() != self._no_warnings:
            counts = self._warnings
            names = [mujoco.mjtWarning(i).name for i, c in enumerate(counts) if c]
            raise ModelError(f"MuJoCo warning at t = {self.data.time:.3f} s: {', '.join(names)}")
