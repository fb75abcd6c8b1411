"""The verification project: where a user's requirements, cases, configurations and outputs live.

A project is a directory holding ``thsa-verify.toml`` (or a ``pyproject.toml`` with a
``[tool.thsa-verify]`` table). ``verify`` finds it from the working directory upward, as git finds
its repository, or takes it from ``--project DIR`` (exported to subprocesses and Dask workers as
``THSA_VERIFY_PROJECT``). Every path in the file is relative to the file's directory::

    [project]
    name = "my THSA"
    requirements = "requirements"      # requirement items, one YAML file each
    cases = "cases"                    # test cases; counterexamples go to <cases>/found
    campaigns = "campaigns"            # campaign specs
    configurations = "configurations"  # parameter files, searched before the shipped ones
    reports = "build/reports"          # default output of `verify run`

Outside any project the shipped THSA example is read (its requirements, cases and campaigns) and
every output (reports, counterexamples, Hypothesis database) goes below the working directory,
never into the installed package.
"""
from __future__ import annotations

import os
import shutil
import sys
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from thsa_verify.verification.errors import InputError

CONFIG_FILE = "thsa-verify.toml"
ENV_PROJECT = "THSA_VERIFY_PROJECT"
ENV_CONFIG_DIRS = "THSA_VERIFY_CONFIG_DIRS"  # read by thsa_verify.model.params (the model knows no project)
KEYS = ("name", "requirements", "cases", "campaigns", "configurations", "reports")
DEFAULTS = {"requirements": "requirements", "cases": "cases", "campaigns": "campaigns",
            "configurations": "configurations", "reports": "build/reports"}


@dataclass(frozen=True)
class Project:
    root: Path
    config_file: Path | None  # None: no project found, the shipped example is read
    name: str
    requirements: Path
    cases: Path
    campaigns: Path
    configurations: Path | None
    reports: Path

    @property
    def found(self) -> Path:
        """Counterexamples found by exploration (replayable case files)."""
        return self.cases / "found" if self.config_file is not None else self.root / "found"

    @property
    def hypothesis_db(self) -> Path:
        return self.root / ".hypothesis" / "examples"

    def describe(self) -> str:
        return str(self.config_file) if self.config_file else f"none found (shipped example, outputs below {self.root})"


# ---------------------------------------------------------------- the shipped example
def example_files() -> dict[str, Path]:
    """Folders of the shipped THSA example project, wherever the package is installed."""
    return {
        "requirements": Path(str(resources.files("thsa_verify.example.requirements"))),
        "cases": Path(str(resources.files("thsa_verify.verification") / "cases")),
        "campaigns": Path(str(resources.files("thsa_verify.verification") / "campaigns")),
        "configurations": Path(str(resources.files("thsa_verify.model") / "parameters")),
    }


# ---------------------------------------------------------------- discovery
def _table(path: Path) -> dict | None:
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"invalid TOML: {exc}", path=path) from None
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", path=path) from None
    if path.name == "pyproject.toml":
        return data.get("tool", {}).get("thsa-verify")
    table = data.get("project", data)
    if not isinstance(table, dict):
        raise InputError("[project] must be a table", path=path, field="project")
    return table


def _config_in(directory: Path) -> tuple[Path, dict] | None:
    f = directory / CONFIG_FILE
    if f.is_file():
        return f, _table(f) or {}
    f = directory / "pyproject.toml"
    if f.is_file():
        t = _table(f)
        if t is not None:
            return f, t
    return None


def load(directory: Path) -> Project:
    """The project whose configuration file is in ``directory``."""
    directory = directory.resolve()
    found = _config_in(directory)
    if found is None:
        raise InputError(f"no {CONFIG_FILE} (or [tool.thsa-verify] in pyproject.toml) here; `verify init {directory}` creates one",
                         path=directory)
    path, table = found
    for key in table:
        if key not in KEYS:
            from thsa_verify.verification.requirements.items import suggest

            raise InputError(f"unknown key '{key}'{suggest(key, KEYS)}", path=path, field=key)
    for key, value in table.items():
        if not isinstance(value, str):
            raise InputError("expected a string (a path relative to this file)", path=path, field=key)
    p = {k: directory / table.get(k, DEFAULTS[k]) for k in DEFAULTS}
    conf = p["configurations"] if p["configurations"].is_dir() else None
    return Project(root=directory, config_file=path, name=str(table.get("name", directory.name)),
                   requirements=p["requirements"], cases=p["cases"], campaigns=p["campaigns"],
                   configurations=conf, reports=p["reports"])


def discover(start: Path) -> Project:
    """The nearest project at or above ``start``; the shipped example (outputs below ``start``) if none."""
    start = start.resolve()
    for d in (start, *start.parents):
        if _config_in(d) is not None:
            return load(d)
    ex = example_files()
    return Project(root=start, config_file=None, name="THSA example (shipped)", requirements=ex["requirements"],
                   cases=ex["cases"], campaigns=ex["campaigns"], configurations=None, reports=start / "build" / "reports")


@lru_cache(maxsize=None)
def _current(env: str | None, cwd: str) -> Project:
    project = load(Path(env)) if env else discover(Path(cwd))
    if project.configurations is not None:
        os.environ[ENV_CONFIG_DIRS] = str(project.configurations)
    return project


def current() -> Project:
    """The active project: ``--project`` / ``THSA_VERIFY_PROJECT``, else found from the working directory."""
    return _current(os.environ.get(ENV_PROJECT) or None, os.getcwd())


def activate(directory: Path) -> Project:
    """Make ``directory`` the active project for this process and its children (``--project``)."""
    project = load(Path(directory))
    os.environ[ENV_PROJECT] = str(project.root)
    return current()


# ---------------------------------------------------------------- verify init
STARTER_TOML = """\
# A thsa-verify project: `verify check`, `verify run`, `verify explore` ... find it from here or below.
[project]
name = "{name}"
requirements = "requirements"      # requirement items, one YAML file each
cases = "cases"                    # test cases; exploration writes counterexamples to cases/found
campaigns = "campaigns"            # tolerance / Monte Carlo campaign specs
configurations = "configurations"  # parameter files (full.yaml, baseline.yaml, yours), before the shipped ones
reports = "build/reports"          # where `verify run` writes the matrix and the coverage report
"""


def init(directory: Path) -> Project:
    """Create a starter project in ``directory`` from the shipped THSA example."""
    directory = Path(directory)
    if (directory / CONFIG_FILE).exists():
        raise InputError("already a project (thsa-verify.toml exists)", path=directory / CONFIG_FILE)
    clash = [n for n in ("requirements", "cases", "campaigns", "configurations") if (directory / n).exists()]
    if clash:
        raise InputError(f"would overwrite {', '.join(clash)}/; choose an empty or new directory", path=directory)
    directory.mkdir(parents=True, exist_ok=True)
    ignore = shutil.ignore_patterns("__init__.py", "__pycache__", "*.pyc")
    for name, src in example_files().items():
        shutil.copytree(src, directory / name, ignore=ignore)
    (directory / CONFIG_FILE).write_text(STARTER_TOML.format(name=directory.resolve().name))
    (directory / ".gitignore").write_text("build/\n.hypothesis/\n")
    return load(directory)
