"""The search: scipy's differential evolution (Storn & Price; `scipy.optimize`) over the
variables, each candidate scored by its predicted p95 (`jobs.dock.predict`, no simulation),
an infeasible one refused with its reasons; and random feasible layouts in the same bounds,
the baseline a design must beat.

DE because the objective is cheap (≈ 0.4 s), deterministic but not smooth (a transmitter that
stops seeing a receiver changes the network), some variables are integers or choices
(`integrality`), and the bounds are boxes; it needs no gradient."""

from __future__ import annotations

import dataclasses
import time

import numpy as np
from scipy.optimize import differential_evolution

from twin.kernel.errors import ScenarioError, TwinError
from twin.jobs.dock.predict import predict
from twin.scenario import load_scenario

#: What `--objective` may name: the predicted p95 [mm] it minimises.
OBJECTIVES = {
    "coaxiality_above_floor": ("the worst joint's coaxiality above its floor (the docking's own share)",
                               "coaxiality_above_floor_p95_mm"),
    "worst_coaxiality": ("the worst joint's coaxiality", "worst_coaxiality_p95_mm"),
    "worst_kc": ("the worst key characteristic", "worst_kc_p95_mm"),
}
#: What an infeasible candidate scores [mm]: far above any feasible one, more for more reasons.
INFEASIBLE = 1e3
#: Population per variable (scipy's `popsize`).
POPULATION = 8


@dataclasses.dataclass
class Evaluation:
    values: dict                  # key → scenario value
    objective: float              # [mm]; INFEASIBLE + n for n reasons
    prediction: dict | None       # `Prediction.as_dict_mm`
    violations: list[str]


class Objective:
    """f(x) over the optimiser's coordinates, every evaluation kept (a cache: integer and
    choice coordinates repeat)."""

    def __init__(self, scenario: str, variables, objective: str, min_transmitters: int, hold: tuple = ()):
        for name in (objective, *hold):
            if name not in OBJECTIVES:
                raise TwinError(f"--objective/--hold {name!r}: choose one of {', '.join(OBJECTIVES)}")
        self.scenario, self.variables, self.key = scenario, variables, OBJECTIVES[objective][1]
        self.min_transmitters = min_transmitters
        self.hold = {OBJECTIVES[h][1]: None for h in hold}   # figure → the base's predicted p95 (set by `hold_at`)
        self.cache: dict[tuple, Evaluation] = {}
        self.history: list[Evaluation] = []

    def values(self, x) -> dict:
        return {v.key: v.value(xi) for v, xi in zip(self.variables, x)}

    def evaluate(self, values: dict) -> Evaluation:
        key = tuple(sorted((k, repr(v)) for k, v in values.items()))
        if key not in self.cache:
            try:
                s = load_scenario(self.scenario, values)
                p = predict(s, self.min_transmitters)
                bad = p.violations
                pred = p.as_dict_mm() if p.predicted is not None else None
            except ScenarioError as exc:
                bad, pred = [str(exc)], None
            for k, limit in self.hold.items():
                if pred is not None and limit is not None and pred[k] > limit + 1e-6:
                    bad = [f"{k.removesuffix('_p95_mm')} would rise above the base's: predicted p95 "
                           f"{pred[k]:.4f} mm against {limit:.4f} mm (--hold)"]
                    pred = None
            f = pred[self.key] if pred is not None else INFEASIBLE + len(bad)
            self.cache[key] = Evaluation(dict(values), float(f), pred, bad)
        e = self.cache[key]
        self.history.append(e)
        return e

    def __call__(self, x) -> float:
        return self.evaluate(self.values(x)).objective

    def hold_at(self, base: Evaluation) -> None:
        """The figures `--hold` keeps may not rise above the base layout's prediction."""
        self.hold = {k: base.prediction[k] for k in self.hold}


def prune(f: Objective, values: dict, base: dict, tolerance: float = 1e-4) -> dict:
    """The design without the changes that do not matter: each changed key put back to the
    base's value, in turn, where the objective rises by no more than `tolerance` [mm] (a key the
    objective cannot see stays as built)."""
    best = dict(values)
    f_best = f.evaluate(best).objective
    for k in list(best):
        if best[k] == base[k]:
            continue
        trial = best | {k: base[k]}
        e = f.evaluate(trial)
        if not e.violations and e.objective <= f_best + tolerance:
            best, f_best = trial, min(f_best, e.objective)
    return best


def optimise(f: Objective, evaluations: int, seed: int) -> dict:
    """Differential evolution from the base layout (one member of the first population), about
    `evaluations` predictions; the best per generation for the convergence plot."""
    d = len(f.variables)
    gens = max(1, evaluations // (POPULATION * d) - 1)
    bounds = [v.bounds for v in f.variables]
    x0 = np.array([v.coordinate(v.base) for v in f.variables])
    x0 = np.clip(x0, [b[0] for b in bounds], [b[1] for b in bounds])
    best: list[float] = []

    def callback(intermediate_result):
        best.append(float(intermediate_result.fun))

    t = time.perf_counter()
    res = differential_evolution(f, bounds, maxiter=gens, popsize=POPULATION, seed=seed, x0=x0, polish=False,
                                 integrality=[v.integral for v in f.variables], callback=callback, tol=1e-6)
    return {"x": list(map(float, res.x)), "fun": float(res.fun), "generations": int(res.nit),
            "evaluations": len(f.history), "distinct": len(f.cache), "best_per_generation": best,
            "seconds": time.perf_counter() - t, "message": str(res.message)}


def random_layouts(f: Objective, n: int, seed: int, max_draws: int = 2000) -> list[Evaluation]:
    """`n` feasible layouts drawn uniformly in the bounds (infeasible ones drawn again)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(max_draws):
        x = [rng.uniform(*v.bounds) if not v.integral else rng.integers(int(v.bounds[0]), int(v.bounds[1]) + 1)
             for v in f.variables]
        e = f.evaluate(f.values(x))
        if not e.violations:
            out.append(e)
            if len(out) == n:
                break
    return out
