"""Campaigns on real Dask clusters (processes): same statistics whatever the worker count, no sample
lost or duplicated when a worker dies, and `--resume` finishing a campaign that was killed."""
from __future__ import annotations

import json
import logging
import os
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pytest
import yaml

from thsa_verify.verification.campaign.spec import load_spec
from thsa_verify.verification.cli.campaign import exit_status
from thsa_verify.verification.campaign.run import Progress, run_campaign

ROOT = Path(__file__).resolve().parent.parent
SAMPLES = 24

CASE = {
    "id": "short-track-up-tension", "title": "1.5 s trim up at 15 mm/s under 20 kN tension (test)",
    "kind": "simulation", "config": "full", "duration_s": 1.5,
    "command": {"shape": "trapezoid", "amplitude": 15.0, "accel": 30.0, "start_s": 0.2, "hold_s": 0.6},
    "load": {"shape": "constant", "value": 20000.0}, "faults": [], "verifies": ["THSA-PER-001", "THSA-SAF-004"],
}
SPEC = {
    "id": "short", "title": "short test campaign", "samples": SAMPLES, "seed": 11, "design": "lhs", "dt_s": 5e-5,
    "requirements": {"THSA-PER-001": {"target": 0.1}, "THSA-SAF-004": {}},
    "scenarios": ["short-up.yaml", "short-down.yaml"],
    "parameters": {
        "noback.mu_c": {"distribution": "normal", "tolerance": "20%"},
        "noback.F_p": {"distribution": "uniform", "tolerance": "10%"},
        "load_path.b_pb": {"distribution": "uniform", "bounds": [0.65, 0.85]},
        "screw.f_c": {"distribution": "triangular", "tolerance": "20%"},
    },
}


@pytest.fixture(scope="module")
def spec_file(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("campaign")
    (d / "short-up.yaml").write_text(yaml.safe_dump(CASE))
    down = dict(CASE, id="short-track-down-tension", title="1.5 s trim down under 20 kN tension (test)",
                command=dict(CASE["command"], amplitude=-15.0))
    (d / "short-down.yaml").write_text(yaml.safe_dump(down))
    (d / "short.yaml").write_text(yaml.safe_dump(SPEC))
    return d / "short.yaml"


@pytest.fixture(scope="module")
def reference(spec_file, tmp_path_factory) -> dict:
    """The campaign run in this process, batch after batch: the statistics every cluster must reproduce."""
    out = tmp_path_factory.mktemp("ref")
    res = run_campaign(load_spec(spec_file), out, here=True, progress=False, batch=5)
    res["out"] = out
    return res


def lines_of(path: Path) -> list[int]:
    return [json.loads(line)["index"] for line in path.read_text().splitlines()]


def cluster(n: int):
    from distributed import Client, LocalCluster

    c = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.ERROR)
    return c, Client(c)


@pytest.fixture(scope="module")
def two_workers():
    c, client = cluster(2)
    yield client
    client.shutdown()
    c.close()


def test_one_and_two_worker_clusters_give_bit_identical_statistics(spec_file, reference, two_workers, tmp_path):
    spec = load_spec(spec_file)
    c, one = cluster(1)
    try:
        single = run_campaign(spec, tmp_path / "w1", client=one, progress=False, batch=7)
    finally:
        one.shutdown()
        c.close()
    double = run_campaign(spec, tmp_path / "w2", client=two_workers, progress=False, batch=3)  # other split too
    assert (single["run"]["workers"], double["run"]["workers"]) == (1, 2)
    assert json.dumps(single["statistics"], sort_keys=True) == json.dumps(double["statistics"], sort_keys=True)
    assert double["statistics"] == reference["statistics"]
    st = reference["statistics"]["requirements"]["THSA-PER-001"]
    assert st["samples"] == SAMPLES and len({w["index"] for w in st["worst"]}) == 5
    assert st["margin"]["quantiles"]["0"] < st["margin"]["quantiles"]["1"]  # the tolerances do move the margin


class KillOneWorker(Progress):
    """Kills a worker process (SIGKILL) when the first batch has been stored, i.e. mid-campaign."""

    def __init__(self, client):
        super().__init__("kill", SAMPLES, 0, tty=False)
        self.client, self.killed = client, None

    def update(self, done: int) -> None:
        if self.killed is None:
            pids = self.client.run(os.getpid)
            self.killed = sorted(pids.values())[0]
            os.kill(self.killed, signal.SIGKILL)


def test_a_worker_killed_mid_campaign_loses_and_duplicates_no_sample(spec_file, reference, two_workers, tmp_path):
    client = two_workers
    bar = KillOneWorker(client)
    res = run_campaign(load_spec(spec_file), tmp_path / "k", client=client, progress=bar, batch=2)
    assert bar.killed is not None
    client.wait_for_workers(2, timeout=60)
    assert bar.killed not in client.run(os.getpid).values()  # the nanny started a new worker process
    idx = lines_of(tmp_path / "k" / "samples.jsonl")
    assert sorted(idx) == list(range(SAMPLES)) and max(Counter(idx).values()) == 1
    assert res["statistics"] == reference["statistics"]


def test_resume_completes_a_killed_campaign_without_recomputing(spec_file, reference, tmp_path):
    out = tmp_path / "r"
    args = [sys.executable, "-m", "thsa_verify.verification.cli.app", "campaign", str(spec_file), "--out", str(out), "--jobs", "2",
            "--batch", "1"]
    proc = subprocess.Popen(args, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    samples = out / "samples.jsonl"
    deadline = time.time() + 90
    while time.time() < deadline and proc.poll() is None:
        if samples.exists() and samples.read_text().count("\n") >= 2:
            break
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)  # the client, the cluster and its workers, mid-campaign
    proc.wait()
    before = samples.read_bytes().count(b"\n")
    assert 2 <= before < SAMPLES, f"the kill must land mid-campaign ({before} of {SAMPLES} samples written)"
    kept = lines_of(samples)[:before]

    done = subprocess.run(args + ["--resume", "--json"], cwd=ROOT, capture_output=True, text=True, timeout=180)
    assert done.returncode == exit_status(reference["statistics"]["requirements"].values()), done.stderr[-2000:]
    res = json.loads(done.stdout)
    idx = lines_of(samples)
    assert sorted(idx) == list(range(SAMPLES)) and max(Counter(idx).values()) == 1
    assert idx[:before] == kept  # the finished samples were kept, not recomputed
    assert res["run"]["resumed_from"] == before and res["run"]["computed"] == SAMPLES - before
    assert res["statistics"] == reference["statistics"]
    assert (out / "campaign.html").exists() and (out / "results.json").exists()


def test_worst_samples_replay_with_verify_simulate(spec_file, reference):
    from thsa_verify.verification.campaign.run import write_replays

    spec = load_spec(spec_file)
    out = reference["out"]
    names = write_replays(spec, reference, out)
    worst = reference["statistics"]["requirements"]["THSA-PER-001"]["worst"][0]
    path = out / names["THSA-PER-001"][0]
    proc = subprocess.run([sys.executable, "-m", "thsa_verify.verification.cli.app", "simulate", "--case", str(path), "--dt", "5e-05", "--json"],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    m = json.loads(proc.stdout)["metrics"]
    rec = {json.loads(x)["index"]: json.loads(x) for x in (out / "samples.jsonl").read_text().splitlines()}[worst["index"]]
    assert m["E_vmax_pct"] == rec["metrics"][worst["case"]]["E_vmax_pct"]
    assert m["E_vmean_pct"] == rec["metrics"][worst["case"]]["E_vmean_pct"]


def test_verify_run_hook_gives_statistical_verdicts_on_an_existing_scheduler(spec_file, reference, two_workers, tmp_path):
    from thsa_verify.verification.cli.campaign import run_hook

    specs = tmp_path / "specs"
    specs.mkdir()
    raw = dict(SPEC, scenarios=[str(spec_file.parent / s) for s in SPEC["scenarios"]])
    (specs / "short.yaml").write_text(yaml.safe_dump(raw))
    address = two_workers.scheduler.address
    hook = run_hook(tmp_path / "report", scheduler=address, specs_dir=specs)
    got = hook(["THSA-PER-001", "THSA-SAF-004"], {})
    assert set(got) == {"THSA-PER-001"}  # only PER-001 declares a target in this spec
    (v,) = got["THSA-PER-001"]
    ref = reference["statistics"]["requirements"]["THSA-PER-001"]
    assert (v["failures"], v["samples"], v["p_upper"]) == (ref["failures"], SAMPLES, ref["p_upper_95"])
    assert v["status"] == ref["verdict"]["status"] and v["target"] == 0.1
    assert (tmp_path / "report" / v["report"]).exists()
    assert len(two_workers.scheduler_info()["workers"]) == 2  # a cluster given by address is left running
    samples = next((tmp_path / "report" / "campaigns").iterdir()) / "samples.jsonl"
    before = samples.read_text()
    assert hook(["THSA-PER-001"], {}) == got and samples.read_text() == before  # unchanged campaign: nothing recomputed


def test_a_saltelli_campaign_reports_sobol_indices(spec_file, tmp_path):
    from thsa_verify.reports.campaign_report import render_campaign

    path = spec_file.parent / "short-saltelli.yaml"
    path.write_text(yaml.safe_dump(dict(SPEC, design="saltelli")))  # 4 variables: 24 = 4 x (4 + 2) samples
    res = run_campaign(load_spec(path), tmp_path / "s", here=True, progress=False)
    sob = res["statistics"]["requirements"]["THSA-PER-001"]["sobol"]
    assert sorted(r["parameter"] for r in sob) == sorted(SPEC["parameters"])
    assert all(r["total"] >= sob[-1]["total"] for r in sob)
    assert "Sobol indices of the margin" in render_campaign(res, {})
