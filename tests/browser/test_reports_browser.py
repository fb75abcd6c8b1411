"""The reports as a reviewer uses them: in Chromium at 1400 px (see conftest.py for the run they come from)."""
from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path

import pytest
from conftest import FAIL_ID, PLANTED_LIMIT_A, SUSPECT_ID

PAGES = ("traceability", "coverage", "campaign", "diagnosis")
OWN = PAGES  # every report: unique ids, provenance


class _Ids(HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids: list[str] = []
        self.hrefs: list[str] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if a.get("id"):
            self.ids.append(a["id"])
        for k in ("href", "xlink:href"):
            if (a.get(k) or "").startswith("#"):
                self.hrefs.append(a[k][1:])


def _page(reports, name) -> Path:
    return reports[name]


@pytest.mark.parametrize("name", PAGES)
def test_page_is_valid_fits_1400_px_and_logs_no_error(reports, page_at, artifacts, name):
    path = _page(reports, name)
    pg, errors = page_at(path)
    width = pg.evaluate("document.documentElement.scrollWidth")
    pg.screenshot(path=str(artifacts / f"{name}-1400.png"))
    pg.screenshot(path=str(artifacts / f"{name}-1400-full.png"), full_page=True)
    assert width <= 1400, f"{name}: the page is {width} px wide at a 1400 px window"
    assert errors == []
    broken = pg.evaluate("""() => Array.from(document.querySelectorAll('a[href^="#"]'))
        .map(a => decodeURIComponent(a.getAttribute('href').slice(1)))
        .filter(id => id && !document.getElementById(id))""")
    assert broken == [], f"{name}: in-page links without a target: {broken[:10]}"


@pytest.mark.parametrize("name", OWN)
def test_page_has_unique_ids_and_its_provenance(reports, name):
    import subprocess

    html = reports[name].read_text(encoding="utf-8")
    parsed = _Ids()
    parsed.feed(html)
    dup = sorted({i for i in parsed.ids if parsed.ids.count(i) > 1})
    assert not dup, f"duplicate ids in {name}: {dup[:10]}"
    assert not [h for h in parsed.hrefs if h not in set(parsed.ids)]
    assert 'id="provenance"' in html and "thsa-verify " in html
    head = subprocess.run(["git", "rev-parse", "--short=7", "HEAD"], capture_output=True, text=True,
                          cwd=Path(__file__).parent).stdout.strip()
    if head:
        assert head in html, "the report names the commit it was made from"


def _visible_rows(pg) -> list[str]:
    return pg.evaluate("""() => Array.from(document.querySelectorAll('#matrix tbody tr'))
        .filter(tr => tr.offsetParent !== null).map(tr => tr.dataset.id)""")


def _visible(pg, selector) -> list[str]:
    return pg.evaluate(f"""() => Array.from(document.querySelectorAll('{selector}'))
        .filter(e => e.offsetParent !== null).map(e => e.id)""")


def test_filters_and_search_change_the_rows_and_the_detail_sections(reports, page_at):
    res = reports["results"]
    pg, errors = page_at(reports["traceability"])
    every = _visible_rows(pg)
    assert len(every) >= len(res["requirements"])
    failing = {r["id"] for r in res["requirements"] if r["status"] == "fail"}
    assert FAIL_ID in failing
    pg.select_option("#f-status", "fail")
    assert set(_visible_rows(pg)) == failing
    assert {s.removeprefix("req-") for s in _visible(pg, "section.reqdetail")} == failing
    pg.select_option("#f-status", "")
    pg.fill("#f-text", "jam-up-tension")  # a case id: the rows of the requirements it verifies
    linking = {r["id"] for r in res["requirements"] if any(c["id"] == "jam-up-tension" for c in r["cases"])}
    assert linking and set(_visible_rows(pg)) == linking
    assert "case-jam-up-tension" in _visible(pg, "section.casedetail")
    assert "case-hold-tension-limit-load" not in _visible(pg, "section.casedetail")
    pg.fill("#f-text", "")
    pg.check("#f-suspect")
    assert set(_visible_rows(pg)) == {r["id"] for r in res["requirements"] if r["suspect"]} == {SUSPECT_ID}
    pg.uncheck("#f-suspect")
    assert len(_visible_rows(pg)) == len(every)
    assert errors == []


def test_search_reaches_the_detail_sections(reports, page_at):
    pg, _ = page_at(reports["traceability"])
    rationale = next(r for r in reports["results"]["requirements"] if r["id"] == SUSPECT_ID)["rationale"]
    phrase = " ".join(rationale.split()[2:5])  # words of the rationale, shown only in the detail section
    pg.fill("#f-text", phrase)
    assert SUSPECT_ID in _visible_rows(pg)


def test_failing_and_suspect_requirements_are_visibly_marked(reports, page_at, artifacts):
    pg, _ = page_at(reports["traceability"])
    fail_status = pg.locator(f'#matrix tr[data-id="{FAIL_ID}"] td.p2')
    assert "fail" in fail_status.inner_text()
    assert fail_status.evaluate("e => getComputedStyle(e).backgroundColor") == "rgb(246, 196, 192)"
    susp = pg.locator(f'#matrix tr[data-id="{SUSPECT_ID}"] .susp')
    assert susp.is_visible() and susp.inner_text() == "suspect"
    section = pg.locator(f'[id="req-{SUSPECT_ID}"]')
    assert "reviewed by Test Reviewer on 2026-01-02" in section.inner_text()
    assert section.locator("del", has_text="40").first.is_visible() and section.locator("ins", has_text="45").first.is_visible()
    section.screenshot(path=str(artifacts / "traceability-suspect-item.png"))
    fail_row = pg.locator(f'[id="req-{FAIL_ID}"] table.crit td.fail').first
    assert fail_row.is_visible()
    # the failing criterion's plot: threshold at the planted limit, failing region shaded, collapsed by default
    plot = pg.locator(f'[id="req-{FAIL_ID}"] tr.plotrow details').first
    assert plot.evaluate("d => d.open") is False
    plot.locator("summary").click()
    svg = plot.locator("svg")
    assert svg.is_visible()
    text = svg.text_content()
    assert f"threshold <= {PLANTED_LIMIT_A:g} A" in text and "failing region" in text and "sets the value" in text
    plot.screenshot(path=str(artifacts / "traceability-failing-criterion-plot.png"))


def test_each_matrix_cell_opens_its_case_criterion_evidence(reports, page_at):
    pg, _ = page_at(reports["traceability"])
    cell = pg.locator(f'#matrix tr[data-id="{FAIL_ID}"] td.cell a[href^="#ev-"]').first
    href = cell.get_attribute("href")
    cell.click()
    assert pg.evaluate("location.hash") == href
    target = pg.locator(f'[id="{href[1:]}"]')
    assert target.evaluate("e => e.closest('section').id") == f"req-{FAIL_ID}"
    case = href.split(FAIL_ID + "-")[1]
    assert target.locator("td").first.inner_text() == case


def test_matrix_scrolls_inside_its_box_with_the_id_status_and_margin_pinned(reports, page_at):
    pg, errors = page_at(reports["traceability"], width=700)  # narrow enough that the case columns overflow
    wrap = pg.locator("#matrix-wrap")
    assert wrap.evaluate("e => e.scrollWidth > e.clientWidth")
    cells = [pg.locator(f"#matrix tbody tr:first-child td.{p}") for p in ("p1", "p2", "p3")]
    before = [c.bounding_box()["x"] for c in cells]
    last = pg.locator("#matrix tbody tr:first-child td").last
    x0 = last.bounding_box()["x"]
    wrap.evaluate("e => { e.scrollLeft = 400; }")
    assert [c.bounding_box()["x"] for c in cells] == before
    assert last.bounding_box()["x"] < x0
    head = pg.locator("#matrix thead tr").bounding_box()["height"]
    assert head < 90, f"matrix header is {head} px tall"
    assert errors == []


def test_print_layout_opens_the_collapsed_plots(reports, page_at):
    pg, _ = page_at(reports["traceability"])
    closed = pg.evaluate("document.querySelectorAll('details:not([open])').length")
    assert closed > 0
    pg.evaluate("window.dispatchEvent(new Event('beforeprint'))")
    assert pg.evaluate("document.querySelectorAll('details:not([open])').length") == 0
    pg.emulate_media(media="print")
    assert pg.locator(".controls").evaluate("e => getComputedStyle(e).display") == "none"
    pg.evaluate("window.dispatchEvent(new Event('afterprint'))")
    assert pg.evaluate("document.querySelectorAll('details:not([open])').length") == closed


def test_coverage_names_link_into_the_matrix(reports, page_at):
    pg, _ = page_at(reports["coverage"])
    links = pg.evaluate("""() => Array.from(document.querySelectorAll('a[href^="traceability.html#"]'))
        .map(a => a.getAttribute('href').split('#')[1])""")
    assert links
    html = reports["traceability"].read_text(encoding="utf-8")
    ids = set(re.findall(r'\sid="([^"]+)"', html))
    assert {f"req-{FAIL_ID}", "case-jam-up-tension"} <= set(links)
    assert not [x for x in links if x not in ids]
