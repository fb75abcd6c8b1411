"""The model under test: what `verify` runs a case's scenario on.

A model under test takes a case's inputs (speed command profile, load profile, fault schedule,
parameter overrides, operating mode) and returns the logged channels as a
:class:`thsa_verify.model.result.SimResult`. Two implementations: :class:`NativeModel`, our
compiled THSA kernel (:func:`thsa_verify.model.simulator.simulate`), and
:class:`thsa_verify.verification.model_under_test.fmu.FMUModel`, an FMI co-simulation FMU built elsewhere.

A model says what it can do: ``channels`` and ``figures`` it gives (metrics needing others are not
applicable, :mod:`.needs`), and :meth:`ModelUnderTest.check_case` raises :class:`NotApplicable`
for a case it cannot run as written (a fault kind it lacks, a parameter it cannot take).

The active model is process-wide, so every door to the model (``verify run`` and its worker
processes, ``simulate``, ``explore``, ``campaign`` and their Dask workers) sees the same one:
:func:`activate` sets it and exports it as ``THSA_VERIFY_MODEL`` / ``THSA_VERIFY_MODEL_MAP``.
"""
from __future__ import annotations

import os
from pathlib import Path

from thsa_verify.verification.errors import InputError

ENV_MODEL = "THSA_VERIFY_MODEL"
ENV_MODEL_MAP = "THSA_VERIFY_MODEL_MAP"


class NotApplicable(InputError):
    """The model under test cannot run this case as written; its criteria are 'not applicable'."""


class ModelUnderTest:
    """Interface of a model the suite verifies (see the module docstring)."""

    kind = "abstract"
    channels: frozenset = frozenset()
    figures: frozenset = frozenset()  # run-wide figures it computes itself (SimResult.summary keys)

    def check_case(self, cfg, scenario) -> None:
        """Raise :class:`NotApplicable` if this model cannot run ``scenario`` with configuration ``cfg``."""

    def simulate(self, cfg, scenario, dt: float | None = None):
        raise NotImplementedError

    def available(self) -> tuple[set[str], set[str]]:
        """(channels, figures) the metrics can read from this model: its own, plus figures rebuilt from channels."""
        from thsa_verify.verification.model_under_test.needs import available_figures

        return set(self.channels), available_figures(set(self.channels), set(self.figures))

    def identity(self) -> dict:
        """What the evidence was computed with (goes into results.json and the fingerprints)."""
        raise NotImplementedError

    def fingerprint(self) -> str:
        """Short hash of what makes this model's evidence differ from another's."""
        import hashlib
        import json

        ident = {k: v for k, v in self.identity().items() if k not in ("path", "model_map")}
        return hashlib.sha256(json.dumps(ident, sort_keys=True).encode()).hexdigest()[:16]

    def describe(self) -> str:
        ident = self.identity()
        return ident.get("file") or ident.get("name", self.kind)


def drop_not_applicable(model: ModelUnderTest, metrics: dict) -> dict[str, str]:
    """Remove from ``metrics`` those the model cannot give (their needs, :mod:`.needs`, are not met);
    return ``{metric: reason}``. Their values were computed from placeholders and mean nothing."""
    from thsa_verify.verification.model_under_test.needs import missing_needs

    channels, figures = model.available()
    out = {}
    for name in sorted(metrics):
        missing = missing_needs(name, channels, figures)
        if missing:
            out[name] = f"{model.describe()} gives no {', '.join(missing)}"
            del metrics[name]
    return out


class NativeModel(ModelUnderTest):
    """Our compiled THSA model: every channel, every figure, every fault."""

    kind = "native"

    def __init__(self):
        from thsa_verify.verification.model_under_test.needs import CHANNEL_UNITS, FIGURE_UNITS

        self.channels = frozenset(CHANNEL_UNITS)
        self.figures = frozenset(FIGURE_UNITS)

    def simulate(self, cfg, scenario, dt: float | None = None):
        from thsa_verify.model.simulator import simulate

        return simulate(cfg, scenario, dt=dt)

    def identity(self) -> dict:
        from thsa_verify import __version__

        return {"kind": "native", "name": "thsa-verify compiled THSA kernel", "version": __version__}


_ACTIVE: dict = {}


def activate(model: str | Path | None, model_map: str | Path | None = None) -> ModelUnderTest:
    """Make ``model`` (an FMU, or a model map YAML naming one; None: the native model) the model under
    test of this process and of the processes it starts. Bad files raise InputError before any case runs."""
    _ACTIVE.clear()
    if model is None:
        if model_map is not None:
            raise InputError("needs --model FILE.fmu (or give the map itself as --model MAP.yaml)", field="--model-map")
        os.environ.pop(ENV_MODEL, None)
        os.environ.pop(ENV_MODEL_MAP, None)
        return current()
    os.environ[ENV_MODEL] = str(Path(model).resolve())
    if model_map is not None:
        os.environ[ENV_MODEL_MAP] = str(Path(model_map).resolve())
    else:
        os.environ.pop(ENV_MODEL_MAP, None)
    return current()


def current() -> ModelUnderTest:
    """The active model under test (native unless ``THSA_VERIFY_MODEL`` names an FMU or a map)."""
    key = (os.environ.get(ENV_MODEL), os.environ.get(ENV_MODEL_MAP))
    if key not in _ACTIVE:
        if key[0] is None:
            _ACTIVE[key] = NativeModel()
        else:
            from thsa_verify.verification.model_under_test.fmu import FMUModel

            _ACTIVE[key] = FMUModel.open(key[0], key[1])
    return _ACTIVE[key]
