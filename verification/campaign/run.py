"""Run a campaign on Dask: a local cluster sized to the cores, or an existing one by address.

The samples still missing from the campaign file are cut into batches of consecutive indices,
each long enough (>= MIN_BATCH_S of compute, aiming at TARGET_BATCH_S) that scheduling stays a
small share of the work, and short enough that every worker gets several. The batch size adapts
to the measured time per sample as batches return. At most two batches per worker are in
flight, so a campaign of 10^6 samples does not flood the scheduler. Each worker compiles the
simulator once (a worker plugin, and the first task as a fallback). Records are appended to the
campaign file as batches finish, in completion order; statistics read them back sorted by index.
"""
from __future__ import annotations

import json
import math
import os
import sys
import time
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Callable, TextIO

import numpy as np

from thsa_verify.verification.campaign.spec import Spec, sample_values
from thsa_verify.verification.campaign.stats import campaign_statistics
from thsa_verify.verification.campaign.store import SampleStore
from thsa_verify.verification.campaign.work import Job, run_batch, warm_up
from thsa_verify.verification.errors import InputError

TARGET_BATCH_S = 2.0
MIN_BATCH_S = 0.5
BATCHES_PER_WORKER = 4
IN_FLIGHT_PER_WORKER = 2
STEP_COST_S = 6e-8      # compiled kernel, per step, for the first batch size estimate
CASE_OVERHEAD_S = 0.02  # metrics and bookkeeping per scenario run
RESULTS_SCHEMA = "thsa-campaign-results/1"


# ---------------------------------------------------------------- progress
class Progress:
    """A bar with rate and ETA on a terminal; plain lines (every 10 % or 10 s) otherwise."""

    def __init__(self, name: str, total: int, already: int, stream: TextIO | None = None, tty: bool | None = None):
        self.name, self.total, self.already = name, total, already
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty() if tty is None else tty
        self.start = time.perf_counter()
        self.last_line = 0.0
        self.last_pct = -1

    def line(self, done: int) -> tuple[str, float]:
        elapsed = time.perf_counter() - self.start
        new = done - self.already
        rate = new / elapsed if elapsed > 0 and new > 0 else 0.0
        eta = (self.total - done) / rate if rate > 0 else float("nan")
        pct = 100.0 * done / self.total if self.total else 100.0
        eta_s = "--:--" if not math.isfinite(eta) else time.strftime("%H:%M:%S", time.gmtime(eta))
        return f"{done}/{self.total} samples ({pct:.0f} %), {rate:.1f} samples/s, ETA {eta_s}", pct

    def update(self, done: int) -> None:
        text, pct = self.line(done)
        if self.tty:
            width = 30
            fill = int(width * pct / 100)
            self.stream.write(f"\r\033[K{self.name} [{'#' * fill}{'.' * (width - fill)}] {text}")
            self.stream.flush()
            return
        now = time.perf_counter()
        if int(pct // 10) > self.last_pct or now - self.last_line >= 10 or done == self.total:
            self.last_pct, self.last_line = int(pct // 10), now
            print(f"campaign {self.name}: {text}", file=self.stream, flush=True)

    def restart(self) -> None:
        """Count the rate from now (the cluster is up, the first batch is being sent)."""
        self.start = time.perf_counter()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


# ---------------------------------------------------------------- execution
@dataclass
class RunInfo:
    workers: int = 0
    batches: int = 0
    computed: int = 0
    wall_s: float = 0.0
    compute_s: float = 0.0
    warm_s: list = field(default_factory=list)
    address: str = ""

    @property
    def overhead_share(self) -> float | None:
        """Share of the workers' time not spent computing samples (scheduling, transfer, idle tail)."""
        if self.wall_s <= 0 or self.workers <= 0:
            return None
        return max(0.0, 1.0 - self.compute_s / (self.workers * self.wall_s))

    def as_dict(self) -> dict:
        return {"workers": self.workers, "batches": self.batches, "computed": self.computed,
                "wall_s": round(self.wall_s, 3), "compute_s": round(self.compute_s, 3),
                "samples_per_s": round(self.computed / self.wall_s, 3) if self.wall_s > 0 else None,
                "overhead_share": None if self.overhead_share is None else round(self.overhead_share, 4),
                "address": self.address}


def estimate_sample_s(spec: Spec) -> float:
    dt = spec.dt_s or 2e-5
    return sum(c.duration_s / dt * STEP_COST_S + CASE_OVERHEAD_S for c in spec.cases)


def batch_size(per_sample_s: float, remaining: int, workers: int) -> int:
    """Samples per batch: at least MIN_BATCH_S of work, at most TARGET_BATCH_S, and several batches per worker."""
    lo = max(1, math.ceil(MIN_BATCH_S / per_sample_s))
    hi = max(1, math.ceil(TARGET_BATCH_S / per_sample_s))
    spread = max(1, math.ceil(remaining / (BATCHES_PER_WORKER * max(workers, 1))))
    return max(lo, min(hi, spread))


def _client(scheduler: str | None, jobs: int | None):
    """A dask.distributed Client: to ``scheduler``, or to a new LocalCluster of ``jobs`` processes."""
    import logging

    from distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"cannot reach the Dask scheduler at {scheduler}: {exc}", field="--scheduler") from None
        return client, None
    n = jobs or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                           silence_logs=logging.ERROR)
    return Client(cluster), cluster


def _warm_plugin():
    from distributed.diagnostics.plugin import WorkerPlugin

    class WarmUp(WorkerPlugin):
        """Compile (or load from numba's cache) the simulator when a worker starts or restarts."""

        name = "thsa-simulator-warm-up"

        def setup(self, worker):
            warm_up()

    return WarmUp()


def execute_dask(job: Job, todo: list[int], values: np.ndarray, on_records: Callable[[list], None], *,
                 scheduler: str | None = None, jobs: int | None = None, per_sample_s: float = 0.1,
                 batch: int | None = None, client=None, on_start: Callable[[], None] | None = None) -> RunInfo:
    """Run the ``todo`` sample indices; ``on_records`` gets each finished batch's records."""
    from distributed import as_completed

    own = client is None
    cluster = None
    if own:
        client, cluster = _client(scheduler, jobs)
    info = RunInfo(address=str(client.scheduler.address) if scheduler else "local")
    try:
        client.register_plugin(_warm_plugin())
        if not client.nthreads():
            try:
                client.wait_for_workers(1, timeout=120)
            except TimeoutError:
                raise InputError(f"no worker joined the scheduler at {scheduler} within 120 s "
                                 f"(start some with `dask worker {scheduler} --nthreads 1`)", field="--scheduler") from None
        workers = max(1, sum(client.nthreads().values()))
        info.workers = workers
        queue = list(todo)
        pos = 0
        if on_start is not None:
            on_start()
        start = time.perf_counter()
        pending = as_completed()
        in_flight = 0

        def submit() -> None:
            nonlocal pos, in_flight
            size = batch or batch_size(per_sample_s, len(queue) - pos, workers)
            idx = queue[pos:pos + size]
            pos += size
            items = [(int(i), [float(v) for v in values[i]]) for i in idx]
            fut = client.submit(run_batch, job, items, key=f"thsa-campaign-{idx[0]}-{idx[-1]}-{os.getpid()}-{time.time_ns()}",
                                pure=False)
            pending.add(fut)
            in_flight += 1

        while pos < len(queue) and in_flight < IN_FLIGHT_PER_WORKER * workers:
            submit()
        for fut in pending:
            out = fut.result()
            in_flight -= 1
            info.batches += 1
            info.computed += len(out["records"])
            info.compute_s += out["compute_s"]
            if out["warm_s"]:
                info.warm_s.append(round(out["warm_s"], 3))
            per_sample_s = max(info.compute_s / max(info.computed, 1), 1e-4)
            on_records(out["records"])
            fut.release()
            workers = max(1, sum(client.nthreads().values()))  # workers may join or leave an existing cluster
            info.workers = max(info.workers, workers)
            while pos < len(queue) and in_flight < IN_FLIGHT_PER_WORKER * workers:
                submit()
        info.wall_s = time.perf_counter() - start
    finally:
        if own and cluster is not None:
            client.shutdown()  # our own local cluster: stop it (never done to a cluster given by --scheduler)
            cluster.close()
        elif own:
            client.close()
    return info


def execute_here(job: Job, todo: list[int], values: np.ndarray, on_records: Callable[[list], None],
                 per_sample_s: float = 0.1, batch: int | None = None) -> RunInfo:
    """The same batches in this process, one after the other (the one-process reference)."""
    info = RunInfo(workers=1, address="this process")
    start = time.perf_counter()
    pos = 0
    while pos < len(todo):
        size = batch or batch_size(per_sample_s, len(todo) - pos, 1)
        idx = todo[pos:pos + size]
        pos += size
        out = run_batch(job, [(int(i), [float(v) for v in values[i]]) for i in idx])
        info.batches += 1
        info.computed += len(out["records"])
        info.compute_s += out["compute_s"]
        per_sample_s = max(out["compute_s"] / max(len(out["records"]), 1), 1e-4)
        on_records(out["records"])
    info.wall_s = time.perf_counter() - start
    return info


# ---------------------------------------------------------------- the whole campaign
def manifest(spec: Spec) -> dict:
    return {"schema": "thsa-campaign/1", "id": spec.id, "spec": str(spec.path), "fingerprint": spec.fingerprint(),
            "samples": spec.samples, "seed": spec.seed, "design": spec.design, "dt_s": spec.dt_s,
            "parameters": [d.as_dict() for d in spec.parameters + spec.conditions], "cases": [c.id for c in spec.cases],
            "requirements": [ch.requirement for ch in spec.checks]}


def run_campaign(spec: Spec, out: Path, *, scheduler: str | None = None, jobs: int | None = None, resume: bool = False,
                 progress: Progress | None | bool = True, batch: int | None = None, here: bool = False, client=None) -> dict:
    """Run (or resume) a campaign into ``out``; returns the results mapping (also written as results.json)."""
    if jobs is not None and jobs < 1:
        raise InputError("must be at least 1", field="--jobs")
    if jobs is not None and scheduler:
        raise InputError("--jobs sizes the local cluster; with --scheduler the cluster's own workers run the campaign",
                         field="--jobs")
    if batch is not None and batch < 1:
        raise InputError("must be at least 1", field="--batch")
    store = SampleStore(Path(out), manifest(spec), resume)
    values = sample_values(spec)
    todo = store.missing()
    job = Job.from_spec(spec)
    bar = None
    if progress is True:
        bar = Progress(spec.id, spec.samples, spec.samples - len(todo))
    elif isinstance(progress, Progress):
        bar = progress

    def on_records(records: list) -> None:
        store.append(records)
        if bar is not None:
            bar.update(len(store.done))

    info = RunInfo()
    if todo:
        est = estimate_sample_s(spec)
        try:
            if here:
                info = execute_here(job, todo, values, on_records, est, batch)
            else:
                info = execute_dask(job, todo, values, on_records, scheduler=scheduler, jobs=jobs, per_sample_s=est,
                                    batch=batch, client=client, on_start=bar.restart if bar is not None else None)
        finally:
            if bar is not None:
                bar.close()
    records = store.done
    missing = store.missing()
    if missing:
        raise RuntimeError(f"campaign ended with {len(missing)} samples missing (first: {missing[:5]})")
    stats = campaign_statistics(records.values(), spec.keys, spec.checks, spec.sobol_base)
    results = {
        "schema": RESULTS_SCHEMA,
        "generated_at": datetime.now(timezone.utc).replace(microsecond=0).isoformat(),
        "campaign": {**manifest(spec), "title": spec.title, "description": spec.description,
                     "targets": {ch.requirement: None if ch.target is None else
                                 {"target": ch.target.probability, "confidence": ch.target.confidence} for ch in spec.checks}},
        "statistics": stats,
        "run": {**info.as_dict(), "resumed_from": spec.samples - len(todo)},
    }
    (Path(out) / "results.json").write_text(json.dumps(results, indent=2, sort_keys=True, allow_nan=False) + "\n",
                                            encoding="utf-8")
    return results


# ---------------------------------------------------------------- replayable worst samples
def replay_case(spec: Spec, record: dict, case_id: str, requirement: str) -> dict:
    """A case YAML mapping that `verify simulate --case FILE --dt <dt_s>` runs with the sample's parameters."""
    from thsa_verify.verification.campaign.spec import vary_case

    conds = {d.key for d in spec.conditions}
    case = next(c for c in spec.cases if c.id == case_id)
    case = vary_case(case, {k: v for k, v in record["params"].items() if k in conds})
    raw = {k: v for k, v in case.raw.items() if k not in ("sets", "seed", "generated_by")}
    sets = dict(case.raw.get("sets") or {})
    sets.update({k: float(v) for k, v in record["params"].items() if k not in conds})
    raw["id"] = f"campaign-{spec.id}-{case_id}-s{record['index']}"
    raw["title"] = f"{case.title} [campaign {spec.id}, sample {record['index']}, worst for {requirement}]"
    raw["sets"] = sets
    raw["seed"] = spec.seed
    raw["generated_by"] = (f"verify campaign {spec.path.name} --samples {spec.samples} --seed {spec.seed}: sample "
                           f"{record['index']} of the {spec.design} design; the campaign ran at dt = {spec.dt_s or 'default'} s")
    return raw


def write_replays(spec: Spec, results: dict, out: Path) -> dict[str, list[str]]:
    """Write the worst samples of each requirement as case YAML files in ``out/worst/``; returns their names."""
    import yaml

    from thsa_verify.verification.campaign.store import read_records

    records = read_records(Path(out) / "samples.jsonl", spec.samples)
    folder = Path(out) / "worst"
    folder.mkdir(parents=True, exist_ok=True)
    written: dict[str, list[str]] = {}
    for rid, st in results["statistics"]["requirements"].items():
        names = []
        for w in st["worst"]:
            raw = replay_case(spec, records[w["index"]], w["case"], rid)
            name = f"{rid}-s{w['index']}-{w['case']}.yaml"
            (folder / name).write_text(yaml.safe_dump(raw, sort_keys=False, allow_unicode=True), encoding="utf-8")
            names.append(f"worst/{name}")
        written[rid] = names
    return written
