"""A YAML file read once: its data, and the line of every key and item in it.

``load_yaml(path)`` returns a :class:`Document`; ``doc.line(("faults", 0, "time_s"))`` is the line
of that field (or of its nearest enclosing one), which is how a schema error's ``loc`` becomes
file:line:field. Numbers follow YAML 1.2 (thsa_verify/schema/numbers.py); a key given twice in one
mapping is a problem, not a silent overwrite.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from thsa_verify.schema.errors import FileErrors, Problem
from thsa_verify.schema.numbers import FLOAT_FIRST_CHARS, FLOAT_PATTERN

FLOAT_TAG = "tag:yaml.org,2002:float"


class Loader(yaml.SafeLoader):
    """SafeLoader with YAML 1.2 floats (``1e6``, ``1.0e6`` are numbers)."""


Loader.yaml_implicit_resolvers = {
    ch: [(tag, rx) for tag, rx in resolvers if tag != FLOAT_TAG]
    for ch, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
for _ch in FLOAT_FIRST_CHARS:
    Loader.yaml_implicit_resolvers.setdefault(_ch, []).insert(0, (FLOAT_TAG, FLOAT_PATTERN))


@dataclass
class Document:
    path: Path | None
    data: Any
    lines: dict[tuple, int] = field(default_factory=dict)   # loc -> 1-based line
    duplicates: list[Problem] = field(default_factory=list)
    text: dict[tuple, str] = field(default_factory=dict)    # loc -> source text of each plain scalar

    def line(self, loc=()) -> int | None:
        """Line of ``loc`` (a tuple of keys and indexes), or of the nearest enclosing entry."""
        loc = tuple(loc)
        while loc:
            key = tuple(str(x) if not isinstance(x, int) else x for x in loc)
            if key in self.lines:
                return self.lines[key]
            loc = loc[:-1]
        return self.lines.get(())

    def top_lines(self) -> dict[str, int]:
        """Line of each top-level key (the form the older loaders kept)."""
        return {k[0]: v for k, v in self.lines.items() if len(k) == 1 and isinstance(k[0], str)}


def _walk(node, loc: tuple, lines: dict, dups: list, path, text: dict) -> None:
    if isinstance(node, yaml.ScalarNode) and not node.style:
        text[loc] = node.value
    if isinstance(node, yaml.MappingNode):
        seen = set()
        for key_node, value_node in node.value:
            key = str(key_node.value)
            child = loc + (key,)
            if key in seen:
                dups.append(Problem(path, key_node.start_mark.line + 1, ".".join(map(str, child)),
                                    "given twice in the same mapping (the later one would silently win)"))
            seen.add(key)
            _walk(value_node, child, lines, dups, path, text)
            lines[child] = key_node.start_mark.line + 1
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _walk(item, loc + (i,), lines, dups, path, text)
            lines[loc + (i,)] = item.start_mark.line + 1


def loads_yaml(text: str, path: Path | str | None = None) -> Document:
    """Parse YAML text; invalid YAML raises :class:`FileErrors` with the line of the problem."""
    p = Path(path) if path is not None else None
    try:
        loader = Loader(text)
        try:
            node = loader.get_single_node()
            data = loader.construct_document(node) if node is not None else None
        finally:
            loader.dispose()
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise FileErrors([Problem(p, mark.line + 1 if mark is not None else None, None,
                                  f"invalid YAML: {getattr(exc, 'problem', None) or exc}")]) from None
    lines: dict[tuple, int] = {}
    dups: list[Problem] = []
    text: dict[tuple, str] = {}
    if node is not None:
        lines[()] = node.start_mark.line + 1
        _walk(node, (), lines, dups, p, text)
    return Document(p, data, lines, dups, text)


def load_yaml(path: Path | str) -> Document:
    """Read and parse one YAML file (an unreadable file is a :class:`FileErrors` too)."""
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise FileErrors([Problem(p, None, None, f"cannot read: {exc.strerror}")]) from None
    return loads_yaml(text, p)
