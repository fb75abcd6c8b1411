"""Robustness exploration: search a requirement's domain for the smallest scenario that breaks it.

For every requirement with an ``exploration:`` block (:mod:`verification.exploration_domain`),
Hypothesis generates scenarios (:mod:`verification.strategies`), each is simulated through
:func:`verification.evidence.run_case` exactly as a case file would be, and the requirement's own
criteria are judged on the metrics by :func:`verification.evaluate.judge` (the margins of
``verify run``). The smallest normalised margin is fed to ``hypothesis.target()`` (negated:
Hypothesis climbs toward the boundary); a failing scenario is shrunk and written as a case YAML
that ``verify simulate --case FILE`` replays to the same margin. Both the shrunk margin (just past
the threshold) and the worst margin seen (how bad it gets) are reported.

Samplers: ``hypothesis`` (the default: generation, ``target()``, shrinking), ``uniform`` (the
ARCH-COMP random baseline) and ``guided`` (:mod:`.guided`: the uniform sampler's first draws, then
mutation of the lowest-margin scenarios, then its own shrink toward the simplest values within the
profile's shrink budget). Every scenario simulated in the search is
counted (``simulations``, ``simulations_to_falsify``), invalid ones included; ``examples`` counts
the valid ones, shrinking runs included.

Profiles: ``ci`` (fixed seed, derandomised, no database, bounded examples and shrinks) and ``deep``
(thousands of examples, the example database under ``.hypothesis/``). One requirement runs per
worker process, so the results do not depend on ``--jobs``.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import random
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Mapping

import numpy as np
import yaml

from thsa_verify.verification.evidence.cases import parse_case, project_cases_dir
from thsa_verify.verification.errors import InputError, SimulationDiverged
from thsa_verify.verification.evidence.evaluate import FAIL, judge
from thsa_verify.verification.exploration.domain import Domain, check_tolerances, domain_of
from thsa_verify.verification.exploration.strategies import UniformDraw, scenario, scenarios



def found_dir() -> Path:
    """Where counterexamples go: the active project's ``cases/found`` (never the installed package)."""
    from thsa_verify.verification import project

    return project.current().found


def database_dir() -> Path:
    from thsa_verify.verification import project

    return project.current().hypothesis_db
TARGET_LABEL = "negated normalised margin"
SAMPLERS = ("hypothesis", "uniform", "guided")
QUADRANT_KEYS = ("up-tension", "up-compression", "down-tension", "down-compression", "stop-tension", "stop-compression")
MIN_PHASE_FRACTION = 0.01  # a scenario 'reaches' a quadrant when it spends at least 1 % of its samples there


@dataclass(frozen=True)
class Profile:
    """``seed`` None: a fresh random seed per run (recorded); an int: derandomised, the same run every time."""

    name: str
    examples: int
    database: bool
    seed: int | None
    max_shrinks: int          # successful shrinks before Hypothesis stops shrinking
    shrink_simulations: int   # simulations after the first failure before shrinking stops (a count, not a
                              # clock: the counterexample must not depend on how loaded the machine is)


PROFILES = {
    "ci": Profile("ci", examples=40, database=False, seed=0, max_shrinks=40, shrink_simulations=150),
    "deep": Profile("deep", examples=2000, database=True, seed=None, max_shrinks=500, shrink_simulations=3000),
}


@dataclass(frozen=True)
class Task:
    """Everything one worker needs to explore one requirement (picklable)."""

    requirement: str
    title: str
    domain: Domain
    criteria: tuple
    profile: Profile
    examples: int
    seed: int | None
    sets: tuple[str, ...] = ()
    out_dir: str | None = None
    sampler: str = "hypothesis"  # 'uniform' (the ARCH-COMP random baseline: no targeting, no shrinking) or 'guided' (.guided)
    continue_after_failure: bool = True  # search the whole budget for the worst margin (False: stop at the first failure)
    scope: str = ""  # criteria restricted to named cases, explored on those cases' envelope (case_scope)


class Falsified(Exception):
    """Raised inside the property: the generated scenario breaks the requirement."""

    def __init__(self, body: dict, margin: float, reasons: list[str]):
        super().__init__(f"margin {margin:+.4g}: " + "; ".join(reasons))
        self.body, self.margin, self.reasons = body, margin, reasons


# ---------------------------------------------------------------- judging one scenario
def applicable_criteria(req, dom: Domain) -> tuple:
    """The criteria judged on generated scenarios: those named by the domain's ``criteria`` (by
    metric), else every criterion not restricted to named cases."""
    if not dom.criteria:
        return tuple(c for c in req.criteria if not c.cases)
    known = {c.metric for c in req.criteria}
    for m in dom.criteria:
        if m not in known:
            raise InputError(f"'{m}' is not the metric of any criterion of {req.id} (metrics: {', '.join(sorted(known))})",
                             path=dom.path, line=dom.lines.get("criteria", dom.line), field="exploration.criteria")
    out, seen = [], set()
    for c in req.criteria:
        if c.metric in dom.criteria and c.metric not in seen:
            seen.add(c.metric)
            out.append(c)
    return tuple(out)


def judged(criteria: Iterable, metrics: Mapping) -> tuple[bool, list[float], list[str]]:
    """(falsified, normalised margin of each criterion, reasons), judged by verify run's own ``judge``."""
    margins, reasons, failed = [], [], False
    for c in criteria:
        status, _m, n, why = judge(c, metrics.get(c.metric))
        margins.append(-1.0 if n is None else float(n))
        if status == FAIL:
            failed = True
            reasons.append(why)
    return failed, margins, reasons


def score(criteria: Iterable, metrics: Mapping) -> tuple[bool, float, list[str]]:
    """(falsified, smallest normalised margin, reasons)."""
    failed, margins, reasons = judged(criteria, metrics)
    return failed, (min(margins) if margins else math.inf), reasons


def judged_values(criteria, case, run) -> dict:
    """The run's metrics plus, for STL criteria, their monitor records on the run's trace (by metric)."""
    from thsa_verify.verification.stl.hooks import monitor_run

    values = dict(run.metrics)
    records = monitor_run(criteria, case, run)
    values.update({c.metric: records[c.key] for c in criteria if getattr(c, "key", None) in records})
    return values


def case_raw(body: dict, task: Task, extra: dict | None = None) -> dict:
    """A generated scenario as a case file mapping (``verification/cases.py`` schema)."""
    dom = task.domain
    sets = {}
    for s in task.sets:
        k, _, v = s.partition("=")
        sets[k.strip()] = float(v)
    sets.update(body.get("sets") or {})
    raw = {"id": "generated", "title": f"Generated by verify explore for {task.requirement}", "kind": "simulation",
           "config": dom.config, "duration_s": body["duration_s"]}
    for key in ("drive", "brakes"):
        if key in body:
            raw[key] = body[key]
    raw["command"] = body["command"]
    raw["load"] = body["load"]
    if "hold_window_s" in body:
        raw["hold_window_s"] = body["hold_window_s"]
    raw["faults"] = list(body.get("faults") or [])
    if sets:
        raw["sets"] = sets
    raw.update(extra or {})
    raw["verifies"] = []
    return raw


def reached(run) -> tuple[set[str], list[tuple[str, str]]]:
    """Quadrants (moving x load sign, and stopped x load sign) and (fault kind, phase) of one run."""
    from thsa_verify.verification.evidence.case_run import quadrant_labels

    res = run.result
    out = {q for q, frac in run.quadrants.items() if q != "stop" and frac >= MIN_PHASE_FRACTION}
    labels = quadrant_labels(res, max(abs(float(np.max(np.abs(res["speed_cmd_mm_s"])))), 1e-9))
    stop = labels == "stop"
    if stop.any():
        f = res["load_force_N"][stop]
        n = max(len(labels), 1)
        if np.count_nonzero(f >= 0) / n >= MIN_PHASE_FRACTION:
            out.add("stop-tension")
        if np.count_nonzero(f < 0) / n >= MIN_PHASE_FRACTION:
            out.add("stop-compression")
    return out, [(f["kind"], f.get("phase", "stop")) for f in run.faults]


@dataclass
class Explorer:
    """Runs generated scenarios for one task and keeps the statistics."""

    task: Task
    cfg: object
    examples: int = 0
    simulations: int = 0                # every scenario of the search phase run, invalid ones included
    first_failure_simulation: int | None = None
    last_margins: list = field(default_factory=list)  # per criterion, of the last valid scenario
    invalid: int = 0
    invalid_reasons: list = field(default_factory=list)
    worst_margin: float = math.inf
    best_margin: float = -math.inf
    worst_body: dict | None = None
    first_failure_at: int | None = None
    first_failure: tuple | None = None  # (body, margin, reasons) of the first failing scenario of the search
    phase: str = "search"               # 'shrink': re-runs while Hypothesis shrinks do not count in the statistics
    shrink_examples: int = 0
    shrunk: dict | None = None          # guided sampler: {moves_kept, simulations} when its shrink kept a move
    quadrants: dict = field(default_factory=lambda: {q: 0 for q in QUADRANT_KEYS})
    fault_phases: dict = field(default_factory=dict)

    def run(self, body: dict):
        """Simulate one generated scenario: (falsified, margin, reasons, CaseRun), or None if invalid."""
        from thsa_verify.verification.evidence.case_run import run_case

        raw = case_raw(body, self.task)
        if self.phase != "shrink":
            self.simulations += 1
        try:
            case = parse_case(raw, Path(f"<generated for {self.task.requirement}>"))
            run = run_case(case, config=self.cfg)
            lacking = {c.metric: run.not_applicable[c.metric] for c in self.task.criteria if c.metric in run.not_applicable}
            if lacking:  # a model under test that cannot give the metric judges nothing (verification/model_under_test)
                raise InputError("not applicable: " + "; ".join(f"{k}: {v}" for k, v in sorted(lacking.items())))
        except (SimulationDiverged, InputError) as exc:
            self.invalid += 1
            if len(self.invalid_reasons) < 5:
                self.invalid_reasons.append(str(exc))
            return None
        failed, self.last_margins, reasons = judged(self.task.criteria, judged_values(self.task.criteria, case, run))
        margin = min(self.last_margins) if self.last_margins else math.inf
        if self.phase == "shrink":
            self.shrink_examples += 1
            return failed, margin, reasons, run
        self.examples += 1
        quads, faults = reached(run)
        for q in quads:
            self.quadrants[q] = self.quadrants.get(q, 0) + 1
        for kind, phase in faults:
            key = f"{kind}|{phase}"
            self.fault_phases[key] = self.fault_phases.get(key, 0) + 1
        if margin < self.worst_margin:
            self.worst_margin, self.worst_body = margin, body
        self.best_margin = max(self.best_margin, margin)
        if failed and self.first_failure is None:
            self.first_failure_at, self.first_failure = self.examples, (body, margin, reasons)
            self.first_failure_simulation = self.simulations
        return failed, margin, reasons, run


class ShrinkBudget:
    """Bounds Hypothesis' shrinking of simulation-length examples through its public interface.

    Every failing example found while shrinking counts as one successful shrink; once ``max_shrinks``
    of them are found or ``max_simulations`` examples have been simulated since the first failure,
    examples not seen before are not simulated any more (they count as passing), so Hypothesis ends
    with the smallest failure found so far. A failing example seen before fails again (Hypothesis
    replays the final one). Both bounds are counts: with the seed fixed, the counterexample is the
    same on a quiet and on a loaded machine (a wall-clock bound made it depend on the load).
    """

    def __init__(self, max_shrinks: int, max_simulations: int):
        self.max_shrinks, self.max_simulations = max_shrinks, max_simulations
        self.failures: dict[str, tuple] = {}
        self.started = False
        self.simulations = 0   # simulated since the first failure

    def simulating(self) -> None:
        if self.started:
            self.simulations += 1

    @staticmethod
    def key(body: dict) -> str:
        return json.dumps(body, sort_keys=True, default=repr)

    def exhausted(self) -> bool:
        return self.started and (len(self.failures) > self.max_shrinks
                                 or self.simulations >= self.max_simulations)

    def failed(self, key: str, failure: tuple) -> None:
        self.started = True
        self.failures[key] = failure


def _search_hypothesis(task: Task, ex: Explorer, bands) -> tuple[Falsified | None, int]:
    """Search, then shrink. The search phase never fails the property, so targeting keeps climbing
    past the first failure toward the worst margin; if it found a failure, a second run with the same
    seed replays the same generation up to that failure and Hypothesis shrinks it. Only Hypothesis'
    public interface is used: the seed by ``@seed``, the database by ``@settings`` applied over it
    (one directory per requirement, domain and configuration), the shrink budget by ShrinkBudget."""
    from hypothesis import HealthCheck, Phase, Verbosity, given, reject, settings, target
    from hypothesis import seed as hseed
    from hypothesis.database import DirectoryBasedExampleDatabase

    prof = task.profile
    seed = task.seed if task.seed is not None else random.SystemRandom().randrange(2**32)
    key = f"{task.requirement}|{task.domain.fingerprint()}|{ex.cfg.fingerprint()}"
    db_dir = database_dir() / hashlib.sha256(key.encode()).hexdigest()[:24]

    def build(raising: bool):
        budget = ShrinkBudget(prof.max_shrinks, prof.shrink_simulations) if raising else None

        def prop(body):
            failure = None
            if budget is not None:
                failure = budget.failures.get(budget.key(body))
                if failure is None and budget.exhausted():
                    return
            if failure is None:
                if budget is not None:
                    budget.simulating()
                out = ex.run(body)
                if out is None:
                    reject()
                failed, margin, reasons, _run = out
                target(float(np.clip(-margin, -1e6, 1e6)), label=TARGET_LABEL)
                if failed and raising:
                    failure = (body, margin, reasons)
                    budget.failed(budget.key(body), failure)
            if failure is not None:   # one raise site: Hypothesis tells failures apart by where they are raised
                raise Falsified(*failure)

        db = DirectoryBasedExampleDatabase(str(db_dir)) if prof.database else None
        # @settings over @seed: a seeded search that still saves and replays its failures.
        return settings(max_examples=task.examples, deadline=None, derandomize=False, database=db,
                        verbosity=Verbosity.quiet, print_blob=False, report_multiple_bugs=False,
                        phases=(Phase.explicit, Phase.reuse, Phase.generate, Phase.target, Phase.shrink),
                        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                               HealthCheck.filter_too_much])(
            hseed(seed)(given(scenarios(task.domain, bands))(prop)))

    from hypothesis.errors import Unsatisfiable

    if task.continue_after_failure:
        try:
            build(raising=False)()
        except Unsatisfiable:
            return None, seed
        if ex.first_failure is None:
            return None, seed
        ex.phase = "shrink"
    try:
        build(raising=True)()
    except Falsified as exc:
        return exc, seed
    except Unsatisfiable:
        return None, seed  # every generated scenario was invalid: explore_task reports it (an error, not a pass)
    if ex.first_failure is not None:  # not reproduced (cannot happen for a deterministic model): report it unshrunk
        return Falsified(*ex.first_failure), seed
    return None, seed


def _search_uniform(task: Task, ex: Explorer, bands) -> tuple[Falsified | None, int]:
    """Independent uniform draws from the same domain (no targeting, no shrinking): the first failure
    is the counterexample; the search goes on to the budget only when asked to find the worst margin."""
    seed = task.seed if task.seed is not None else 0
    for i in range(task.examples):
        body = scenario(UniformDraw(seed * 1_000_003 + i), task.domain, bands)
        ex.run(body)
        if ex.first_failure is not None and not task.continue_after_failure:
            break
    return (Falsified(*ex.first_failure) if ex.first_failure is not None else None), seed


def explore_task(task: Task) -> dict:
    """Explore one requirement (runs in a worker process); returns its JSON-able result."""
    from thsa_verify.model.params import ConfigError, resolve

    start = time.perf_counter()
    try:
        cfg = resolve(task.domain.config, sets=list(task.sets))
    except ConfigError as exc:
        raise InputError(str(exc), path=task.domain.path, line=task.domain.line, field="exploration.config") from None
    bands = check_tolerances(task.domain, cfg)
    ex = Explorer(task, cfg)
    if task.sampler not in SAMPLERS:
        raise InputError(f"unknown sampler '{task.sampler}' (samplers: {', '.join(SAMPLERS)})", field="sampler")
    if task.sampler == "guided":
        from thsa_verify.verification.exploration.guided import search_guided as search
    else:
        search = _search_uniform if task.sampler == "uniform" else _search_hypothesis
    found, used_seed = search(task, ex, bands)
    path = None
    margin = None
    reasons: list[str] = []
    if found is not None:
        margin, reasons = found.margin, found.reasons
        if task.out_dir is not None:
            path = str(write_counterexample(task, ex, found, cfg, used_seed))
    worst = ex.worst_margin if math.isfinite(ex.worst_margin) else None
    return {
        "id": task.requirement, "strategy": task.domain.strategy, "profile": task.profile.name, "sampler": task.sampler,
        "seed": used_seed, "examples": ex.examples + ex.shrink_examples, "search_examples": ex.examples, "budget": task.examples,
        "shrink_examples": ex.shrink_examples, "invalid": ex.invalid, "invalid_reasons": ex.invalid_reasons,
        "falsified": found is not None, "worst_margin": _r(worst), "best_margin": _r(ex.best_margin if ex.examples else None),
        "counterexample": path, "counterexample_margin": _r(margin), "reasons": reasons,
        "examples_to_falsify": ex.first_failure_at, "simulations": ex.simulations,
        "simulations_to_falsify": ex.first_failure_simulation, "quadrants": dict(ex.quadrants),
        "fault_phases": dict(sorted(ex.fault_phases.items())), "worst_scenario": ex.worst_body,
        "wall_s": round(time.perf_counter() - start, 3), "scope": task.scope,
        "criteria": [c.metric for c in task.criteria],
        "steps": list(getattr(ex, "guided_log", []) or []),  # guided sampler: 'uniform' / 'mutate:<criterion>' per scenario
        "shrunk": found is not None and (task.sampler == "hypothesis" or ex.shrunk is not None),
        "shrink": ex.shrunk,  # guided sampler: the moves toward the simplest values that kept the failure
    }


def _r(x, nd=6):
    return None if x is None or not math.isfinite(x) else round(float(x), nd)


# ---------------------------------------------------------------- counterexample files
def _digest(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=str).encode()).hexdigest()[:8]


def write_counterexample(task: Task, ex: Explorer, found: Falsified, cfg, used_seed) -> Path:
    """Write the shrunk scenario as a case YAML; the replayed margin is stored beside it."""
    import hypothesis

    from thsa_verify.verification.evidence.case_run import case_config

    body = found.body
    cid = f"found-{task.requirement.lower()}-{_digest([body, cfg.fingerprint(), task.sets])}"
    tolerances = dict(body.get("sets") or {})
    provisional = case_raw(body, task)
    exact_fp = case_config(parse_case(provisional, Path(cid + ".yaml")), None).fingerprint()
    extra = {
        "id": cid,
        "title": f"Counterexample to {task.requirement} found by verify explore ({task.profile.name} profile)",
        "description": (f"{'Shrunk scenario' if task.sampler == 'hypothesis' or ex.shrunk else 'Scenario'} that breaks {task.requirement}: "
                        + "; ".join(found.reasons)
                        + f". Normalised margin {found.margin:+.6g}; the worst margin seen in the search was "
                        f"{ex.worst_margin:+.6g}. Replay: verify simulate --case FILE."),
        "source": f"verify explore, {task.domain.strategy} strategy of {task.requirement} ({Path(task.domain.path).name})",
        "seed": used_seed,
        "generated_by": {
            "tool": "verify explore", "hypothesis": hypothesis.__version__, "requirement": task.requirement,
            "profile": task.profile.name, "sampler": task.sampler, "examples": ex.examples,
            "config": cfg.name, "config_fingerprint": exact_fp, "base_config_fingerprint": cfg.fingerprint(),
            "model_sets": list(task.sets), "tolerances": tolerances, "domain_fingerprint": task.domain.fingerprint(),
            "margin": _r(found.margin), "worst_margin": _r(ex.worst_margin),
        },
    }
    raw = case_raw(body, task, extra)
    order = ["id", "title", "description", "kind", "source", "config", "duration_s", "drive", "brakes", "command",
             "load", "hold_window_s", "faults", "sets", "seed", "generated_by", "verifies"]
    raw = {k: raw[k] for k in order if k in raw}
    out = Path(task.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{cid}.yaml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False, default_flow_style=None, width=110), encoding="utf-8")
    return path


def replay_margin(path: str | Path, criteria, sets=()) -> tuple[bool, float, list[str]]:
    """Re-run a counterexample file as ``verify simulate --case`` does and judge it again."""
    from thsa_verify.verification.evidence.cases import load_case
    from thsa_verify.verification.evidence.case_run import run_case

    case = load_case(Path(path))
    run = run_case(case, sets=sets)
    return score(criteria, judged_values(criteria, case, run))


# ---------------------------------------------------------------- many requirements
def case_scope(dom: Domain, cases) -> Domain | None:
    """The requirement's domain narrowed to the envelope of the named cases a criterion is restricted
    to: |command amplitude| and constant load within the cases' own range (the scope the item states
    for that criterion). None when the named cases leave no part of the domain."""
    import dataclasses

    amps, loads = [], []
    for case in cases:
        raw = getattr(case, "raw", {}) or {}
        cmd, load = raw.get("command") or {}, raw.get("load") or {}
        if isinstance(cmd.get("amplitude"), (int, float)):
            amps.append(abs(float(cmd["amplitude"])))
        if load.get("shape") == "constant" and isinstance(load.get("value"), (int, float)):
            loads.append(float(load["value"]))
    if not amps:
        return None
    lo, hi = max(dom.speed_mm_s[0], min(amps)), min(dom.speed_mm_s[1], max(amps))
    if lo > hi:
        return None
    narrowed = {"speed_mm_s": (lo, hi)}
    if loads and len(loads) == len(cases):
        flo, fhi = max(dom.load_N[0], min(loads)), min(dom.load_N[1], max(loads))
        if flo > fhi:
            return None
        narrowed["load_N"] = (flo, fhi)
    return dataclasses.replace(dom, **narrowed)


def tasks_for(reqs, profile: str = "ci", examples: int | None = None, seed: int | None = None, sets=(),
              out_dir: str | Path | None = None, sampler: str = "hypothesis", cases=None) -> list[Task]:
    """One task per requirement that declares an exploration domain (others are skipped), plus one
    per group of criteria restricted to named cases, explored on the scope of those cases
    (:func:`case_scope`; needs ``cases``, the loaded test cases)."""
    if profile not in PROFILES:
        raise InputError(f"unknown profile '{profile}' (profiles: {', '.join(PROFILES)})", field="--profile")
    prof = PROFILES[profile]
    out = []
    for r in reqs:
        dom = domain_of(r)
        if dom is None:
            continue
        crit = applicable_criteria(r, dom)
        scoped = scoped_criteria(r, dom, cases)
        if not crit and not scoped:
            raise InputError(f"{r.id} declares an exploration domain but no criterion that applies to any scenario "
                             "(criteria restricted to named cases do not)", path=str(r.path), line=dom.line, field="exploration")
        n = examples or dom.budget(profile) or prof.examples
        common = dict(profile=prof, seed=prof.seed if seed is None else seed, sets=tuple(sets),
                      out_dir=None if out_dir is None else str(out_dir), sampler=sampler)
        if crit:
            out.append(Task(r.id, r.title, dom, crit, examples=int(n), **common))
        for label, sdom, scrit in scoped:
            out.append(Task(r.id, r.title, sdom, scrit, examples=max(1, int(n) // 2), scope=label, **common))
    return out


def scoped_criteria(req, dom: Domain, cases) -> list[tuple[str, Domain, tuple]]:
    """(scope label, narrowed domain, criteria) for the criteria restricted to named cases that the
    generated scenarios of this strategy can measure: all but analysis cases' metrics."""
    if not cases or dom.criteria:
        return []  # a domain that names its criteria judges exactly those
    groups: dict[tuple, list] = {}
    for c in req.criteria:
        if c.cases and all(k in cases and getattr(cases[k], "kind", "") == "simulation" for k in c.cases):
            groups.setdefault(tuple(sorted(c.cases)), []).append(c)
    out = []
    for names, crit in sorted(groups.items()):
        sdom = case_scope(dom, [cases[k] for k in names])
        if sdom is not None:
            out.append((f"scope of {', '.join(names)}", sdom, tuple(crit)))
    return out


def check_sets(tasks: list[Task]) -> None:
    """Resolve every task's configuration once here, so a bad ``--set`` is one clear error (exit 2)."""
    from thsa_verify.model.params import ConfigError, resolve

    seen = set()
    for t in tasks:
        if t.domain.config in seen:
            continue
        seen.add(t.domain.config)
        try:
            cfg = resolve(t.domain.config, sets=list(t.sets))
        except ConfigError as exc:
            raise InputError(str(exc), field="--set") from None
        check_tolerances(t.domain, cfg)


def run_tasks(tasks: list[Task], jobs: int | None = None, progress: Callable[[str], None] | None = None) -> list[dict]:
    """Explore every task, one per worker process; results sorted by requirement id."""
    check_sets(tasks)
    jobs = max(1, jobs or os.cpu_count() or 1)
    results = []

    def note(r: dict) -> None:
        results.append(r)
        if progress:
            verdict = f"FALSIFIED (margin {r['counterexample_margin']:+.3g})" if r["falsified"] else "holds"
            progress(f"[{len(results)}/{len(tasks)}] explore {r['id']}: {verdict}; {r['examples']} examples, "
                     f"worst margin {r['worst_margin']}, {r['wall_s']:.1f} s")

    if jobs == 1 or len(tasks) <= 1:
        for t in tasks:
            note(explore_task(t))
    else:
        with ProcessPoolExecutor(max_workers=min(jobs, len(tasks))) as pool:
            futures = [pool.submit(explore_task, t) for t in sorted(tasks, key=lambda t: -t.examples)]
            for fut in as_completed(futures):
                note(fut.result())
    return sorted(results, key=lambda r: (r["id"], r.get("scope", "")))


def merge_scoped(results: list[dict]) -> dict[str, dict]:
    """One result per requirement: the whole-domain result with the scoped ones folded in (falsified by
    any, the worst margin of all, each scoped result kept under 'scoped')."""
    out: dict[str, dict] = {}
    for r in results:
        head = out.get(r["id"])
        if head is None:
            out[r["id"]] = head = dict(r, scoped=[])
            if r.get("scope"):
                head["scoped"].append(r)
            continue
        head["scoped"].append(r)
        if r["falsified"] and not head["falsified"]:
            for k in ("falsified", "counterexample", "counterexample_margin", "reasons", "examples_to_falsify"):
                head[k] = r[k]
        wm = [m for m in (head.get("worst_margin"), r.get("worst_margin")) if m is not None]
        head["worst_margin"] = min(wm) if wm else None
        for k in ("examples", "search_examples", "invalid", "budget"):
            head[k] = (head.get(k) or 0) + (r.get(k) or 0)
    return out


def run_hook(report_dir: str | Path | None, jobs: int | None = None, progress=None, profile: str = "ci"):
    """The ``explore`` callable of :func:`verification.runner.run_requirements` (``verify run``).

    Counterexamples go to ``REPORT_DIR/found/`` and are linked relative to the report directory,
    so the traceability matrix links them and results.json does not depend on where it was written.
    """

    def explore(reqs, _cases) -> dict[str, dict]:
        found = None if report_dir is None else Path(report_dir) / "found"
        results = run_tasks(tasks_for(reqs, profile, out_dir=found, cases=_cases), jobs, progress)
        for r in results:
            if r["counterexample"] and report_dir is not None:
                r["counterexample"] = Path(r["counterexample"]).relative_to(Path(report_dir)).as_posix()
        return merge_scoped(results)

    return explore


# ---------------------------------------------------------------- promotion
def promote(path: str | Path, cases_dir: Path | None = None, requirements_dir: Path | None = None) -> dict:
    """Copy a found case into the regression cases, linked both ways to the requirement it broke.

    The case keeps its scenario and its tolerance draws; model overrides given on the explore
    command line (``generated_by.model_sets``, mutations) are dropped, so the regression case runs
    on the model under review. The requirement's ``verified_by`` gets the case id appended (one
    line): its review stamp then no longer matches and it must be reviewed again.
    """
    from thsa_verify.verification.evidence.cases import load_case, read_case_file
    from thsa_verify.verification.requirements.items import default_requirements_dir, parse_requirement, read_yaml

    src = Path(path)
    case = load_case(src)
    gen = case.raw.get("generated_by") or {}
    rid = gen.get("requirement") if isinstance(gen, dict) else None
    if not rid:
        raise InputError("not a case written by verify explore (no generated_by.requirement)", path=str(src), field="generated_by")
    cases_dir = Path(cases_dir) if cases_dir is not None else project_cases_dir()
    requirements_dir = Path(requirements_dir) if requirements_dir is not None else default_requirements_dir()
    req_path = requirements_dir / f"{rid}.yaml"
    if not req_path.exists():
        raise InputError(f"requirement '{rid}' (generated_by.requirement) has no file {req_path.name}", path=str(requirements_dir))
    dst = cases_dir / f"{case.id}.yaml"
    if dst.exists():
        raise InputError(f"case '{case.id}' is already a regression case", path=str(dst))
    raw = yaml.safe_load(src.read_text(encoding="utf-8"))
    model_keys = {s.partition("=")[0].strip() for s in gen.get("model_sets") or []}
    sets = {k: v for k, v in (raw.get("sets") or {}).items() if k not in model_keys}
    if sets:
        raw["sets"] = sets
    else:
        raw.pop("sets", None)
    raw["verifies"] = sorted(set(raw.get("verifies") or []) | {rid})
    raw["title"] = str(raw.get("title", "")).replace("Counterexample to", "Regression: counterexample to")
    dst.write_text(yaml.safe_dump(raw, sort_keys=False, default_flow_style=None, width=110), encoding="utf-8")
    read_case_file(dst)  # the promoted file must load as a case
    linked = link_case(req_path, case.id)
    data, node, _problem = read_yaml(req_path)
    item, _probs = parse_requirement(data, node, req_path)
    dom = domain_of(item) if item is not None else None
    extended = judge_on_case(req_path, case.id, set(dom.criteria)) if dom is not None and dom.criteria else []
    return {"case": str(dst), "requirement": rid, "requirement_file": str(req_path), "linked": linked,
            "criteria_extended": extended, "dropped_model_sets": sorted(model_keys)}


def judge_on_case(req_path: Path, case_id: str, metrics: set[str]) -> list[str]:
    """Add ``case_id`` to the ``cases:`` restriction of the criteria named by the domain's ``criteria``
    (the ones exploration judged), so the promoted case is judged by the criteria that found it.
    Unrestricted criteria apply to it anyway; criteria restricted on purpose to other cases (and not
    named by the domain) are left alone. Edits only those lists, in place; returns the metrics extended."""
    text = req_path.read_text(encoding="utf-8")
    root = yaml.compose(text, Loader=yaml.SafeLoader)
    crit = next((v for k, v in root.value if k.value == "criteria"), None) if isinstance(root, yaml.MappingNode) else None
    if not isinstance(crit, yaml.SequenceNode):
        return []
    edits = []  # (offset in the text, text to insert)
    lines = text.splitlines(keepends=True)
    starts = [0]
    for ln in lines:
        starts.append(starts[-1] + len(ln))
    done = []
    for item in crit.value:
        if not isinstance(item, yaml.MappingNode):
            continue
        fields = {k.value: v for k, v in item.value}
        metric = getattr(fields.get("metric"), "value", None)
        cases = fields.get("cases")
        if not isinstance(cases, yaml.SequenceNode) or metric not in metrics:
            continue
        if case_id in [c.value for c in cases.value]:
            continue
        if cases.flow_style:
            end = starts[cases.end_mark.line] + cases.end_mark.column - 1  # the closing ']'
            edits.append((end, (", " if cases.value else "") + case_id))
        else:
            row = cases.value[-1].start_mark.line
            prefix = lines[row][: cases.value[-1].start_mark.column]  # e.g. "      - "
            nl = "" if lines[row].endswith("\n") else "\n"
            edits.append((starts[row + 1], f"{nl}{prefix}{case_id}\n"))
        done.append(str(metric))
    for offset, ins in sorted(edits, reverse=True):
        text = text[:offset] + ins + text[offset:]
    if edits:
        req_path.write_text(text, encoding="utf-8")
    return done


def link_case(req_path: Path, case_id: str) -> bool:
    """Append ``case_id`` to the item's ``verified_by`` list with a one-line edit (False if already there)."""
    text = req_path.read_text(encoding="utf-8")
    lines = text.splitlines(keepends=True)
    start = next((i for i, ln in enumerate(lines) if ln.startswith("verified_by:")), None)
    if start is None:
        nl = "" if text.endswith("\n") or not text else "\n"
        req_path.write_text(text + nl + f"verified_by:\n  - {case_id}\n", encoding="utf-8")
        return True
    head = lines[start].split(":", 1)[1].strip()
    if head.startswith("["):
        items = [x.strip() for x in head.strip("[]").split(",") if x.strip()]
        if case_id in items:
            return False
        lines[start] = "verified_by: [" + ", ".join(items + [case_id]) + "]\n"
    else:
        end = start + 1
        while end < len(lines) and lines[end].startswith((" ", "\t")) and lines[end].strip():
            if lines[end].strip().lstrip("- ").strip() == case_id:
                return False
            end += 1
        indent = lines[start + 1][: len(lines[start + 1]) - len(lines[start + 1].lstrip())] if end > start + 1 else "  "
        lines.insert(end, f"{indent}- {case_id}\n")
    req_path.write_text("".join(lines), encoding="utf-8")
    return True
