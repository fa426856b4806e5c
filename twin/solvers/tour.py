"""Closed measurement tours (gantry paper eq. 4, SPEC §5.4).

Methods (all take a symmetric distance matrix and a seeded generator):

- ``ga-aco``: the paper's genetic–ant-colony hybrid. A genetic algorithm (population m,
  order crossover with probability Pc, inversion mutation with probability Pm) finds good
  tours fast; its best tours are turned into the initial pheromone; an ant colony
  (pheromone weight γ, visibility weight ε, deposit Q, local and global evaporation ρ, θ)
  refines them. The paper's settings are the defaults (m = 100, Pc = 0.7, Pm = 0.1,
  γ = 1, ε = 5, Q = 100, ρ = θ = 0.5); it gives no generation or iteration counts, so
  those are parameters here.
- ``ga-aco+ls`` (default): the same, then iterated local search — 2-opt and Or-opt moves
  on 10-nearest-neighbour lists with don't-look bits, perturbed by double-bridge kicks
  (the core of LKH-style improvement without its 5-opt moves).
- ``nn+ls``: nearest-neighbour start and the same local search, for comparison.
- ``nn``: nearest neighbour only (a baseline).

Every method returns the order as a permutation starting at point 0, so a tour depends
only on the points and the seed.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from twin.kernel.errors import SolverError

METHODS = ("ga-aco+ls", "ga-aco", "nn+ls", "nn")
NEIGHBOURS = 10


@dataclasses.dataclass(frozen=True)
class GaAcoParams:
    population: int = 100          # m: GA population and number of ants
    crossover: float = 0.7         # Pc
    mutation: float = 0.1          # Pm
    pheromone_weight: float = 1.0  # γ
    visibility_weight: float = 5.0  # ε
    deposit: float = 100.0         # Q
    local_evaporation: float = 0.5   # ρ
    global_evaporation: float = 0.5  # θ
    generations: int = 150         # GA generations (not given by the paper)
    iterations: int = 60           # ACO iterations (not given by the paper)
    elite: int = 10                # GA tours that seed the pheromone


@dataclasses.dataclass(frozen=True)
class Tour:
    order: np.ndarray   # permutation of the point indices, starting at 0
    length: float       # closed length, in the distance matrix's unit
    method: str


def distance_matrix(points: np.ndarray, rounding: str | None = None) -> np.ndarray:
    """Euclidean distances between points (n, d); ``rounding="nint"`` rounds each to the
    nearest integer as TSPLIB's EUC_2D does (compare with its optimal lengths like with like)."""
    p = np.asarray(points, float)
    D = np.sqrt(((p[:, None, :] - p[None, :, :]) ** 2).sum(axis=-1))
    return np.floor(D + 0.5) if rounding == "nint" else D


def tour_length(D: np.ndarray, order: np.ndarray) -> float:
    order = np.asarray(order)
    return float(D[order, np.roll(order, -1)].sum())


def _canonical(order: np.ndarray) -> np.ndarray:
    order = np.asarray(order)
    k = int(np.flatnonzero(order == 0)[0])
    order = np.roll(order, -k)
    if len(order) > 2 and order[-1] < order[1]:   # one of the two directions, fixed
        order = np.concatenate([[0], order[:0:-1]])
    return order


def solve(D: np.ndarray, method: str = "ga-aco+ls", rng: np.random.Generator | None = None,
          params: GaAcoParams = GaAcoParams(), kicks: int | None = None) -> Tour:
    """A closed tour through all points of the distance matrix D (n, n)."""
    if method not in METHODS:
        raise SolverError(f"unknown tour method {method!r}; choose one of {', '.join(METHODS)}")
    D = np.asarray(D, float)
    n = len(D)
    if D.shape != (n, n) or not np.all(np.isfinite(D)):
        raise SolverError("the distance matrix must be square and finite")
    if n < 3:
        order = np.arange(n)
        return Tour(order, tour_length(D, order) if n else 0.0, method)
    rng = rng if rng is not None else np.random.default_rng(0)
    if method.startswith("nn"):
        order = nearest_neighbour(D)
    else:
        order = ga_aco(D, rng, params)
    if method.endswith("+ls"):
        order = iterated_local_search(D, order, rng, kicks=kicks if kicks is not None else 20 * n)
    order = _canonical(order)
    return Tour(order, tour_length(D, order), method)


def nearest_neighbour(D: np.ndarray, start: int = 0) -> np.ndarray:
    n = len(D)
    visited = np.zeros(n, bool)
    order = [start]
    visited[start] = True
    for _ in range(n - 1):
        d = np.where(visited, np.inf, D[order[-1]])
        nxt = int(np.argmin(d))
        order.append(nxt)
        visited[nxt] = True
    return np.array(order)


# --- the paper's GA–ACO ------------------------------------------------------------------

def _lengths(D, pop):
    return D[pop, np.roll(pop, -1, axis=1)].sum(axis=1)


def _order_crossover(a, b, rng):
    """OX: a slice of parent a, the rest in parent b's order."""
    n = len(a)
    i, j = sorted(rng.choice(n, 2, replace=False))
    child = -np.ones(n, int)
    child[i:j] = a[i:j]
    taken = np.zeros(n, bool)
    taken[a[i:j]] = True
    rest = b[~taken[b]]
    child[np.r_[j:n, 0:i]] = rest[: n - (j - i)]
    return child


def genetic(D: np.ndarray, rng: np.random.Generator, params: GaAcoParams) -> np.ndarray:
    """Final GA population (m, n), best first."""
    n, m = len(D), params.population
    pop = np.array([rng.permutation(n) for _ in range(m)])
    for _ in range(params.generations):
        L = _lengths(D, pop)
        # binary tournament selection, elitism of the best tour
        a, b = rng.integers(0, m, (2, m))
        parents = pop[np.where(L[a] < L[b], a, b)]
        children = parents.copy()
        for k in range(0, m - 1, 2):
            if rng.random() < params.crossover:
                children[k] = _order_crossover(parents[k], parents[k + 1], rng)
                children[k + 1] = _order_crossover(parents[k + 1], parents[k], rng)
        for k in range(m):
            if rng.random() < params.mutation:
                i, j = sorted(rng.choice(n, 2, replace=False))
                children[k, i:j + 1] = children[k, i:j + 1][::-1]
        children[0] = pop[int(np.argmin(L))]
        pop = children
    return pop[np.argsort(_lengths(D, pop))]


def ga_aco(D: np.ndarray, rng: np.random.Generator, params: GaAcoParams = GaAcoParams()) -> np.ndarray:
    """The paper's hybrid: GA tours → initial pheromone → ant colony. Best tour found."""
    n, m = len(D), params.population
    ga = genetic(D, rng, params)
    scale = float(np.mean(D[D > 0]))          # Q/L in the unit of the data, made scale-free
    q = params.deposit / (n * scale)
    tau0 = q / 10.0
    tau = np.full((n, n), tau0)
    for tour in ga[: params.elite]:           # GA solution → initial pheromone distribution
        L = tour_length(D, tour)
        i, j = tour, np.roll(tour, -1)
        tau[i, j] += params.deposit / L * scale / n
        tau[j, i] = tau[i, j]
    with np.errstate(divide="ignore"):
        eta = np.where(D > 0, scale / D, 0.0) ** params.visibility_weight
    best = ga[0]
    best_len = tour_length(D, best)
    rows = np.arange(m)
    for _ in range(params.iterations):
        attract = tau ** params.pheromone_weight * eta
        tours = np.empty((m, n), int)
        tours[:, 0] = rng.integers(0, n, m)
        allowed = np.ones((m, n), bool)
        allowed[rows, tours[:, 0]] = False
        for step in range(1, n):
            w = attract[tours[:, step - 1]] * allowed
            cum = np.cumsum(w, axis=1)
            total = cum[:, -1]
            r = rng.random(m) * total
            nxt = np.minimum((cum < r[:, None]).sum(axis=1), n - 1)
            # an ant whose weights all vanished (underflow) takes any allowed point
            dead = total <= 0
            if dead.any():
                nxt[dead] = np.argmax(allowed[dead], axis=1)
            tours[:, step] = nxt
            allowed[rows, nxt] = False
        L = _lengths(D, tours)
        i, j = tours.ravel(), np.roll(tours, -1, axis=1).ravel()
        # local evaporation on every used edge (ρ), towards τ0
        used = np.zeros((n, n), bool)
        used[i, j] = used[j, i] = True
        tau[used] = (1 - params.local_evaporation) * tau[used] + params.local_evaporation * tau0
        k = int(np.argmin(L))
        if L[k] < best_len:
            best, best_len = tours[k].copy(), float(L[k])
        # global update on the best-so-far tour (θ)
        bi, bj = best, np.roll(best, -1)
        tau *= 1 - params.global_evaporation
        tau[bi, bj] += params.global_evaporation * params.deposit / best_len * scale / n
        tau[bj, bi] = tau[bi, bj]
        tau = np.maximum(tau, tau0 * 1e-3)
    return best


# --- local search: 2-opt and Or-opt with neighbour lists, double-bridge kicks ------------

class _LocalSearch:
    def __init__(self, D: np.ndarray):
        self.D = D
        self.n = len(D)
        k = min(NEIGHBOURS, self.n - 1)
        self.nbr = np.argsort(D, axis=1)[:, 1:k + 1].tolist()
        self.Dl = D.tolist()

    def run(self, order: list[int], active: set[int] | None = None) -> list[int]:
        n, D = self.n, self.Dl
        pos = [0] * n
        for i, c in enumerate(order):
            pos[c] = i
        queue = list(range(n)) if active is None else list(active)
        inq = [False] * n
        for c in queue:
            inq[c] = True

        def reverse(i, j):  # reverse order[i..j] (cyclic), the shorter way
            length = (j - i) % n + 1
            if 2 * length > n:
                i, j = (j + 1) % n, (i - 1) % n
                length = n - length
            for _ in range(length // 2):
                a, b = order[i], order[j]
                order[i], order[j] = b, a
                pos[b], pos[a] = i, j
                i, j = (i + 1) % n, (j - 1) % n

        def push(*cs):
            for c in cs:
                if not inq[c]:
                    inq[c] = True
                    queue.append(c)

        while queue:
            a = queue.pop()
            inq[a] = False
            improved = False
            for direction in (1, -1):
                pa = pos[a]
                sa = order[(pa + direction) % n]
                d_asa = D[a][sa]
                for c in self.nbr[a]:
                    g1 = d_asa - D[a][c]
                    if g1 <= 1e-12:
                        break
                    pc = pos[c]
                    sc = order[(pc + direction) % n]
                    if c == sa or sc == a:
                        continue
                    gain = g1 + D[c][sc] - D[sa][sc]
                    if gain > 1e-10:
                        if direction == 1:
                            reverse((pa + 1) % n, pc)
                        else:
                            reverse(pc, (pa - 1) % n)
                        push(a, sa, c, sc)
                        improved = True
                        break
                if improved:
                    break
            if improved:
                continue
            # Or-opt: move the segment of 1..3 points starting at a (forward) next to a
            # neighbour c, in either orientation
            for seg in (1, 2, 3):
                if seg + 3 > n:
                    break
                pa = pos[a]
                s_first, s_last = a, order[(pa + seg - 1) % n]
                prev, nxt = order[(pa - 1) % n], order[(pa + seg) % n]
                remove_gain = D[prev][s_first] + D[s_last][nxt] - D[prev][nxt]
                seg_set = {order[(pa + t) % n] for t in range(seg)}
                for end in (s_first, s_last):
                    for c in self.nbr[end]:
                        if c in seg_set:
                            continue
                        d_add = D[end][c]
                        if d_add >= remove_gain:
                            break
                        for cn in (order[(pos[c] + 1) % n], order[(pos[c] - 1) % n]):
                            if cn in seg_set:
                                continue
                            other = s_last if end == s_first else s_first
                            gain = remove_gain - (d_add + D[other][cn] - D[c][cn])
                            if gain > 1e-10:
                                self._move_segment(order, pos, pa, seg, c, cn, end)
                                push(prev, nxt, s_first, s_last, c, cn)
                                improved = True
                                break
                        if improved:
                            break
                    if improved:
                        break
                if improved:
                    break
            if improved:
                push(a)
        return order

    def _move_segment(self, order, pos, pa, seg, c, cn, end):
        """Remove order[pa..pa+seg−1] and reinsert it between c and cn with `end` next to c."""
        n = self.n
        segment = [order[(pa + t) % n] for t in range(seg)]
        rest = [order[(pa + seg + t) % n] for t in range(n - seg)]
        i, j = rest.index(c), rest.index(cn)
        if end == segment[0]:
            segment = segment[::-1]    # segment[-1] == end sits next to c
        if (i + 1) % len(rest) == j:   # c then cn: insert c, segment(ending at end)…
            new = rest[: i + 1] + segment[::-1] + rest[i + 1:]
        else:                          # cn then c
            new = rest[: j + 1] + segment + rest[j + 1:]
        order[:] = new
        for k, city in enumerate(order):
            pos[city] = k


def iterated_local_search(D: np.ndarray, order: np.ndarray, rng: np.random.Generator,
                          kicks: int) -> np.ndarray:
    """2-opt + Or-opt to a local optimum, then `kicks` double-bridge perturbations, each
    followed by local search from the touched points and kept if not longer."""
    ls = _LocalSearch(D)
    best = ls.run(list(map(int, order)))
    best_len = tour_length(D, np.array(best))
    n = len(best)
    if n < 8:
        return np.array(best)
    for _ in range(kicks):
        # double bridge on a local window: A B C D → A C B D
        i = int(rng.integers(0, n))
        span = min(n - 1, 50)
        cuts = np.sort(rng.choice(np.arange(1, span), 3, replace=False))
        t = best[i:] + best[:i]
        p1, p2, p3 = (int(c) for c in cuts)
        cand = t[:p1] + t[p2:p3] + t[p1:p2] + t[p3:]
        touched = {t[p1 - 1], t[p1], t[p2 - 1], t[p2], t[p3 - 1], t[p3 % n]}
        cand = ls.run(cand, touched)
        L = tour_length(D, np.array(cand))
        if L <= best_len + 1e-12:
            best, best_len = cand, L
    return np.array(best)
