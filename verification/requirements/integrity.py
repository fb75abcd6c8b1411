"""Integrity checks over requirement items and test cases.

Every check is a generator of :class:`~verification.requirements.Problem`; :func:`check_all` runs
them all, so one ``verify check`` lists every problem with its file, line and field. Errors block
``verify run`` (exit 2); warnings (suspect items) are reported and the run goes on.
"""
from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Iterator, Mapping

from thsa_verify.verification.errors import InputError
from thsa_verify.verification.requirements.fingerprint import review_stamp
from thsa_verify.verification.requirements.items import LoadResult, Problem, Requirement, load_requirements, suggest


@dataclass
class Checked:
    """Everything ``verify check`` and ``verify run`` need: items, cases, problems, suspects."""

    requirements: list[Requirement]
    cases: dict
    problems: list[Problem]
    suspects: dict[str, list[str]]

    @property
    def errors(self) -> list[Problem]:
        return [p for p in self.problems if p.level == "error"]

    @property
    def by_id(self) -> dict[str, Requirement]:
        out: dict[str, Requirement] = {}
        for r in self.requirements:
            out.setdefault(r.id, r)
        return out


def load_cases_checked(cases_dir: Path | None) -> tuple[dict, list[Problem]]:
    """Load the test cases through :mod:`verification.cases`, file by file: a bad case file becomes its own
    problem and the others still load, so one typo does not turn into a broken link on every item that
    names another case."""
    try:
        from thsa_verify.verification.evidence.cases import project_cases_dir, read_case_file
    except ImportError as exc:  # the case loader is part of the simulation side of the suite
        return {}, [Problem("error", "no-case-loader", f"cannot load test cases: {exc}", str(cases_dir or "verification/cases"))]
    d = Path(cases_dir) if cases_dir is not None else project_cases_dir()
    if not d.is_dir():
        return {}, [_bad_case(InputError("cases directory not found", path=d))]
    cases: dict = {}
    problems: list[Problem] = []
    for path in sorted(d.glob("*.yaml")):
        try:
            case = read_case_file(path)
        except InputError as exc:
            problems.append(_bad_case(exc, path))
            continue
        if case.id in cases:
            problems.append(_bad_case(InputError(f"duplicate case id '{case.id}' (also in {cases[case.id].path.name})",
                                                 path=path, line=case.lines.get("id"), field="id")))
            continue
        cases[case.id] = case
    return cases, problems


def _bad_case(exc: InputError, path: Path | None = None) -> Problem:
    """The loader's error as one problem, its message without the file:line prefix the problem prints itself."""
    where = getattr(exc, "path", None) or path
    line = getattr(exc, "line", None)
    msg = str(exc)
    for prefix in (f"{where}:{line}: ", f"{where}: "):
        msg = "\n".join(m[len(prefix):] if m.startswith(prefix) else m for m in msg.split("\n"))
    if getattr(exc, "field", None):
        msg = msg.replace(f"field '{exc.field}': ", "", 1)
    return Problem("error", "bad-case", msg, where and str(where), line, getattr(exc, "field", None))


def _case_where(case, key: str) -> dict:
    lines = getattr(case, "lines", {}) or {}
    return {"path": str(getattr(case, "path", "")) or None, "line": lines.get(key)}


def duplicate_ids(reqs: list[Requirement]) -> Iterator[Problem]:
    seen: dict[str, Requirement] = {}
    for r in sorted(reqs, key=lambda r: str(r.path)):
        if r.id in seen:
            first = seen[r.id]
            yield Problem("error", "duplicate-id", f"duplicate id '{r.id}' (first defined in {first.path}:{first.line('id') or 1})",
                          str(r.path), r.line("id"), "id", r.id)
        else:
            seen[r.id] = r


def broken_parent_links(reqs: list[Requirement], ids: set[str], unreadable: set[str] = frozenset()) -> Iterator[Problem]:
    for r in reqs:
        for p in r.parents:
            if p not in ids and p not in unreadable:
                yield Problem("error", "broken-link", f"parent '{p}' is not a known requirement{suggest(p, ids)}",
                              str(r.path), r.line("parents"), "parents", r.id)


def derivation_cycles(reqs: list[Requirement]) -> Iterator[Problem]:
    """Each cycle of the parents graph once, reported on its smallest id."""
    graph = {r.id: [p for p in r.parents if p != r.id] for r in reqs}
    where = {r.id: r for r in reqs}
    reported: set[frozenset] = set()
    for start in sorted(graph):
        stack = [(start, [start])]
        while stack:
            node, path = stack.pop()
            for nxt in graph.get(node, []):
                if nxt == start:
                    cyc = frozenset(path)
                    if cyc not in reported:
                        reported.add(cyc)
                        r = where[start]
                        yield Problem("error", "cycle", "derivation cycle: " + " -> ".join(path + [start]),
                                      str(r.path), r.line("parents"), "parents", r.id)
                elif nxt not in path and nxt in graph and nxt > start:
                    stack.append((nxt, path + [nxt]))


def case_links(reqs: list[Requirement], cases: Mapping, ids: set[str], unreadable: set[str] = frozenset(),
               unreadable_cases: set[str] = frozenset()) -> Iterator[Problem]:
    """verified_by and the cases' verifies must name existing items and agree both ways (a case whose file
    failed to load is not named again: its own error is reported)."""
    for r in reqs:
        for cid in r.verified_by:
            case = cases.get(cid)
            if case is None and cid in unreadable_cases:
                continue
            if case is None:
                yield Problem("error", "broken-link", f"verified_by names case '{cid}', which does not exist{suggest(cid, cases)}",
                              str(r.path), r.line("verified_by"), "verified_by", r.id)
            elif r.id not in tuple(getattr(case, "verifies", ()) or ()):
                yield Problem("error", "link-mismatch",
                              f"'{r.id}' is verified_by case '{cid}', but that case's verifies does not list '{r.id}'",
                              str(r.path), r.line("verified_by"), "verified_by", r.id)
    by_id = {r.id: r for r in reqs}
    for cid in sorted(cases):
        case = cases[cid]
        verifies = tuple(getattr(case, "verifies", ()) or ())
        if not verifies:
            yield Problem("error", "verifies-nothing", f"case '{cid}' verifies no requirement", field="verifies", **_case_where(case, "verifies"))
        for rid in verifies:
            if rid in unreadable:
                continue  # its file failed to parse: that error is already reported
            if rid not in ids:
                yield Problem("error", "broken-link", f"case '{cid}' verifies '{rid}', which is not a known requirement{suggest(rid, ids)}",
                              field="verifies", **_case_where(case, "verifies"))
            elif cid not in by_id[rid].verified_by:
                yield Problem("error", "link-mismatch",
                              f"case '{cid}' verifies '{rid}', but '{rid}' does not list '{cid}' in verified_by",
                              field="verifies", **_case_where(case, "verifies"))


def children_of(reqs: Iterable[Requirement]) -> dict[str, list[str]]:
    kids: dict[str, list[str]] = defaultdict(list)
    for r in reqs:
        for p in r.parents:
            kids[p].append(r.id)
    return {k: sorted(set(v)) for k, v in kids.items()}


def unverified(reqs: list[Requirement]) -> Iterator[Problem]:
    kids = children_of(reqs)
    for r in reqs:
        if not r.verified_by and not kids.get(r.id):
            level = "warning" if r.justification else "error"
            yield Problem(level, "verified-by-nothing",
                          f"'{r.id}' is verified by nothing: link a test case in verified_by or derive child requirements",
                          str(r.path), r.line("verified_by") or r.line("id"), "verified_by", r.id)


def suspect_items(reqs: list[Requirement]) -> dict[str, list[str]]:
    """Items whose normative content changed since their review stamp, and the items linked to them."""
    changed = {}
    for r in reqs:
        if r.reviewed is None:
            changed[r.id] = "was never reviewed (no 'reviewed' stamp)"
        elif r.reviewed != review_stamp(r):
            changed[r.id] = "changed (text, criteria, links, exploration or a linked case's scenario) since its review stamp"
    out: dict[str, list[str]] = {rid: [f"'{rid}' {why} (`verify review {rid}`)"] for rid, why in changed.items()}
    kids = children_of(reqs)
    for r in reqs:
        for p in r.parents:
            if p in changed:
                out.setdefault(r.id, []).append(f"link to parent '{p}' is suspect: '{p}' {changed[p]} (`verify review {p}`)")
        for k in kids.get(r.id, []):
            if k in changed:
                out.setdefault(r.id, []).append(f"link from child '{k}' is suspect: '{k}' {changed[k]} (`verify review {k}`)")
    return {k: v for k, v in sorted(out.items())}


def suspect_problems(reqs: list[Requirement], suspects: dict[str, list[str]]) -> Iterator[Problem]:
    by_id = {r.id: r for r in reqs}
    for rid, reasons in suspects.items():
        r = by_id[rid]
        for why in reasons:
            yield Problem("warning", "suspect", f"'{rid}' is suspect: {why}",
                          str(r.path), r.line("reviewed") or r.line("id"), "reviewed", rid)


def check_all(loaded: LoadResult, cases: Mapping, case_problems: Iterable[Problem] = ()) -> Checked:
    reqs = loaded.requirements
    ids = {r.id for r in reqs}
    case_problems = list(case_problems)
    problems = list(loaded.problems) + case_problems
    problems += duplicate_ids(reqs)
    unique = list({r.id: r for r in sorted(reqs, key=lambda r: str(r.path), reverse=True)}.values())
    problems += broken_parent_links(unique, ids, loaded.unreadable)
    problems += derivation_cycles(unique)
    if not any(p.code == "no-case-loader" for p in problems):
        bad_files = {Path(p.path).stem for p in case_problems if p.code == "bad-case" and p.path}
        problems += case_links(unique, cases, ids, loaded.unreadable, bad_files)
    problems += unverified(unique)
    from thsa_verify.verification.stl.hooks import horizon_problems  # STL horizons vs case durations

    problems += horizon_problems(unique, cases)
    suspects = suspect_items(unique)
    problems += suspect_problems(unique, suspects)
    problems = sorted(set(problems), key=lambda p: (p.level != "error",) + p.sort_key())
    return Checked(sorted(unique, key=lambda r: r.id), dict(cases), problems, suspects)


def check(requirements_dir: Path | None = None, cases_dir: Path | None = None, cases: Mapping | None = None) -> Checked:
    """Load requirements (and cases, unless given) and run every integrity check."""
    loaded = load_requirements(requirements_dir)
    case_problems: list[Problem] = []
    if cases is None:
        cases, case_problems = load_cases_checked(cases_dir)
    return check_all(loaded, cases, case_problems)
