"""Provenance of a report: what produced it, so a reviewer can reproduce it or tell two apart.

``collect()`` gathers the git commit of the source tree (and whether it had uncommitted changes),
the package version, the Python / numba / numpy versions, the fingerprints of the model
configurations the evidence used and of the parameter files they were read from, the
requirement-set fingerprint and the command line. Every report template shows it through the
``_provenance.html.j2`` partial (``{% include "_provenance.html.j2" %}`` with ``prov`` in the
context); the diagnosis report can call ``collect()`` the same way.
"""
from __future__ import annotations

import hashlib
import platform
import shlex
import subprocess
import sys
from functools import lru_cache
from pathlib import Path
from typing import Iterable, Mapping

SOURCE_ROOT = Path(__file__).resolve().parent.parent  # the repository (editable install) or site-packages


def _git(*args: str) -> str | None:
    try:
        proc = subprocess.run(["git", "-C", str(SOURCE_ROOT), *args], capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return proc.stdout.strip() if proc.returncode == 0 else None


@lru_cache(maxsize=1)
def git_state() -> dict:
    """``{"commit", "short", "dirty"}`` of the source tree; commit None when it is not a git checkout."""
    commit = _git("rev-parse", "HEAD")
    if not commit:
        return {"commit": None, "short": None, "dirty": None}
    status = _git("status", "--porcelain")
    return {"commit": commit, "short": commit[:12], "dirty": bool(status) if status is not None else None}


def _version(module: str) -> str:
    try:
        mod = __import__(module)
    except ImportError:
        return "not installed"
    return str(getattr(mod, "__version__", "unknown"))


def file_digest(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


def configurations(names: Iterable[str]) -> list[dict]:
    """Fingerprint of each named model configuration and of the parameter files it was read from."""
    from thsa_verify.model.params import ConfigError, load_config, named_config

    out = []
    for name in sorted({n for n in names if n}):
        row = {"name": name, "fingerprint": None, "files": []}
        try:
            cfg = load_config(name)
        except (ConfigError, OSError):
            out.append(row)
            continue
        row["fingerprint"] = cfg.fingerprint()
        files = []
        path = named_config(name) or (Path(name) if Path(name).is_file() else None)
        seen: set = set()
        while path is not None and path not in seen and Path(path).is_file():
            seen.add(path)
            files.append({"file": Path(path).name, "sha256": file_digest(path)})
            path = _parent_file(Path(path))
        row["files"] = files
        out.append(row)
    return out


def _parent_file(path: Path) -> Path | None:
    """The file a parameter file inherits from (its ``inherits:`` key), if any."""
    import yaml

    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except (OSError, yaml.YAMLError):
        return None
    ref = data.get("inherits") if isinstance(data, dict) else None
    if ref is None:
        return None
    from thsa_verify.model.params import named_config

    ref = str(ref)
    if ref.endswith((".yaml", ".yml")):
        cand = Path(ref) if Path(ref).is_absolute() else path.parent / ref
        return cand if cand.is_file() else None
    return named_config(ref)


def requirement_set_fingerprint(requirements: Iterable[Mapping]) -> str:
    """One digest of every item's review-relevant content (its current stamp), keyed by id."""
    from thsa_verify.verification.requirements.fingerprint import digest

    return digest({r["id"]: r.get("fingerprint") for r in requirements}, 16)


def collect(*, config_names: Iterable[str] = (), requirements: Iterable[Mapping] | None = None,
            argv: list[str] | None = None, extra: Mapping[str, str] | None = None) -> dict:
    """The provenance mapping every report shows (see module docstring)."""
    from thsa_verify import __version__

    git = git_state()
    argv = list(sys.argv if argv is None else argv)
    if argv:
        argv[0] = Path(argv[0]).name
    return {
        "git": git,
        "version": __version__,
        "python": platform.python_version(),
        "numba": _version("numba"),
        "numpy": _version("numpy"),
        "configurations": configurations(config_names),
        "requirement_set": requirement_set_fingerprint(requirements) if requirements is not None else None,
        "command": shlex.join(argv),
        "extra": dict(extra or {}),
    }
