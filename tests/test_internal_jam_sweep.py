"""THSA-SAF-012's internal-jam sweep labels each magnitude by simulation (trust review finding 2)."""
from __future__ import annotations

import pytest

from thsa_verify.model.params import resolve
from thsa_verify.verification.evidence import analyses


@pytest.fixture(scope="module")
def cfg():
    return resolve("full")


def test_the_slip_at_the_stop_is_measured_apart_from_the_cruise(cfg):
    """Such a jam was 'slow-slip' by projecting the stop's slip; simulated, the limiter holds through the cruise,
    slips once at the stop (2188 N: 1.47 deg at the 192 N*m setting) and then holds at rest, and no monitor fires."""
    detail: dict = {}
    assert analyses.classify_internal_jam(cfg, 2187.5, detail=detail) == "stop-slip"
    assert detail["cruise"] <= analyses.SLIP_TOLERANCE_DEG and detail["rest"] <= analyses.SLIP_TOLERANCE_DEG
    assert 1.0 < detail["stop"] < analyses.STOP_SLIP_LIMIT_DEG


def test_a_jam_below_the_stop_slip_is_harmless_and_a_large_one_detected(cfg):
    assert analyses.classify_internal_jam(cfg, 1500.0) == "harmless"
    assert analyses.classify_internal_jam(cfg, 5000.0) == "detected"


def test_a_stop_slip_past_the_position_threshold_is_harmful(cfg):
    """The scope decision admits a slip at the stop only below the jam monitor's 2 deg position threshold: with
    the jam monitor inhibited, 2500 N slips several degrees at the stop undetected, which is undetected-harmful."""
    blind = resolve("full", sets=["monitor.jam_angle_threshold=1000", "monitor.jam_speed_threshold=1000000"])
    detail: dict = {}
    assert analyses.classify_internal_jam(blind, 2500.0, detail=detail) == "undetected-harmful"
    assert detail["stop"] > analyses.STOP_SLIP_LIMIT_DEG and detail["cruise"] <= analyses.SLIP_TOLERANCE_DEG
    assert analyses.classify_internal_jam(cfg, 2500.0) == "detected"
