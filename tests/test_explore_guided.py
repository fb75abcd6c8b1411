"""The robustness-guided sampler: genes, mutation, the uniform start, and that guidance finds what uniform misses."""
from __future__ import annotations

import random
from types import SimpleNamespace

import pytest

from thsa_verify.verification.errors import InputError
from thsa_verify.verification.exploration.guided import MIN_START, GuidedSearch, mutate, search_guided
from thsa_verify.verification.exploration.strategies import UniformDraw, VectorDraw, scenario

from test_explore_strategies import domain

BANDS = [("noback.mu_s", 0.0056, 0.007, 0.0084)]


class FakeExplorer:
    """Explorer.run's contract without a simulation: the margins come from ``objective(body)``."""

    def __init__(self, objective):
        self.objective, self.bodies = objective, []
        self.first_failure = None
        self.last_margins: list[float] = []
        self.phase, self.shrink_examples, self.shrunk_bodies = "search", 0, []

    def run(self, body):
        self.last_margins = list(self.objective(body))
        m = min(self.last_margins)
        if self.phase == "shrink":
            self.shrink_examples += 1
            self.shrunk_bodies.append(body)
            return m < 0, m, [f"objective {m:+.4f}"], None
        self.bodies.append(body)
        if m < 0 and self.first_failure is None:
            self.first_failure = (body, m, ["objective below 0"])
        return m < 0, m, [], None


def task(dom, seed, examples=30, criteria=1, max_shrinks=0):
    return SimpleNamespace(domain=dom, seed=seed, examples=examples, criteria=(None,) * criteria, continue_after_failure=False,
                           profile=SimpleNamespace(max_shrinks=max_shrinks, shrink_simulations=150))


def uniform_bodies(dom, seed, n):
    return [scenario(UniformDraw(seed * 1_000_003 + i), dom, BANDS) for i in range(n)]


def test_a_scenario_is_rebuilt_exactly_from_the_genes_it_read():
    dom = domain("tracking")
    for seed in range(20):
        d = UniformDraw(seed)
        body = scenario(d, dom, BANDS)
        assert scenario(VectorDraw(d.genes), dom, BANDS) == body
        assert all(0.0 <= u < 1.0 for u in d.genes)


def test_mutation_moves_some_genes_and_keeps_every_gene_in_the_unit_interval():
    rng = random.Random(3)
    genes, kinds = [0.0, 0.999, 0.5, 0.02, 0.97] * 4, ["f", "f", "c", "f", "c"] * 4
    for sigma in (0.02, 0.2, 0.5, 3.0):
        child = mutate(genes, kinds, sigma, rng)
        assert len(child) == len(genes) and all(0.0 <= u < 1.0 for u in child)
        assert all(c != g for c, g, k in zip(child, genes, kinds) if k == "f")
    kept = [sum(c == g for c, g, k in zip(mutate(genes, kinds, 0.1, rng), genes, kinds) if k == "c") for _ in range(100)]
    assert 0.8 < sum(kept) / (100 * 8) < 0.97  # a shape gene is redrawn one time in ten


def test_on_a_flat_landscape_the_search_draws_the_uniform_samplers_scenarios_in_order():
    dom = domain("tracking")
    ex = FakeExplorer(lambda body: [1.0])
    search_guided(task(dom, 5), ex, BANDS)
    kinds = ex.guided_log
    assert len(ex.bodies) == 30 and kinds[:MIN_START] == ["uniform"] * MIN_START and "mutate:0" not in kinds
    not_edge = [b for b, k in zip(ex.bodies, kinds) if k != "edge"]
    assert not_edge == uniform_bodies(dom, 5, len(not_edge))  # no direction: mutation steps are uniform draws
    assert 0 < kinds.count("edge") < 30


def load_near(target, half_width):
    """Margin of 'the constant load is not within half_width of target' (normalised like a threshold)."""
    return lambda body: [(abs(body["load"]["value"] - target) - half_width) / 29000.0]


def test_guidance_finds_a_narrow_failing_band_that_uniform_draws_miss():
    dom = domain("tracking", load_shapes=("constant",))
    objective = load_near(23456.0, 200.0)  # 400 N of a 58 kN range: 0.7 % of uniform draws
    guided = uniform = 0
    for seed in range(20):
        g = FakeExplorer(objective)
        search_guided(task(dom, seed), g, BANDS)
        guided += g.first_failure is not None
        assert g.bodies[:10] == uniform_bodies(dom, seed, min(10, len(g.bodies)))  # the start is the uniform sampler's
        uniform += any(objective(b)[0] < 0 for b in uniform_bodies(dom, seed, 30))
    assert guided >= 3 * max(uniform, 3), (guided, uniform)  # 9 of 20 against 1 when written


def test_each_criterion_gets_its_own_elite():
    dom = domain("tracking", load_shapes=("constant",))
    ex = FakeExplorer(lambda body: [1.0, (body["load"]["value"] + 29000.0) / 58000.0])  # only the 2nd varies
    g = GuidedSearch(task(dom, 1, criteria=2), ex, BANDS)
    for n in range(20):
        g.step(n)
    assert g.informative() == [1] and "mutate:1" in g.log and "mutate:0" not in g.log
    genes, margin = g.elite(1)
    assert margin == min(m[1] for _g, m in g.archive)


def test_an_unknown_sampler_is_an_input_error():
    from dataclasses import replace

    from thsa_verify.verification.exploration.explore import explore_task, tasks_for
    from thsa_verify.verification.requirements.items import load_requirements

    req = next(r for r in load_requirements().requirements if r.id == "THSA-SAF-003")
    with pytest.raises(InputError, match="unknown sampler 'annealing'"):
        explore_task(replace(tasks_for([req])[0], sampler="annealing"))


def test_a_guided_counterexample_is_shrunk_toward_the_simplest_scenario_that_still_fails():
    """Only a heavy tensile load (> 20 kN) fails: the shrink keeps the failure, takes the values that do not
    matter to their simplest (shortest duration, nominal tolerance), brings the load toward the boundary,
    and stays within its simulation budget."""
    dom = domain("tracking", load_shapes=("constant",))
    objective = lambda body: [(20000.0 - body["load"]["value"]) / 29000.0]  # noqa: E731
    for seed in range(40):
        ex = FakeExplorer(objective)
        found, _ = search_guided(task(dom, seed, max_shrinks=40), ex, BANDS)
        if found is not None and ex.shrunk:
            break
    else:
        pytest.fail("no seed falsified")
    first = ex.first_failure[0]
    assert found.body != first and objective(found.body)[0] < 0 and found.reasons == [f"objective {found.margin:+.4f}"]
    assert 20000.0 < found.body["load"]["value"] <= first["load"]["value"]
    assert found.body["duration_s"] == dom.duration_s[0] and found.body["sets"] == {"noback.mu_s": 0.007}  # nominal
    # (a shape move re-reads the genes after it for the new shape's values, so it is kept only if that scenario fails too)
    assert ex.shrunk["moves_kept"] >= 3 and ex.shrink_examples == len(ex.shrunk_bodies) <= 40
    assert len(ex.bodies) == len(ex.guided_log)   # shrink simulations are not search simulations


def test_the_shrink_keeps_a_move_only_when_a_criterion_the_first_failure_broke_still_fails():
    """Two criteria: the first failure breaks only criterion 0 (load > 20 kN); a move that trades it for a
    failure of criterion 1 (a short run) is not kept."""
    dom = domain("tracking", load_shapes=("constant",))
    objective = lambda body: [(20000.0 - body["load"]["value"]) / 29000.0,  # noqa: E731
                              (body["duration_s"] - dom.duration_s[0] - 0.05) if body["load"]["value"] <= 20000 else 1.0]
    for seed in range(40):
        ex = FakeExplorer(objective)
        found, _ = search_guided(task(dom, seed, criteria=2, max_shrinks=40), ex, BANDS)
        if found is not None and ex.first_failure[0]["duration_s"] > dom.duration_s[0] + 0.1 and objective(ex.first_failure[0])[1] > 0:
            break
    else:
        pytest.fail("no seed falsified")
    assert objective(found.body)[0] < 0    # still criterion 0's failure, never criterion 1's alone
    assert any(objective(b)[0] >= 0 and objective(b)[1] < 0 for b in ex.shrunk_bodies)  # that move was tried and refused


def test_a_shrink_is_bounded_by_simulations_not_by_the_clock(monkeypatch):
    """The counterexample must not depend on the machine's load: with a clock that jumps an hour at every
    reading (a very loaded machine), the guided shrink and Hypothesis' shrink budget end where they end on
    a quiet one. A wall-clock bound stopped them early."""
    import itertools
    import time as _time

    from thsa_verify.verification.exploration.explore import ShrinkBudget

    dom = domain("tracking", load_shapes=("constant",))
    objective = lambda body: [(20000.0 - body["load"]["value"]) / 29000.0]  # noqa: E731

    def shrunk(seed):
        ex = FakeExplorer(objective)
        found, _ = search_guided(task(dom, seed, max_shrinks=40), ex, BANDS)
        return found, ex

    seed = next(s for s in range(40) if shrunk(s)[1].shrunk)
    quiet, quiet_ex = shrunk(seed)
    ticks = itertools.count()
    monkeypatch.setattr(_time, "monotonic", lambda: 3600.0 * next(ticks))
    loaded, loaded_ex = shrunk(seed)
    assert loaded.body == quiet.body and loaded_ex.shrink_examples == quiet_ex.shrink_examples > 1

    budget = ShrinkBudget(max_shrinks=40, max_simulations=3)
    assert not budget.exhausted()          # nothing failed yet: the search is not limited
    budget.failed("a", ("a", -1.0, []))
    for _ in range(2):
        budget.simulating()
        assert not budget.exhausted()      # an hour per clock reading changes nothing
    budget.simulating()
    assert budget.exhausted()
