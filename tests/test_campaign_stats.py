"""Campaign statistics: exact binomial bounds, statistical verdicts, rank sensitivity, worst samples."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import binomtest

from thsa_verify.verification.campaign.spec import Check, Target
from thsa_verify.verification.campaign.stats import (campaign_statistics, clopper_pearson_interval, clopper_pearson_upper,
                                         samples_needed, statistical_verdict)


def test_zero_failures_still_give_an_honest_upper_bound():
    for n in (10, 300, 3000):
        up = clopper_pearson_upper(0, n, 0.95)
        assert up == pytest.approx(1 - 0.05 ** (1 / n), rel=1e-9)  # the "rule of three": about 3/N
        assert 2.9 / n < up < 3.1 / n or n == 10


@pytest.mark.parametrize("k,n", [(0, 50), (3, 50), (17, 200), (200, 200)])
def test_bounds_are_the_exact_clopper_pearson_ones(k, n):
    lo, hi = clopper_pearson_interval(k, n, 0.95)
    ref = binomtest(k, n).proportion_ci(confidence_level=0.95, method="exact")
    assert (lo, hi) == pytest.approx((ref.low, ref.high), abs=1e-12)
    one_sided = binomtest(k, n).proportion_ci(confidence_level=0.90, method="exact").high  # = one-sided 95 %
    assert clopper_pearson_upper(k, n, 0.95) == pytest.approx(one_sided, abs=1e-12)


def test_statistical_verdict_passes_only_when_the_bound_reaches_the_target():
    n = samples_needed(1e-3, 0.95)
    assert n == 2995
    assert statistical_verdict(0, n, 1e-3, 0.95)["status"] == "pass"
    short = statistical_verdict(0, n - 1, 1e-3, 0.95)
    assert short["status"] == "inconclusive" and "2995 failure-free samples" in short["reason"]
    assert statistical_verdict(30, 1000, 1e-3, 0.95)["status"] == "fail"  # 3 % observed: violation shown
    assert statistical_verdict(1, 1000, 1e-3, 0.95)["status"] == "inconclusive"


def records(n=200, seed=3):
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        a, b, c = rng.uniform(0, 1, 3)
        margin = 0.5 - 0.8 * a + 0.1 * b + 0.01 * rng.normal()  # 'a' drives the margin down, 'b' a little up
        out.append({"index": i, "params": {"p.a": a, "p.b": b, "p.c": c}, "error": None,
                    "requirements": {"R-1": {"margin": margin, "failed": margin < 0, "case": "x", "metric": "m"}}})
    return out


def test_sensitivity_lists_the_top_driver_first_with_its_sign():
    st = campaign_statistics(records(), ["p.a", "p.b", "p.c"], [Check("R-1", (), None)])["requirements"]["R-1"]
    sens = st["sensitivity"]
    assert [s["parameter"] for s in sens[:2]] == ["p.a", "p.b"]
    assert sens[0]["rho"] < -0.9 and sens[1]["rho"] > 0.05 and abs(sens[2]["rho"]) < abs(sens[1]["rho"])


def test_failures_worst_samples_and_quantiles_come_from_the_margins():
    recs = records()
    st = campaign_statistics(recs, ["p.a", "p.b", "p.c"], [Check("R-1", (), Target(0.01))])["requirements"]["R-1"]
    margins = sorted(r["requirements"]["R-1"]["margin"] for r in recs)
    assert st["failures"] == sum(m < 0 for m in margins) and st["samples"] == 200
    assert st["worst"][0]["margin"] == margins[0] and [w["margin"] for w in st["worst"]] == margins[:5]
    assert st["margin"]["quantiles"]["0"] == margins[0] and st["margin"]["quantiles"]["1"] == margins[-1]
    assert sum(st["margin"]["histogram"]["counts"]) == 200
    assert st["verdict"]["status"] == "fail"  # ~20 % of the samples violate a 1 % target


def test_statistics_do_not_depend_on_the_order_records_arrive_in():
    recs = records()
    checks = [Check("R-1", (), Target(0.01))]
    a = campaign_statistics(recs, ["p.a", "p.b", "p.c"], checks)
    b = campaign_statistics(list(reversed(recs)), ["p.a", "p.b", "p.c"], checks)
    assert a == b


def test_diverged_samples_are_counted_apart_not_as_passes():
    recs = records(50)
    recs[7] = {"index": 7, "params": recs[7]["params"], "error": "simulation diverged", "requirements": {}}
    st = campaign_statistics(recs, ["p.a", "p.b", "p.c"], [Check("R-1", (), None)])
    assert st["requirements"]["R-1"]["samples"] == 49 and st["requirements"]["R-1"]["errors"] == 1
    assert st["errors"] == [{"index": 7, "error": "simulation diverged"}]


def test_a_diverged_sample_keeps_a_target_from_passing():
    recs = [{"index": i, "params": {"p.a": float(i)}, "error": None,
             "requirements": {"R-1": {"margin": 1.0, "failed": False, "case": "x", "metric": "m"}}} for i in range(3000)]
    ok = campaign_statistics(recs, ["p.a"], [Check("R-1", (), Target(1e-3))])["requirements"]["R-1"]
    assert ok["verdict"]["status"] == "pass"
    recs[5] = {"index": 5, "params": {"p.a": 5.0}, "error": "diverged", "requirements": {}}
    bad = campaign_statistics(recs, ["p.a"], [Check("R-1", (), Target(1e-3))])["requirements"]["R-1"]
    assert bad["verdict"]["status"] == "inconclusive" and "diverged" in bad["verdict"]["reason"]


def test_saltelli_design_gives_sobol_indices_of_the_margin():
    from thsa_verify.verification.campaign.spec import unit_design

    n, keys = 256, ["p.a", "p.b", "p.c"]
    u = unit_design("saltelli", 3, n * 5, seed=4)
    assert u.shape == (n * 5, 3)
    assert np.array_equal(u[2 * n:3 * n, 1:], u[:n, 1:]) and np.array_equal(u[2 * n:3 * n, 0], u[n:2 * n, 0])  # AB_0
    recs = [{"index": i, "params": dict(zip(keys, row)), "error": None,
             "requirements": {"R-1": {"margin": float(row[0] + 0.1 * row[1]), "failed": False, "case": "x", "metric": "m"}}}
            for i, row in enumerate(u)]
    st = campaign_statistics(recs, keys, [Check("R-1", (), None)], sobol_base=n)["requirements"]["R-1"]
    sob = {r["parameter"]: r for r in st["sobol"]}
    assert [r["parameter"] for r in st["sobol"]] == keys  # largest total index first
    assert sob["p.a"]["first_order"] == pytest.approx(1 / 1.01, abs=0.05)  # additive: S_a = 1 / (1 + 0.1^2)
    assert sob["p.b"]["total"] == pytest.approx(0.01 / 1.01, abs=0.01) and abs(sob["p.c"]["total"]) < 0.005
    no = campaign_statistics(recs, keys, [Check("R-1", (), None)])["requirements"]["R-1"]
    assert no["sobol"] is None


def test_campaign_exit_status_tells_a_shown_violation_from_a_target_not_yet_demonstrated():
    from thsa_verify.verification.cli.campaign import exit_status

    shown, pending, done = (statistical_verdict(30, 100, 0.1, 0.95), statistical_verdict(0, 20, 0.1, 0.95),
                            statistical_verdict(0, 100, 0.1, 0.95))   # lower ~0.22 > 0.1; upper ~0.14 > 0.1; upper < 0.1
    assert (shown["status"], pending["status"], done["status"]) == ("fail", "inconclusive", "pass")
    ok = {"verdict": done, "errors": 0}
    assert exit_status([ok, {"verdict": pending, "errors": 0}]) == 3
    assert exit_status([{"verdict": pending, "errors": 0}, {"verdict": shown, "errors": 0}]) == 1
    assert exit_status([ok, {"verdict": dict(pending, status="inconclusive"), "errors": 2}]) == 4  # diverged samples
    assert exit_status([{"verdict": shown, "errors": 2}]) == 1  # a shown violation stays a fail
    assert exit_status([ok, {"verdict": None, "errors": 0}]) == 0 and exit_status([]) == 0
