"""campaign.html: statistics table, histogram and sensitivity plots, worst samples with replay links."""
from __future__ import annotations

import re

from test_campaign_stats import records

from thsa_verify.reports.campaign_report import render_campaign
from thsa_verify.verification.campaign.spec import Check, Target
from thsa_verify.verification.campaign.stats import campaign_statistics


def results():
    stats = campaign_statistics(records(), ["p.a", "p.b", "p.c"], [Check("R-1", (), Target(0.01))])
    params = [{"key": k, "distribution": "uniform", "nominal": 0.5, "unit": "-", "low": 0.0, "high": 1.0,
               "mean": None, "sigma": None, "mode": None} for k in ("p.a", "p.b", "p.c")]
    return {"generated_at": "2026-12-12T00:00:00+00:00", "statistics": stats,
            "campaign": {"id": "c", "title": "t", "description": "d", "samples": 200, "design": "lhs", "seed": 1,
                         "dt_s": 5e-5, "spec": "c.yaml", "fingerprint": "f", "parameters": params, "cases": ["x"]},
            "run": {"computed": 200, "resumed_from": 0, "workers": 2, "wall_s": 1.0, "overhead_share": 0.01}}


def test_report_shows_the_verdict_plots_and_replayable_worst_samples():
    res = results()
    st = res["statistics"]["requirements"]["R-1"]
    names = [f"worst/R-1-s{w['index']}-x.yaml" for w in st["worst"]]
    html = render_campaign(res, {"R-1": names})
    assert html.count("<svg") == 2  # margin histogram and sensitivity bars
    assert f"{st['failures']} / 200" in html and "fail: P(violation) &gt;=" in html
    for n in names:
        assert f'href="{n}"' in html
    rows = re.findall(r'<td class="(pass|fail)">([+-]\d\.\d{5})</td>', html)
    assert [m for _, m in rows] == [f"{w['margin']:+.5f}" for w in st["worst"]]
    assert all(cls == ("fail" if w["failed"] else "pass") for (cls, _), w in zip(rows, st["worst"]))
    top = st["sensitivity"][0]
    assert f"{top['parameter']}</span> (rho {top['rho']:+.3f}, p " in html  # with its significance


def test_a_screened_parameter_shows_its_screen_and_a_plain_normal_does_not():
    res = results()
    res["campaign"]["parameters"][0].update(distribution="normal", mean=0.5, sigma=0.1, screen_limit=0.55, screen_sigma=0.005)
    res["campaign"]["parameters"][1].update(distribution="normal", mean=0.5, sigma=0.1)
    html = render_campaign(res, {"R-1": []})
    assert html.count("screened at acceptance") == 1 and "measured &le; 0.55" in html
