"""Shared helpers for the requirement-side tests (fake cases and evidence), plus checks on the shipped items."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import yaml

from thsa_verify.verification.evidence.metric_registry import METRICS
from thsa_verify.verification.requirements.items import default_requirements_dir, load_requirements

MISSION_IDS = ["THSA-SAF-001", "THSA-SAF-002", "THSA-SAF-003", "THSA-PER-001"]


@dataclass(frozen=True)
class FakeCase:
    id: str
    verifies: tuple[str, ...]
    title: str = "fake case"
    kind: str = "simulation"
    config: str = "full"
    duration_s: float = 1.0
    path: Path = Path("fake.yaml")
    raw: dict = field(default_factory=dict, hash=False, compare=False)
    lines: dict = field(default_factory=dict, hash=False, compare=False)


@dataclass
class FakeResult:
    t: list
    channels: dict


@dataclass
class FakeRun:
    case_id: str
    metrics: dict
    wall_s: float = 0.01
    fingerprint: str = "f" * 64
    config_name: str = "full"
    result: object = None
    quadrants: dict = field(default_factory=dict)
    noback_modes: set = field(default_factory=set)
    faults: list = field(default_factory=list)


def fake_case(cid: str, verifies, metrics: dict | None = None, **extra) -> FakeCase:
    raw = {"id": cid, "verifies": list(verifies), "fake_metrics": dict(metrics or {}), **extra}
    return FakeCase(cid, tuple(verifies), path=Path(f"/cases/{cid}.yaml"), raw=raw, lines={"verifies": 7})


def fake_evidence(case) -> FakeRun:
    """Metrics from the case's raw 'fake_metrics'; a short time series when 'series' is set."""
    raw = case.raw
    if raw.get("not_implemented"):
        raise NotImplementedError("fault injection is not built yet")
    result = None
    if raw.get("series"):
        n = 400
        t = [i * 0.01 for i in range(n)]
        v = [15.0 if i < n // 2 else -15.0 for i in range(n)]
        f = [20e3 if i % 100 < 50 else -20e3 for i in range(n)]
        result = FakeResult(t, {"speed_cmd_mm_s": v, "trim_speed_mm_s": [x * 0.98 for x in v], "load_force_N": f,
                                "motor_current_A": [x / 4e3 for x in f]})
    return FakeRun(case.id, dict(raw.get("fake_metrics", {})), result=result,
                   quadrants=dict(raw.get("quadrants", {})),
                   noback_modes={tuple(m) for m in raw.get("noback_modes", [])},
                   faults=list(raw.get("faults", [])))


def write_item(directory: Path, rid: str, **fields) -> Path:
    data = {"id": rid, "title": f"{rid} title", "text": f"The THSA shall do {rid}.", "rationale": "because",
            "type": "safety", "level": "system", "method": "test", "source": "paper section 3"}
    data.update(fields)
    data = {k: v for k, v in data.items() if v is not None}
    path = Path(directory) / f"{rid}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def crit(metric="max_hold_drift_um", op="<=", threshold=10.0, unit="um", **extra) -> dict:
    return {"metric": metric, "op": op, "threshold": threshold, "unit": unit, **extra}


def test_shipped_requirements_have_no_schema_errors():
    loaded = load_requirements(default_requirements_dir())
    assert [str(p) for p in loaded.problems] == []
    assert {r.id for r in loaded.requirements} >= set(MISSION_IDS)


def test_shipped_criteria_name_registered_metrics_with_their_units_and_rationales():
    for r in load_requirements().requirements:
        assert "shall" in r.text and len(r.rationale) > 80, r.id
        for c in r.criteria:
            if getattr(c, "compiled", None) is not None:  # an STL criterion: its signals and units are checked by verification/stl
                continue
            assert METRICS[c.metric].unit == c.unit, (r.id, c.metric)


def test_shipped_speed_loop_margins_are_verified_by_analysis():
    by_id = {r.id: r for r in load_requirements().requirements}
    margins = [r for r in by_id.values() if any(c.metric == "phase_margin_deg" for c in r.criteria)]
    assert margins and all(r.method == "analysis" for r in margins)
