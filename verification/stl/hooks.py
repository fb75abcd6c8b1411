"""Where STL criteria meet the rest of the suite: ``verify run`` workers, verdicts, exploration, checks.

* :class:`MonitoredEvidence` wraps the evidence function of ``verify run``: in the worker, right
  after the case ran, it monitors every STL criterion that applies to the case on the full-rate
  trace and leaves the records on the run (``run.stl``); only the records (with a decimated
  robustness signal) travel back, never the trace.
* :func:`judge_stl` is :func:`verification.evidence.evaluate.judge` for an STL record.
* :func:`monitor_run` gives exploration the same records for a generated scenario.
* :func:`horizon_problems` is the ``verify check`` finding for a bounded horizon longer than a case.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Iterator, Mapping

from thsa_verify.verification.requirements.items import Problem
from thsa_verify.verification.stl.criterion import StlCriterion, is_stl_criterion
from thsa_verify.verification.stl.monitor import FAIL, INCONCLUSIVE, PASS, monitor

NOT_RUN, INCONCLUSIVE_STATUS, ERROR, NOT_APPLICABLE = "not-run", "inconclusive", "error", "not-applicable"  # evaluate's statuses


def monitor_run(criteria, case, run) -> dict[str, dict]:
    """{criterion key: record} for the STL criteria among ``criteria`` on one CaseRun (needs its result)."""
    result = getattr(run, "result", None)
    if result is None:
        return {}
    out = {}
    for c in criteria:
        if not is_stl_criterion(c):
            continue
        try:
            out[c.key] = monitor(c, result, case).record()
        except KeyError as exc:  # a model under test that does not log a channel the formula's signals read
            out[c.key] = {"name": c.name, "formula": c.stl, "status": NOT_APPLICABLE, "robustness": None,
                          "reason": f"the model under test does not log channel {exc} that the formula's signals need"}
    return out


@dataclass
class MonitoredEvidence:
    """``evidence(case)`` followed by the STL monitors of that case (picklable for the worker pool)."""

    evidence: Callable
    monitors: Mapping[str, tuple]

    def __call__(self, case):
        run = self.evidence(case)
        crits = self.monitors.get(case.id)
        if crits:
            run.stl = monitor_run(crits, case, run)
        return run


def monitors_of(checked) -> dict[str, tuple]:
    """{case id: the STL criteria judged on it} over every requirement of ``checked``."""
    monitors: dict[str, list] = {}
    for r in checked.requirements:
        for c in r.criteria:
            if is_stl_criterion(c):
                for cid in (c.cases or r.verified_by):
                    if c not in monitors.setdefault(cid, []):
                        monitors[cid].append(c)
    return {k: tuple(v) for k, v in monitors.items()}


def with_monitors(evidence: Callable, checked) -> Callable:
    """The evidence function with the STL monitors of every case attached (unchanged when there are none)."""
    monitors = monitors_of(checked)
    return MonitoredEvidence(evidence, monitors) if monitors else evidence


def stl_record(c: StlCriterion, outcome) -> dict | None:
    return (getattr(outcome, "stl", None) or {}).get(c.key)


def judge_stl(c: StlCriterion, record: Any) -> tuple[str, float | None, float | None, str]:
    """(status, margin, normalised margin, reason): pass when robustness >= 0; a horizon past the end of
    the trace is inconclusive; no record (the case produced no trace to monitor) is an evidence error."""
    if not isinstance(record, Mapping):
        return ERROR, None, None, f"{c.metric} was not monitored on this case (no simulation trace)"
    rho = record.get("robustness")
    status = record.get("status")
    if status == INCONCLUSIVE:
        return INCONCLUSIVE_STATUS, rho, rho, f"{c.metric} inconclusive: {record.get('reason')}"
    if status == FAIL:
        return FAIL, rho, rho, f"{c.metric}: {record.get('reason')}"
    if status == PASS:
        return PASS, rho, rho, ""
    if status == NOT_APPLICABLE:
        return NOT_APPLICABLE, None, None, f"{c.metric} not applicable: {record.get('reason')}"
    return ERROR, None, None, f"{c.metric}: unknown monitor status {status!r}"


def summary(record: Mapping | None) -> dict | None:
    """The report's view of a record: everything (the robustness series included)."""
    return None if record is None else dict(record)


def horizon_problems(reqs, cases: Mapping) -> Iterator[Problem]:
    """A bounded horizon longer than a case it applies to: every verdict on it would be inconclusive."""
    for r in reqs:
        seen: dict[str, int] = {}
        for i, c in enumerate(r.criteria):
            if not is_stl_criterion(c):
                continue
            if c.name in seen:
                yield Problem("error", "stl-schema", f"STL criterion name '{c.name}' is used twice (criteria[{seen[c.name]}] "
                              f"and criteria[{i}])", str(r.path), c.line, f"criteria[{i}].name", r.id)
            seen.setdefault(c.name, i)
            for cid in (c.cases or r.verified_by):
                case = cases.get(cid)
                dur = getattr(case, "duration_s", None)
                if isinstance(dur, (int, float)) and c.compiled.horizon_s > float(dur) + 1e-9:
                    yield Problem("warning", "stl-horizon",
                                  f"the horizon of {c.metric} ({c.compiled.horizon_s:g} s) runs past the end of case "
                                  f"'{cid}' ({float(dur):g} s): its verdict there will be inconclusive",
                                  str(r.path), c.line, f"criteria[{i}]", r.id)
