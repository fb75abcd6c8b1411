"""Criteria -> verdicts with margins, roll-up over the derivation tree, justification.

Margin convention: positive means satisfied by that much. ``margin`` is in the criterion's unit;
``normalised`` divides it by the criterion's ``scale`` (or ``|threshold|``). Boolean and string
criteria score +1 / -1. A requirement's margin is the smallest normalised margin over its own
criteria x cases and over its children.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

from thsa_verify.verification.requirements.fingerprint import case_definition_fingerprint, review_stamp, verdict_fingerprint
from thsa_verify.verification.requirements.integrity import Checked, children_of
from thsa_verify.verification.evidence.metric_registry import METRICS
from thsa_verify.verification.requirements.items import Criterion, Requirement

PASS, FAIL, NOT_RUN, JUSTIFIED = "pass", "fail", "not-run", "justified"
INCONCLUSIVE, ERROR = "inconclusive", "error"
# Statuses, worst first: fail (the evidence says no), error (the evidence could not be computed: a
# diverged run, a missing metric, a lost kernel event), inconclusive (not enough evidence yet: too few
# valid exploration examples, a campaign short of the samples its target needs), not-run (a case the
# selection or the evidence does not cover yet), justified (a reviewed waiver), pass.
SEVERITY = {FAIL: 5, ERROR: 4, INCONCLUSIVE: 3, NOT_RUN: 2, JUSTIFIED: 1, PASS: 0}
# The model under test (verification/model_under_test) lacks what a criterion needs (a channel, a
# fault kind, a parameter): no evidence, by the model's nature rather than the selection; never a pass.
NOT_APPLICABLE = "not-applicable"
SEVERITY[NOT_APPLICABLE] = SEVERITY[NOT_RUN] - 0.5
EXPLORATION = "exploration"
CAMPAIGN = "campaign:"  # pseudo-case column of a campaign's statistical verdict: campaign:<spec id>
MUTATION = "mutation"   # pseudo-case column of the mutation adequacy verdict (verify mutate / verify run --mutants)
# Exit status of `verify run` (README): 0 every requirement passes or is justified, 1 one fails, 2 bad
# input (raised before any verdict), 3 some are only inconclusive or not run, 4 an evidence error.
EXIT = {PASS: 0, JUSTIFIED: 0, FAIL: 1, INCONCLUSIVE: 3, NOT_RUN: 3, ERROR: 4, NOT_APPLICABLE: 3}
MIN_VALID_FRACTION = 0.5  # an exploration with fewer valid examples than this share of its budget is inconclusive


@dataclass
class CaseOutcome:
    """What one case run left behind, light enough to pickle between processes."""

    case_id: str
    status: str  # 'ran', 'not-run' (the evidence cannot be produced yet) or 'error'
    reason: str = ""
    metrics: dict = field(default_factory=dict)
    wall_s: float = 0.0
    fingerprint: str = ""
    config_name: str = ""
    quadrants: dict = field(default_factory=dict)
    noback_modes: list = field(default_factory=list)
    faults: list = field(default_factory=list)
    bands: dict = field(default_factory=dict)  # (quadrant|band) -> time fraction, from the time series
    series: dict | None = None  # decimated {channel: (t, y)} for the plots
    details: dict = field(default_factory=dict)  # analysis detail (e.g. a magnitude sweep) shown with the evidence
    not_applicable: dict = field(default_factory=dict)  # metric -> why the model under test cannot give it
    stl: dict = field(default_factory=dict)  # STL monitor records by criterion key (verification/stl)


@dataclass
class CriterionVerdict:
    requirement: str
    criterion: Criterion
    case: str
    status: str
    value: Any = None
    margin: float | None = None
    normalised: float | None = None
    reason: str = ""
    fingerprint: str = ""
    stl: dict | None = None  # an STL criterion's monitor record: formula, robustness, time of the worst, series


@dataclass
class RequirementVerdict:
    requirement: Requirement
    status: str
    evidence_status: str
    margin: float | None
    criteria: list[CriterionVerdict]
    children: list[str]
    suspect: bool
    suspect_reasons: list[str]
    reason: str
    stamp: str
    exploration: dict | None = None
    campaigns: list = field(default_factory=list)  # statistical verdicts of the campaigns naming it

    @property
    def id(self) -> str:
        return self.requirement.id

    def cell(self, case_id: str) -> tuple[str, float | None] | None:
        """Verdict and smallest normalised margin of this requirement on one case (None: not linked)."""
        vs = [v for v in self.criteria if v.case == case_id]
        if not vs:
            return None
        status = max((v.status for v in vs), key=SEVERITY.__getitem__)
        ms = [v.normalised for v in vs if v.normalised is not None]
        return status, (min(ms) if ms else None)


@dataclass
class Evaluation:
    requirements: list[RequirementVerdict]
    outcomes: dict[str, CaseOutcome]
    mutation: dict | None = None  # verify mutate's kill matrix, when the run assessed it

    @property
    def by_id(self) -> dict[str, RequirementVerdict]:
        return {v.id: v for v in self.requirements}

    def summary(self) -> dict:
        st = [v.status for v in self.requirements]
        return {"requirements": len(st), "passed": st.count(PASS), "failed": st.count(FAIL),
                "not_run": st.count(NOT_RUN), "justified": st.count(JUSTIFIED),
                "inconclusive": st.count(INCONCLUSIVE), "errors": st.count(ERROR), "not_applicable": st.count(NOT_APPLICABLE),
                "suspect": sum(v.suspect for v in self.requirements), "cases": len(self.outcomes)}

    def exit_status(self) -> int:
        """0 every requirement passes (or is justified by a reviewed waiver); 1 one fails; 4 none fails
        but the evidence of one could not be computed; 3 the rest is inconclusive or not run."""
        return EXIT[worst(v.status for v in self.requirements)] if self.requirements else 0


def metric_kind(c: Criterion) -> str:
    info = METRICS.get(c.metric)
    return info.kind if info is not None else ("bool" if isinstance(c.threshold, bool) else "float")


def judge(c: Criterion, value: Any) -> tuple[str, float | None, float | None, str]:
    """(status, margin in the unit, normalised margin, reason) of one criterion on one value."""
    if getattr(c, "compiled", None) is not None:  # an STL criterion: the value is its monitor record
        from thsa_verify.verification.stl.hooks import judge_stl

        return judge_stl(c, value)
    if value is None:
        return FAIL, None, -1.0, f"{c.metric} has no value (the event did not occur)"
    kind = metric_kind(c)
    if kind in ("bool", "str") or c.op in ("==", "!="):
        ok = (value == c.threshold) if c.op == "==" else (value != c.threshold) if c.op == "!=" else False
        m = 1.0 if ok else -1.0
        return (PASS if ok else FAIL), m, m, "" if ok else f"{c.metric} = {value!r}, required {c.op} {c.threshold!r}"
    try:
        v = float(value)
    except (TypeError, ValueError):
        return FAIL, None, -1.0, f"{c.metric} = {value!r} is not a number"
    if math.isnan(v):
        return FAIL, None, -1.0, f"{c.metric} is NaN"
    thr = float(c.threshold)
    m = thr - v if c.op in ("<=", "<") else v - thr
    ok = m >= 0 if c.op in ("<=", ">=") else m > 0
    scale = c.scale if c.scale is not None else abs(thr)
    n = m / scale
    reason = "" if ok else f"{c.metric} = {v:.6g} {c.unit}".rstrip() + f", required {c.op} {thr:g}"
    return (PASS if ok else FAIL), m, n, reason


def _own_verdicts(req: Requirement, outcomes: Mapping[str, CaseOutcome], cases: Mapping, stamp: str) -> list[CriterionVerdict]:
    out = []
    for c in req.criteria:
        for cid in sorted(c.cases or req.verified_by):
            oc = outcomes.get(cid)
            case = cases.get(cid)
            cfp = case_definition_fingerprint(getattr(case, "raw", {}) or {}) if case is not None else ""
            fp = verdict_fingerprint(stamp, cfp, oc.fingerprint if oc else "")
            if oc is None:
                out.append(CriterionVerdict(req.id, c, cid, NOT_RUN, reason=f"case '{cid}' was not run", fingerprint=fp))
            elif oc.status == NOT_APPLICABLE:
                out.append(CriterionVerdict(req.id, c, cid, NOT_APPLICABLE, reason=f"case '{cid}': {oc.reason}", fingerprint=fp))
            elif c.metric in oc.not_applicable:
                out.append(CriterionVerdict(req.id, c, cid, NOT_APPLICABLE, fingerprint=fp,
                                            reason=f"case '{cid}': {c.metric} not applicable: {oc.not_applicable[c.metric]}"))
            elif oc.status != "ran":
                st = ERROR if oc.status == ERROR else NOT_RUN
                out.append(CriterionVerdict(req.id, c, cid, st, reason=f"case '{cid}': {oc.reason}", fingerprint=fp))
            elif getattr(c, "compiled", None) is not None:  # STL: judged on the monitor record of the case
                rec = (oc.stl or {}).get(c.key)
                status, m, n, why = judge(c, rec)
                out.append(CriterionVerdict(req.id, c, cid, status, m, m, n, why, fp, rec))
            elif c.metric not in oc.metrics:
                out.append(CriterionVerdict(req.id, c, cid, ERROR, fingerprint=fp,
                                            reason=f"case '{cid}' does not report metric '{c.metric}' (no evidence computes it)"))
            else:
                value = oc.metrics[c.metric]
                status, m, n, why = judge(c, value)
                out.append(CriterionVerdict(req.id, c, cid, status, value, m, n, why, fp))
    return out


def exploration_status(result: Mapping) -> tuple[str, str]:
    """(status, reason) of one exploration result: a counterexample fails; no valid example at all is an
    error (every generated scenario diverged or was rejected); fewer valid examples than
    MIN_VALID_FRACTION of the budget is inconclusive, saying how many are missing."""
    if result.get("falsified"):
        return FAIL, f"exploration found a counterexample: {result.get('counterexample')}"
    valid = int(result.get("search_examples", result.get("examples", 0)) or 0)
    invalid = int(result.get("invalid", 0) or 0)
    budget = int(result.get("budget") or (valid + invalid) or 0)
    why_invalid = "; ".join(result.get("invalid_reasons") or [])[:300]
    if valid == 0:
        return ERROR, (f"exploration had no valid example: all {invalid} generated scenarios diverged or were rejected"
                       + (f" ({why_invalid})" if why_invalid else ""))
    need = math.ceil(MIN_VALID_FRACTION * budget)
    if valid < need:
        return INCONCLUSIVE, (f"exploration inconclusive: {valid} valid examples of a budget of {budget} ({invalid} invalid), "
                              f"needs at least {need}" + (f" ({why_invalid})" if why_invalid else ""))
    return PASS, ""


def _exploration_verdict(req: Requirement, result: Mapping) -> CriterionVerdict:
    """An exploration result (issue 5's hook) counts as one more verdict of the requirement."""
    falsified = bool(result.get("falsified"))
    worst = result.get("worst_margin")
    crit = Criterion("exploration", "==", False, "", ())
    status, why = exploration_status(result)
    n = float(worst) if isinstance(worst, (int, float)) and not isinstance(worst, bool) else (-1.0 if falsified else None)
    if status in (ERROR, INCONCLUSIVE):
        n = None  # no margin without valid evidence
    return CriterionVerdict(req.id, crit, EXPLORATION, status, falsified, n, n, why)


def samples_needed(target: float, confidence: float, failures: int = 0) -> int:
    """Samples with ``failures`` failures that demonstrate P <= target at ``confidence`` (one-sided
    Clopper-Pearson; with zero failures n = ln(1 - confidence) / ln(1 - target))."""
    if failures == 0:
        return math.ceil(math.log(1.0 - confidence) / math.log(1.0 - target))
    from scipy.stats import beta

    n = failures + 1
    while beta.ppf(confidence, failures + 1, n - failures) > target and n < 10**8:
        n = int(n * 1.2) + 1
    return n


def _campaign_verdict(req: Requirement, stamp: str, v: Mapping) -> CriterionVerdict:
    """A campaign's statistical verdict (P(violation) <= target) counts as one more verdict; only a
    demonstrated target passes (fail and inconclusive are FAIL). Margin (target - upper bound) / target."""
    target, upper = float(v["target"]), float(v["p_upper"])
    ok = v["status"] == PASS
    n = (target - upper) / target
    crit = Criterion("P(violation)", "<=", target, "", ())
    case = f"{CAMPAIGN}{v['campaign']}"
    fp = verdict_fingerprint(stamp, case, str(v.get("report", "")))
    if v["status"] == INCONCLUSIVE:
        # Not yet demonstrated is not a failure: say what is missing, and give no margin.
        conf = float(v["confidence"])
        fails = int(v.get("failures", 0) or 0)
        need = samples_needed(target, conf, fails)
        why = (f"P(violation) <= {target:g} not yet demonstrated: upper bound {upper:.3g} at {100 * conf:g} % with "
               f"{v['samples']} samples and {fails} failure(s); {need} samples with no more failures would demonstrate it")
        return CriterionVerdict(req.id, crit, case, INCONCLUSIVE, upper, None, None, why, fp)
    why = "" if ok else (f"P(violation) <= target not demonstrated: upper bound {upper:.3g} at "
                         f"{100 * float(v['confidence']):g} % with {v['samples']} samples"
                         + (f" ({v['reason']})" if v.get("reason") else ""))
    return CriterionVerdict(req.id, crit, case, PASS if ok else FAIL, upper, target - upper, n, why, fp)


def _mutation_verdict(req: Requirement, row: Mapping) -> CriterionVerdict:
    """The mutation adequacy verdict (verify mutate's row for this requirement): killed by a mutant
    passes; evidence that no mutant fails (or a metric constant across every case and mutant) fails
    unless the item justifies it."""
    kills = list(row.get("killed_by") or [])
    const = list(row.get("constant_metrics") or [])
    crit = Criterion("killed_by", ">=", 1, "", ())
    if row.get("nominal") not in (PASS, None):
        return CriterionVerdict(req.id, crit, MUTATION, NOT_RUN, len(kills),
                                reason="mutation adequacy not assessed: the evidence does not pass on the shipped model")
    unkilled = list(row.get("criteria_cannot_fail") or [])  # own criteria no mutant fails (children do not count)
    if kills and not const and not unkilled:
        return CriterionVerdict(req.id, crit, MUTATION, PASS, len(kills), None, None, "")
    why = ("evidence cannot fail: no mutant of the catalogue fails it" if not kills else
           f"evidence cannot fail: metric(s) {', '.join(const)} take one value on every case and mutant" if const else
           f"criterion cannot fail: no mutant of the catalogue fails its own criterion(s) {', '.join(unkilled)}")
    if req.mutation_justification:
        return CriterionVerdict(req.id, crit, MUTATION, JUSTIFIED, len(kills), None, None,
                                f"{why}; justified: {req.mutation_justification}")
    return CriterionVerdict(req.id, crit, MUTATION, FAIL, len(kills), None, None, why)


def worst(statuses) -> str:
    statuses = list(statuses)
    return max(statuses, key=SEVERITY.__getitem__) if statuses else NOT_RUN


def evaluate(checked: Checked, outcomes: Mapping[str, CaseOutcome], only: set[str] | None = None,
             exploration: Mapping[str, Mapping] | None = None,
             campaigns: Mapping[str, list] | None = None,
             mutation: Mapping[str, Mapping] | None = None) -> Evaluation:
    """Verdicts for every requirement (or those in ``only`` and what they derive from them).

    ``campaigns`` maps a requirement id to its campaigns' statistical verdicts (cli_campaign.run_hook)."""
    reqs = {r.id: r for r in checked.requirements}
    kids = children_of(checked.requirements)
    selected = set(reqs) if only is None else closure(only, kids)
    done: dict[str, RequirementVerdict] = {}

    def visit(rid: str) -> RequirementVerdict:
        if rid in done:
            return done[rid]
        req = reqs[rid]
        stamp = review_stamp(req)
        own = _own_verdicts(req, outcomes, checked.cases, stamp)
        ex = (exploration or {}).get(rid)
        if ex is not None:
            own.append(_exploration_verdict(req, ex))
        stats = sorted((campaigns or {}).get(rid, []), key=lambda c: c["campaign"])
        own += [_campaign_verdict(req, stamp, c) for c in stats]
        mrow = (mutation or {}).get(rid)
        if mrow is not None:
            own.append(_mutation_verdict(req, mrow))
        child_vs = [visit(k) for k in kids.get(rid, []) if k in selected]
        statuses = [v.status for v in own] + [c.status for c in child_vs]
        evidence = worst(statuses)
        margins = [v.normalised for v in own if v.status in (PASS, FAIL) and v.normalised is not None]
        margins += [c.margin for c in child_vs if c.margin is not None]
        margin = min(margins) if margins else None
        reasons = [f"{v.case}: {v.reason}" if v.case not in v.reason else v.reason
                   for v in own if v.status not in (PASS,) and v.reason]
        reasons += [f"child {c.id} {c.status}" for c in child_vs if c.status not in (PASS, JUSTIFIED)]
        if not statuses:
            reasons.append("nothing to evaluate: no criteria, cases or children")
        waiver = req.justification
        if waiver is not None and req.reviewed != stamp:
            reasons.insert(0, "justification not applied: it is not reviewed yet (the review stamp does not cover it)")
            waiver = None
        status = JUSTIFIED if waiver is not None else evidence
        if waiver is not None:
            reasons.insert(0, f"justified: {waiver.reason} (approved by {waiver.approved_by})")
        susp = checked.suspects.get(rid, [])
        v = RequirementVerdict(req, status, evidence, margin, own, [c.id for c in child_vs], bool(susp), list(susp),
                               "; ".join(dict.fromkeys(reasons)), stamp, dict(ex) if ex is not None else None,
                               [dict(c) for c in stats])
        done[rid] = v
        return v

    for rid in sorted(selected):
        visit(rid)
    return Evaluation([done[r] for r in sorted(done)], dict(sorted(outcomes.items())))


def closure(only: set[str], kids: Mapping[str, list[str]]) -> set[str]:
    """``only`` plus every descendant (a parent's status needs its children)."""
    out, todo = set(), list(only)
    while todo:
        rid = todo.pop()
        if rid not in out:
            out.add(rid)
            todo.extend(kids.get(rid, []))
    return out


def needed_cases(checked: Checked, selected: set[str]) -> list[str]:
    by_id = checked.by_id
    return sorted({c for rid in selected for c in by_id[rid].verified_by if c in checked.cases})


def find_stale(results: Mapping, checked: Checked, evidence_fingerprints: Mapping[str, str] | None = None) -> list[str]:
    """Messages for every verdict in a results.json whose inputs no longer match the current files."""
    out = []
    reqs = checked.by_id
    for r in results.get("requirements", []):
        cur = reqs.get(r.get("id"))
        if cur is None:
            out.append(f"{r.get('id')}: requirement no longer exists")
        elif r.get("fingerprint") != review_stamp(cur):
            out.append(f"{r.get('id')}: text, criteria or links changed since the results were computed")
    for c in results.get("cases", []):
        case = checked.cases.get(c.get("id"))
        if case is None:
            out.append(f"case {c.get('id')}: no longer exists")
            continue
        if c.get("definition_fingerprint") != case_definition_fingerprint(getattr(case, "raw", {}) or {}):
            out.append(f"case {c.get('id')}: case definition changed since the results were computed")
        if evidence_fingerprints and c.get("id") in evidence_fingerprints and c.get("fingerprint") != evidence_fingerprints[c["id"]]:
            out.append(f"case {c.get('id')}: model configuration, parameters or solver settings changed")
    return out
