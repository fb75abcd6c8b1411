"""What a campaign worker does: compile the simulator once, then run batches of samples.

A sample is one parameter vector run through every scenario of the campaign; each requirement is
judged with :func:`verification.evaluate.judge` (the requirements engineer's margins) on the
scenarios it applies to. The requirement's margin in a sample is its smallest normalised margin
over its criteria x scenarios, and the sample violates it when any criterion fails.

Everything here is a pure function of (job, index, values): the same sample gives the same record
on any worker of any machine, whatever else that worker ran before.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

from thsa_verify.verification.campaign.spec import Check, Spec, vary_case
from thsa_verify.verification.evidence.cases import Case
from thsa_verify.verification.errors import InputError, SimulationDiverged
from thsa_verify.verification.evidence.evaluate import FAIL, judge

_WARM = False
_CONFIGS: dict = {}


def base_config(name: str):
    """The case's configuration, parsed once per process (parsing the YAML costs as much as a short run)."""
    if name not in _CONFIGS:
        from thsa_verify.model.params import ConfigError, load_config

        try:
            _CONFIGS[name] = load_config(name)
        except ConfigError as exc:
            raise InputError(str(exc)) from None
    return _CONFIGS[name]


@dataclass(frozen=True)
class Job:
    """The part of a spec a worker needs (picklable, sent with every batch; a few kB)."""

    keys: tuple[str, ...]
    cases: tuple[Case, ...]
    checks: tuple[Check, ...]
    dt_s: float | None
    conditions: tuple[str, ...] = ()  # the keys that are scenario profile fields, not model parameters

    @classmethod
    def from_spec(cls, spec: Spec) -> "Job":
        return cls(tuple(spec.keys), spec.cases, spec.checks, spec.dt_s, tuple(d.key for d in spec.conditions))

    def metrics_needed(self) -> dict[str, set[str]]:
        out: dict[str, set[str]] = {c.id: set() for c in self.cases}
        for ch in self.checks:
            for crit, cids in ch.criteria:
                for cid in cids:
                    out[cid].add(crit.metric)
        return out


def warm_up() -> float:
    """Compile (or load from numba's on-disk cache) the default solver once per process."""
    global _WARM
    if _WARM:
        return 0.0
    start = time.perf_counter()
    from thsa_verify.model.params import resolve
    from thsa_verify.model.scenario import Scenario
    from thsa_verify.model.simulator import simulate

    simulate(resolve("full"), Scenario(0.005, {"shape": "constant", "value": 0.0}, {"shape": "constant", "value": 0.0}),
             dt=5e-5)
    _WARM = True
    return time.perf_counter() - start


def sets_of(keys, values) -> list[str]:
    """``--set`` strings; ``repr`` of a float reads back to the same float, bit for bit."""
    return [f"{k}={float(v)!r}" for k, v in zip(keys, values)]


def run_sample(job: Job, index: int, values) -> dict:
    """One record: the sample's parameters, the metrics the criteria read, and a margin per requirement."""
    from thsa_verify.verification.evidence.case_run import run_case

    params = {k: float(v) for k, v in zip(job.keys, values)}
    sets = sets_of([k for k in job.keys if k not in job.conditions], [params[k] for k in job.keys if k not in job.conditions])
    conditions = {k: params[k] for k in job.conditions}
    needed = job.metrics_needed()
    start = time.perf_counter()
    metrics: dict[str, dict] = {}
    try:
        for case in job.cases:
            run = run_case(vary_case(case, conditions), config=base_config(case.config), sets=sets, dt=job.dt_s)
            lacking = sorted(m for m in needed[case.id] if m in run.not_applicable)
            if lacking:  # the model under test cannot give them: an error sample, never a judged one
                raise InputError(f"case {case.id}: not applicable: " + "; ".join(f"{m}: {run.not_applicable[m]}" for m in lacking))
            metrics[case.id] = {m: run.metrics.get(m) for m in sorted(needed[case.id])}
    except (SimulationDiverged, InputError) as exc:
        return {"index": int(index), "params": params, "error": str(exc), "requirements": {}, "metrics": metrics,
                "wall_s": round(time.perf_counter() - start, 4)}
    reqs = {}
    for ch in job.checks:
        worst = None
        failed = False
        for crit, cids in ch.criteria:
            for cid in cids:
                status, _m, n, _why = judge(crit, metrics[cid].get(crit.metric))
                failed = failed or status == FAIL
                n = -1.0 if n is None else float(n)
                if worst is None or n < worst[0]:
                    worst = (n, cid, crit.metric)
        reqs[ch.requirement] = {"margin": worst[0], "failed": failed, "case": worst[1], "metric": worst[2]}
    return {"index": int(index), "params": params, "error": None, "requirements": reqs, "metrics": metrics,
            "wall_s": round(time.perf_counter() - start, 4)}


def run_batch(job: Job, items: list[tuple[int, list[float]]]) -> dict:
    """Run a batch of (index, values); returns the records and the compute time spent in this task."""
    start = time.perf_counter()
    warm = warm_up()
    records = [run_sample(job, i, v) for i, v in items]
    return {"records": records, "compute_s": time.perf_counter() - start - warm, "warm_s": warm}
