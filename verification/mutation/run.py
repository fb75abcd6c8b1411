"""Mutation adequacy: run each requirement's evidence against each design-fault mutant.

For every mutant of the catalogue, every case linked to a selected requirement is run with the
mutant's overrides (in parallel processes, one (mutant, case) pair per task) and the requirements are
evaluated exactly as ``verify run`` evaluates them. A mutant *kills* a requirement when the
requirement's evidence passes on the shipped model and fails on the mutant. Then:

- a requirement that no mutant kills has evidence that cannot fail (so far as the catalogue knows),
  unless its item carries ``mutation_justification:`` saying why no design fault of the catalogue
  should fail it;
- a metric with a physical unit that takes one and the same value on every case of the requirement,
  on the shipped model and on every mutant, is flagged as constant: a verdict that is a tautology of
  the model;
- a mutant that kills nothing is a gap in the requirements, unless the catalogue declares it
  ``equivalent:`` (it violates no requirement's intent), with the figures that show it.

Only the cases' evidence is mutated; exploration and campaigns are not re-run per mutant (their cost
is hundreds of simulations each).
"""
from __future__ import annotations

import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Callable, Mapping

from thsa_verify.verification.evidence.evaluate import FAIL, PASS, CaseOutcome, closure, evaluate, needed_cases
from thsa_verify.verification.mutation.catalogue import Mutant
from thsa_verify.verification.requirements.integrity import Checked, children_of

NOMINAL = "nominal"


class MutantEvidence:
    """Picklable evidence function: ``run_case`` with one mutant's overrides (None: the shipped model)."""

    def __init__(self, mutant: Mutant | None):
        self.mutant = mutant

    def __call__(self, case):
        from thsa_verify.verification.evidence.case_run import case_config, run_case

        if self.mutant is None:
            return run_case(case)
        sets, withs = self.mutant.overrides(case_config(case))
        return run_case(case, sets=sets, withs=withs)


def _task(mutant: Mutant | None, case, monitors=None) -> tuple[str, CaseOutcome]:
    from thsa_verify.verification.evidence.runner import run_one
    from thsa_verify.verification.stl.hooks import MonitoredEvidence  # STL criteria are monitored on each trace

    evidence = MutantEvidence(mutant)
    oc = run_one(MonitoredEvidence(evidence, monitors) if monitors else evidence, case)
    oc.series = None  # the plots are not needed, and they are the heavy part of the pickle
    return (NOMINAL if mutant is None else mutant.id), oc


def _cost(case) -> tuple:
    """Longest first, so the pool does not end on one long task: analyses, then long scenarios."""
    return (case.kind != "analysis", -float(getattr(case, "duration_s", 0.0) or 0.0), case.id)


def run_outcomes(checked: Checked, mutants: list[Mutant], case_ids: list[str], *, nominal: Mapping | None = None,
                 jobs: int | None = None, progress: Callable[[str], None] | None = None) -> dict[str, dict[str, CaseOutcome]]:
    """{mutant id (and 'nominal'): {case id: outcome}}; ``nominal`` outcomes are reused when given."""
    from thsa_verify.verification.stl.hooks import monitors_of

    monitors = monitors_of(checked)
    cases = sorted((checked.cases[c] for c in case_ids), key=_cost)
    pairs = [(m, c) for c in cases for m in ([None] if nominal is None else []) + list(mutants)]
    out: dict[str, dict[str, CaseOutcome]] = {m.id: {} for m in mutants}
    out[NOMINAL] = dict(nominal) if nominal is not None else {}
    jobs = max(1, jobs or os.cpu_count() or 1)
    start = time.perf_counter()

    def note(mid: str, oc: CaseOutcome, done: int) -> None:
        out[mid][oc.case_id] = oc
        if progress:
            extra = f" ({oc.reason})" if oc.status != "ran" else ""
            progress(f"[{done}/{len(pairs)}] mutant {mid} x {oc.case_id}: {oc.status} in {oc.wall_s:.2f} s"
                     f" ({time.perf_counter() - start:.0f} s){extra}")

    if jobs == 1 or len(pairs) <= 1:
        for i, (m, c) in enumerate(pairs, 1):
            note(*_task(m, c, monitors), i)
    else:
        with ProcessPoolExecutor(max_workers=min(jobs, len(pairs))) as pool:
            futures = [pool.submit(_task, m, c, monitors) for m, c in pairs]
            for i, fut in enumerate(as_completed(futures), 1):
                note(*fut.result(), i)
    return {k: dict(sorted(v.items())) for k, v in out.items()}


def _numeric(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def constant_metrics(verdicts_by_run: Mapping[str, object], rid: str) -> list[str]:
    """Metrics (with a physical unit) of requirement ``rid`` that take one value on every case, shipped
    model and mutants alike (at least two values seen)."""
    seen: dict[str, set] = {}
    count: dict[str, int] = {}
    for ev in verdicts_by_run.values():
        v = ev.by_id.get(rid)
        if v is None:
            continue
        for c in v.criteria:
            unit = c.criterion.unit or ""
            if not _numeric(c.value) or unit in ("", "-") or c.case.startswith(("exploration", "campaign:", "mutation")):
                continue
            seen.setdefault(c.criterion.metric, set()).add(round(float(c.value), 9))
            count[c.criterion.metric] = count.get(c.criterion.metric, 0) + 1
    return sorted(m for m, vals in seen.items() if count[m] >= 2 and len(vals) == 1)


def worst_values(ev, nominal_ev) -> dict:
    """{requirement: {metric: [shipped worst value, mutant worst value]}}: per numeric criterion metric, the
    value on the case with the smallest margin, on the shipped model and on the mutant (the figures an
    equivalence claim rests on)."""
    out: dict = {}
    for rid, v in sorted(ev.by_id.items()):
        base = nominal_ev.by_id.get(rid)
        for side, verdict in ((0, base), (1, v)):
            if verdict is None:
                continue
            best: dict = {}
            for c in verdict.criteria:
                if _numeric(c.value) and c.normalised is not None and not c.case.startswith(("exploration", "campaign:", "mutation")):
                    m = c.criterion.metric
                    if m not in best or c.normalised < best[m][0]:
                        best[m] = (c.normalised, round(float(c.value), 6))
            for m, (_n, val) in best.items():
                out.setdefault(rid, {}).setdefault(m, [None, None])[side] = val
    return out


def criterion_key(c) -> str:
    """A criterion's name in the kill matrix: its metric (an STL criterion's is ``stl:<name>``), with the
    operator and threshold when the item states the same metric twice."""
    return c.metric


def _criterion_keys(req) -> dict:
    """{criterion: key} over a requirement's own criteria (pseudo-columns have no Criterion of the item)."""
    names = [criterion_key(c) for c in req.criteria]
    return {c: (criterion_key(c) if names.count(criterion_key(c)) == 1 else f"{criterion_key(c)} {c.op} {c.threshold}")
            for c in req.criteria}


def _failed_keys(verdict, keys: Mapping) -> set[str]:
    return {keys[c.criterion] for c in verdict.criteria if c.status == FAIL and c.criterion in keys}


def criterion_rows(checked: Checked, evs: Mapping, mutants: list[Mutant], justified: Mapping[str, str]) -> dict:
    """{requirement: {criterion: row}}: per own criterion of each requirement (cases only: not its children,
    exploration, campaigns), the mutants that fail it where it passes on the shipped model. A criterion no
    mutant fails is 'criterion cannot fail' unless the item's ``mutation_justification`` or the catalogue's
    ``justified_criteria`` (``"<requirement> <criterion>": reason``) says why; one that does not pass on the
    shipped model is not assessed."""
    nominal = evs[NOMINAL].by_id
    out: dict = {}
    for rid, v in sorted(nominal.items()):
        req = v.requirement
        keys = _criterion_keys(req)
        nominal_failed = {keys[c.criterion] for c in v.criteria if c.status != PASS and c.criterion in keys}
        rows = {}
        for crit, key in keys.items():
            killers = sorted(m.id for m in mutants if rid in evs[m.id].by_id
                             and key in _failed_keys(evs[m.id].by_id[rid], keys))
            just = justified.get(f"{rid} {key}") or req.mutation_justification
            if key in nominal_failed:
                verdict = "not passing on the shipped model"
            elif killers:
                verdict = "killed"
            elif just:
                verdict = "justified"
            else:
                verdict = "criterion cannot fail"
            rows[key] = {"killed_by": killers, "justification": just if not killers else None, "verdict": verdict}
        out[rid] = rows
    return out


def kill_matrix(checked: Checked, mutants: list[Mutant], outcomes: Mapping[str, Mapping[str, CaseOutcome]],
                only: set[str] | None = None, justified: Mapping[str, str] | None = None) -> dict:
    """The JSON of ``verify mutate``: per requirement its killers and per criterion its killers, per mutant
    its kills (module docstring). A requirement is killed only when each of its own criteria is killed (or
    justified): its children's kills do not stand for its own criteria."""
    evs = {mid: evaluate(checked, oc, only) for mid, oc in outcomes.items()}
    nominal = evs[NOMINAL].by_id
    reqs: dict[str, dict] = {}
    muts: dict[str, dict] = {}
    for m in mutants:
        ev = evs[m.id].by_id
        kills = sorted(rid for rid, v in ev.items() if rid in nominal and nominal[rid].evidence_status == PASS
                       and v.evidence_status == FAIL)
        errors = sorted(f"{cid}: {oc.reason}" for cid, oc in outcomes[m.id].items() if oc.status != "ran")
        margins = {rid: (None if v.margin is None else round(v.margin, 6)) for rid, v in sorted(ev.items())}
        muts[m.id] = {"title": m.title, "fault": m.fault, "change": m.describe(), "kills": kills,
                      "equivalent": m.equivalent, "gap": not kills and m.equivalent is None,
                      "errors": errors, "margins": margins, "figures": worst_values(evs[m.id], evs[NOMINAL]),
                      "failed_criteria": {rid: sorted({f"{c.case}: {c.reason}" for c in v.criteria if c.status == FAIL})
                                          for rid, v in sorted(ev.items()) if rid in kills}}
    kids = children_of(checked.requirements)
    per_criterion = criterion_rows(checked, evs, mutants, justified or {})
    for rid, v in sorted(nominal.items()):
        req = v.requirement
        killed_by = sorted(mid for mid, row in muts.items() if rid in row["kills"])
        const = constant_metrics(evs, rid)
        own_const = [c for c in const]
        crit_rows = per_criterion.get(rid, {})
        unkilled = sorted(k for k, row in crit_rows.items() if row["verdict"] == "criterion cannot fail")
        just = getattr(req, "mutation_justification", None)
        if v.evidence_status != PASS:
            verdict = "not passing on the shipped model"
        elif killed_by and not own_const and not unkilled:
            verdict = "killed"
        elif killed_by and not own_const:
            verdict = "criterion cannot fail"
        elif just:
            verdict = "justified"
        else:
            verdict = "evidence cannot fail"
        reqs[rid] = {"title": req.title, "nominal": v.evidence_status, "nominal_margin": None if v.margin is None else round(v.margin, 6),
                     "killed_by": killed_by, "justification": just, "constant_metrics": own_const,
                     "criteria": crit_rows, "criteria_cannot_fail": unkilled,
                     "children": sorted(kids.get(rid, [])), "verdict": verdict}
    weak = sorted(r for r, row in reqs.items() if row["verdict"] in ("evidence cannot fail", "not passing on the shipped model"))
    weak_criteria = sorted(f"{rid} {k}" for rid, row in reqs.items() for k in row["criteria_cannot_fail"])
    gaps = sorted(m for m, row in muts.items() if row["gap"])
    n_crit = sum(len(row["criteria"]) for row in reqs.values())
    return {"schema": "thsa-verify-mutation/2", "requirements": reqs, "mutants": muts,
            "summary": {"requirements": len(reqs), "killed": sum(r["verdict"] == "killed" for r in reqs.values()),
                        "justified": sum(r["verdict"] == "justified" for r in reqs.values()),
                        "cannot_fail": weak, "mutants": len(muts), "gaps": gaps,
                        "criteria": n_crit,
                        "criteria_killed": sum(c["verdict"] == "killed" for r in reqs.values() for c in r["criteria"].values()),
                        "criteria_justified": sum(c["verdict"] == "justified" for r in reqs.values() for c in r["criteria"].values()),
                        "criteria_cannot_fail": weak_criteria,
                        "equivalent": sorted(m for m, row in muts.items() if row["equivalent"]),
                        "exit_status": 1 if (weak or gaps or weak_criteria) else 0}}


def mutation(checked: Checked, mutants: list[Mutant], *, only: list[str] | None = None, jobs: int | None = None,
             nominal: Mapping | None = None, progress: Callable[[str], None] | None = None,
             justified: Mapping[str, str] | None = None) -> dict:
    """Run the mutants on the selected requirements' cases and return the kill matrix."""
    kids = children_of(checked.requirements)
    selected = closure(set(only), kids) if only else {r.id for r in checked.requirements}
    ids = needed_cases(checked, selected)
    if nominal is not None:
        nominal = {c: oc for c, oc in nominal.items() if c in ids}
        missing = [c for c in ids if c not in nominal]
        if missing:
            nominal = None  # not every case was run on the shipped model: run them all again here
    outcomes = run_outcomes(checked, mutants, ids, nominal=nominal, jobs=jobs, progress=progress)
    if justified is None:
        from thsa_verify.verification.mutation.catalogue import load_justified

        justified = load_justified()
    return kill_matrix(checked, mutants, outcomes, set(only) if only else None, justified)
