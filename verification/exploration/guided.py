"""Robustness-guided falsification: a uniform start, then mutation of the lowest-margin scenarios.

The ARCH-COMP falsification tools (S-TaLiRo's simulated annealing, Breach's global Nelder-Mead
with a quasi-random start) sample the input space at random first and spend the rest of the
budget searching around the scenarios of lowest robustness. This module is that search over the
suite's scenario generators (:mod:`.strategies`), judged by the requirement's own criteria (the
STL robustness and the threshold margins, normalised, as ``verify run`` gives them):

* Genotype: a scenario is the vector of unit genes ``u in [0, 1)`` that :func:`.strategies.scenario`
  reads in order through :class:`.strategies.VectorDraw` (a float in [lo, hi] is lo + u (hi - lo),
  one of n options is option floor(u n), a count likewise). A small change of a gene is a small
  change of one drawn value; a large one may change a shape, and the genes after it are then read
  for the new shape's values.
* Start: the first ``n0 = max(5, budget // 3)`` scenarios are exactly the uniform sampler's first
  ``n0`` (same seed, same genes: ``UniformDraw(seed * 1_000_003 + i)``).
* Then steps go in cycles of four: mutate, edge draw, mutate, the uniform sampler's next draw.
  A mutation starts from an elite: the scenario of lowest margin of one criterion, the criteria
  taken in turn among those whose margin has differed between scenarios. A criterion whose
  margin has been the same on every scenario (a boolean at +1 everywhere, a hold that never
  moved) gives no direction: with no such criterion the mutation steps are uniform draws.
* Edge draw (the corner samples of Breach, the boundary values Hypothesis favours): each gene is
  0 (the low end of its range, the first option), the top of its range or 1/2 (the middle: a
  symmetric load's zero, a tolerance's nominal value) with probability 1/4 each, else uniform.
  Robustness gives no direction toward a boolean failure (a monitor that fires early under the
  heaviest load); the envelope's edges are where such failures sit.
* Mutation: every value gene moves by a normal step of size sigma and is reflected into [0, 1);
  a shape gene (a choice, a count) is redrawn with probability 1/10, else kept, so most children
  keep their parent's shapes and move its values. sigma (per criterion, from 0.1) grows x1.5 when
  the child's margin is below its elite's and shrinks x0.6 otherwise, within [0.005, 0.5]: a
  success rule like the ES 1/5 rule, shrinking faster, since the budget leaves a handful of
  mutations per criterion (tuned on synthetic narrow bands: tests/test_explore_guided.py).
* Every scenario simulated counts against the budget, invalid ones included. The search stops at
  the first falsification unless the task asks for the worst margin over the whole budget.
* Shrink (after the search, not counted in it, as Hypothesis' shrink phase): the first falsifying
  scenario's genes are moved, one at a time and in order, toward the gene of their simplest value
  (:class:`.strategies.VectorDraw`: a value toward the point of its range nearest zero, a tolerance
  toward nominal, a choice or a count toward its first option): all the way, else half, else a quarter
  of the way.
  A move is kept when the scenario still breaks one of the criteria the first one broke. Passes
  repeat until one keeps nothing, within ``profile.max_shrinks`` simulations (a count, never a clock,
  so the counterexample does not depend on the machine's load). The counterexample is the last kept
  scenario, with its own reasons (the failing sub-formula and its time); written as a case, it replays
  to the same verdict.
"""
from __future__ import annotations

import math
import random

from thsa_verify.verification.exploration.strategies import UniformDraw, VectorDraw, scenario

START_FRACTION = 3       # n0 = budget // START_FRACTION uniform draws first ...
MIN_START = 5            # ... and at least this many
CYCLE = ("mutate", "edge", "mutate", "uniform")   # after the start
TOP = math.nextafter(1.0, 0.0)
SIGMA0, SIGMA_MIN, SIGMA_MAX = 0.1, 0.005, 0.5
SUCCESS_UP, FAILURE_DOWN = 1.5, 0.6
SHAPE_RATE = 0.1
FLAT = 1e-9              # margins closer than this are the same margin
SHRINK_STEPS = (1.0, 0.5, 0.25)  # a shrink move takes a gene this fraction of the way to its simplest value


def uniform_draw(seed: int, i: int, domain, bands) -> tuple[dict, VectorDraw]:
    """The uniform sampler's ``i``-th scenario of ``seed`` and the draw that read its genes."""
    d = UniformDraw(seed * 1_000_003 + i)
    return scenario(d, domain, bands), d


def edge_gene(rng: random.Random) -> float:
    r = rng.random()
    return 0.0 if r < 0.25 else TOP if r < 0.5 else 0.5 if r < 0.75 else rng.random()


def mutate(genes: list[float], kinds: list[str], sigma: float, rng: random.Random) -> list[float]:
    """A child of ``genes``: value genes ('f') moved by N(0, sigma) reflected into [0, 1), shape genes
    ('c') redrawn with probability SHAPE_RATE."""
    out = list(genes)
    for i, k in enumerate(kinds):
        if k == "c":
            if rng.random() < SHAPE_RATE:
                out[i] = rng.random()
            continue
        u = abs(out[i] + rng.gauss(0.0, sigma)) % 2.0
        out[i] = min(2.0 - u if u >= 1.0 else u, TOP)
    return out


class GuidedSearch:
    """The search state of one task: the archive of (genes, margins per criterion) and the step sizes."""

    def __init__(self, task, explorer, bands):
        self.task, self.ex, self.bands = task, explorer, bands
        self.seed = task.seed if task.seed is not None else 0
        self.rng = random.Random(self.seed * 7919 + 17)   # mutations and edge draws; the uniform stream is untouched by them
        self.archive: list[tuple[tuple[list[float], list[str]], list[float]]] = []  # ((genes, kinds), margins)
        self.sigma = [SIGMA0] * len(task.criteria)
        self.next_uniform = 0
        self.turn = 0
        self.log: list[str] = []  # one word per step: 'uniform', 'edge' or 'mutate:<criterion index>'

    def informative(self) -> list[int]:
        out = []
        for k in range(len(self.task.criteria)):
            vals = [m[k] for _g, m in self.archive if math.isfinite(m[k])]
            if vals and max(vals) - min(vals) > FLAT:
                out.append(k)
        return out

    def elite(self, k: int) -> tuple[tuple[list[float], list[str]], float]:
        """((genes, kinds), margin) of the lowest margin of criterion k seen so far."""
        best = min(range(len(self.archive)), key=lambda j: (self.archive[j][1][k], -j))  # ties: the latest
        genotype, margins = self.archive[best]
        return genotype, margins[k]

    def step(self, n: int) -> None:
        """Simulate the ``n``-th scenario of the search (0-based)."""
        start = max(MIN_START, self.task.examples // START_FRACTION)
        kind = "uniform" if n < start else CYCLE[(n - start) % len(CYCLE)]
        if kind == "edge":
            d = VectorDraw((), self.rng, lambda: edge_gene(self.rng))
            body = scenario(d, self.task.domain, self.bands)
            self.log.append("edge")
            self._record(d, self.ex.run(body), None, None)
            return
        crit = self.informative() if kind == "mutate" else []
        if not crit:
            body, d = uniform_draw(self.seed, self.next_uniform, self.task.domain, self.bands)
            self.next_uniform += 1
            self.log.append("uniform")
            self._record(d, self.ex.run(body), None, None)
            return
        k = crit[self.turn % len(crit)]
        self.turn += 1
        (genes, kinds), parent_margin = self.elite(k)
        d = VectorDraw(mutate(genes, kinds, self.sigma[k], self.rng), self.rng)
        body = scenario(d, self.task.domain, self.bands)
        self.log.append(f"mutate:{k}")
        self._record(d, self.ex.run(body), k, parent_margin)

    def _record(self, d: VectorDraw, out, k, parent_margin) -> None:
        margins = None if out is None else list(self.ex.last_margins)
        if margins is not None:
            self.archive.append(((list(d.genes), list(d.kinds)), margins))
        if k is not None:
            better = margins is not None and margins[k] < parent_margin
            self.sigma[k] = min(SIGMA_MAX, max(SIGMA_MIN, self.sigma[k] * (SUCCESS_UP if better else FAILURE_DOWN)))


def failing(margins) -> set[int]:
    return {k for k, m in enumerate(margins) if m < 0}


def shrink(task, ex, bands, genes: list[float], broke: set[int], rng: random.Random) -> tuple | None:
    """Move the genes of a falsifying scenario toward their simplest values while it still breaks one of
    the criteria ``broke`` (module docstring). Returns (body, margin, reasons, kept moves) of the last
    kept scenario, None when no move was kept. Runs in the explorer's shrink phase (not counted in the
    search); at most ``task.profile.max_shrinks`` simulations."""
    budget = task.profile.max_shrinks
    prev_phase, ex.phase = ex.phase, "shrink"
    best, kept, tried = None, 0, set()
    cur = list(genes)
    base = VectorDraw(cur, rng)
    cur_body = scenario(base, task.domain, bands)
    simplest = list(base.simplest)
    cur = list(base.genes)
    try:
        progress = True
        while progress and budget > 0:
            progress = False
            i = 0
            while i < len(cur) and budget > 0:
                target = simplest[i] if i < len(simplest) else 0.0
                for frac in SHRINK_STEPS:
                    u = cur[i] + frac * (target - cur[i])
                    if abs(u - cur[i]) < 1e-12:
                        break
                    child = cur[:i] + [min(u, TOP)] + cur[i + 1:]
                    d = VectorDraw(child, rng)
                    body = scenario(d, task.domain, bands)
                    key = repr(body)
                    if body == cur_body or key in tried:
                        continue  # the move changed no drawn value (quantisation) or was tried before
                    tried.add(key)
                    budget -= 1
                    out = ex.run(body)
                    if out is not None and out[0] and failing(ex.last_margins) & broke:
                        cur, cur_body, simplest = list(d.genes), body, list(d.simplest)
                        best, kept, progress = (body, out[1], out[2]), kept + 1, True
                        break
                i += 1
    finally:
        ex.phase = prev_phase
    return None if best is None else best + (kept,)


def search_guided(task, ex, bands):
    """The ``guided`` sampler of :func:`.explore.explore_task`: (Falsified or None, seed)."""
    from thsa_verify.verification.exploration.explore import Falsified

    g = GuidedSearch(task, ex, bands)
    first = None
    for n in range(task.examples):
        g.step(n)
        if ex.first_failure is not None and first is None:
            first = (list(g.archive[-1][0][0]), failing(g.archive[-1][1]))  # the falsifying genes (the last recorded)
        if ex.first_failure is not None and not task.continue_after_failure:
            break
    ex.guided_log = g.log
    if ex.first_failure is None:
        return None, g.seed
    ex.shrunk = None
    if first is not None and task.profile.max_shrinks > 0:
        small = shrink(task, ex, bands, first[0], first[1], random.Random(g.seed * 31 + 7))
        if small is not None:
            ex.shrunk = {"moves_kept": small[3], "simulations": ex.shrink_examples}
            return Falsified(*small[:3]), g.seed
    return Falsified(*ex.first_failure), g.seed
