"""An FMI 2.0 co-simulation FMU as the model under test, run through FMPy.

:class:`FMUModel` reads the FMU's model description, checks the model map against it (every
variable exists, causality fits, declared units agree), and runs a case as a fixed-step
co-simulation: at each communication point ``t_k = k h`` it applies the case's inputs sampled at
``t_k`` (held over the step by the FMU), reads the mapped outputs, then steps. Channels it maps are
converted to our names, units and signs; the input channels are the inputs applied; run-wide figures
come from the FMU where mapped, else are rebuilt from the channels (:mod:`.needs`). The result is a
:class:`thsa_verify.model.result.SimResult`, so metrics and reports read it as a native one.

Any failure (an FMU that does not load, a variable missing from its description, a unit mismatch, a
call returning an error status) raises :class:`FMUError`: one message (exit status 2) with the FMU's
own log attached.
"""
from __future__ import annotations

import atexit
import difflib
import hashlib
import math
import os
import shutil
import time
import zipfile
from pathlib import Path

import numpy as np

from thsa_verify.verification.errors import InputError
from thsa_verify.verification.model_under_test.mapping import DIMENSION, ModelMap, load_map
from thsa_verify.verification.model_under_test.model import ModelUnderTest, NotApplicable
from thsa_verify.verification.model_under_test.needs import (CHANNEL_UNITS, FIGURE_UNITS, INPUT_CHANNELS, available_figures,
                                                events_from_channels, figures_from_channels)

EMBEDDED_MAP = "resources/thsa-verify-map.yaml"  # the map an FMU may carry (ours do)
PLACEHOLDER_FIGURES = {"det_time": -1.0, "brake1_time": -1.0, "brake2_time": -1.0, "monitor": 0.0, "frozen": 0.0,
                       "x_freeze": math.nan, "x_detect": 0.0}
LOG_LINES = 40


class FMUError(InputError):
    """The FMU cannot be used as mapped, or its simulation failed (message carries the FMU's log)."""


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _log_text(lines: list[str]) -> str:
    if not lines:
        return "\n  FMU log: (empty)"
    shown = lines[-LOG_LINES:]
    more = f"  ... {len(lines) - len(shown)} earlier line(s)\n" if len(lines) > len(shown) else ""
    return "\n  FMU log:\n" + more + "\n".join(f"    {ln}" for ln in shown)


class FMUModel(ModelUnderTest):
    kind = "fmu"

    @classmethod
    def open(cls, model: str | Path, model_map: str | Path | None = None) -> "FMUModel":
        """``model``: an .fmu (its map from ``model_map`` or the one it carries) or a map YAML naming one."""
        path = Path(model)
        if path.suffix.lower() in (".yaml", ".yml"):
            if model_map is not None:
                raise InputError("give the FMU as --model and its map as --model-map, or the map alone as --model",
                                 field="--model-map")
            mm = load_map(path)
            return cls(mm.fmu, mm)
        if not path.is_file():
            raise InputError("FMU file not found", path=str(path), field="--model")
        if model_map is not None:
            return cls(path, load_map(model_map, fmu=path.resolve()))
        try:
            with zipfile.ZipFile(path) as z:
                text = z.read(EMBEDDED_MAP).decode("utf-8") if EMBEDDED_MAP in z.namelist() else None
        except (zipfile.BadZipFile, OSError) as exc:
            raise FMUError(f"the FMU fails to load: not an FMU archive ({exc})", path=str(path)) from None
        if text is None:
            raise InputError(f"this FMU carries no model map ({EMBEDDED_MAP}); give one with --model-map MAP.yaml "
                             "(see `verify export --help` for the format)", path=str(path), field="--model-map")
        return cls(path, load_map(Path(f"{path}!/{EMBEDDED_MAP}"), text=text, fmu=path.resolve()))

    def __init__(self, fmu: Path, mm: ModelMap):
        from fmpy import read_model_description

        self.path = Path(fmu)
        self.map = mm
        if not self.path.is_file():
            raise InputError("FMU file not found", path=str(self.path),
                             line=mm.lines.get("fmu"), field="fmu")
        try:
            md = read_model_description(str(self.path), validate=False)
        except Exception as exc:  # fmpy raises plain exceptions for a bad archive or XML
            raise FMUError(f"the FMU fails to load: {exc}", path=str(self.path)) from None
        if md.coSimulation is None:
            raise FMUError("the FMU does not support co-simulation (only model exchange)", path=str(self.path))
        if md.fmiVersion != "2.0":
            raise FMUError(f"FMI {md.fmiVersion} FMU: this suite co-simulates FMI 2.0 FMUs", path=str(self.path))
        self.md = md
        self.vars = {v.name: v for v in md.modelVariables}
        self._check_map()
        self.channels = frozenset(set(mm.channels) | set(INPUT_CHANNELS))
        self.figures = frozenset(mm.figures)
        self.sha256 = _sha256(self.path)
        self._unzipped: tuple[int, str] | None = None
        self._slave = None

    # ---------------------------------------------------------------- the map against the FMU
    def _check_map(self) -> None:
        mm = self.map
        wants = {"inputs": ("input",), "channels": ("output", "local"), "figures": ("output", "local"),
                 "parameters": ("parameter",), "effects": ("parameter",), "scenario": ("parameter",)}
        for group in wants:
            for e in getattr(mm, group).values():
                self._check_entry(e, wants[group])
        for fields in mm.faults.values():
            for e in fields.values():
                self._check_entry(e, ("parameter",))

    def _check_entry(self, e, causalities) -> None:
        if e.variable is None:
            return
        where = dict(path=str(self.map.path), line=e.line, field=f"{e.where}.variable")
        v = self.vars.get(e.variable)
        if v is None:
            close = difflib.get_close_matches(e.variable, list(self.vars), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise FMUError(f"variable '{e.variable}' is not in the model description of {self.path.name}{hint}", **where)
        if v.causality not in causalities:
            raise FMUError(f"variable '{e.variable}' has causality '{v.causality}'; {e.where} needs "
                           f"{' or '.join(causalities)}", **where)
        if v.type not in ("Real", "Integer", "Boolean", "Enumeration"):
            raise FMUError(f"variable '{e.variable}' is of type {v.type}, not a number", **where)
        declared = v.unit or (v.declaredType.unit if v.declaredType is not None else None)
        if declared is not None and declared != e.unit:
            same = declared in DIMENSION and DIMENSION.get(declared) == DIMENSION.get(e.unit)
            raise FMUError(f"unit mismatch: the FMU declares '{e.variable}' in '{declared}', the map says '{e.unit}'"
                           + (" (same dimension: write the FMU's unit in the map)" if same else ""),
                           path=str(self.map.path), line=e.line, field=f"{e.where}.unit")

    # ---------------------------------------------------------------- what it can run
    def check_case(self, cfg, scenario) -> None:
        from thsa_verify.model.params import load_config

        mm = self.map
        name = self.path.name
        kinds = [f.kind for f in scenario.faults]
        for k in sorted(set(kinds)):
            if k not in mm.faults:
                raise NotApplicable(f"the FMU {name} supports no {k} fault (map: faults: {', '.join(mm.faults) or 'none'})")
            if kinds.count(k) > 1:
                raise NotApplicable(f"the case injects {kinds.count(k)} {k} faults; the map gives the FMU one")
        for f in scenario.faults:
            for fname, value in f.as_dict().items():
                if fname == "kind":
                    continue
                e = mm.faults[f.kind].get(fname)
                default = {"friction_factor": 0.0, "friction_force_N": 0.0}.get(fname)
                if e is None and value is not None and value != default:
                    raise NotApplicable(f"the map gives the FMU no {f.kind} field {fname} (the case sets {value!r})")
                if e is not None and value is None and e.none is None:
                    raise NotApplicable(f"the case leaves the {f.kind} field {fname} unset and the map says no 'none' value for it")
        base = load_config(mm.represents)
        for key, p in cfg.params.items():
            if key not in mm.parameters and (key not in base.params or base.params[key].value != p.value):
                was = base.params[key].value if key in base.params else None
                raise NotApplicable(f"the case sets {key} = {p.value:g} {p.unit} (the FMU stands for "
                                    f"'{mm.represents}': {was}) and the map gives the FMU no parameter for it")
        for eff, on in cfg.effects.items():
            if eff not in mm.effects and bool(base.effects.get(eff)) != bool(on):
                raise NotApplicable(f"the case switches effect {eff} {'on' if on else 'off'} and the map gives the FMU no switch for it")
        mode = {"drive": scenario.drive, "brakes_engaged": scenario.brakes_engaged, "monitors": scenario.monitors,
                "gap_fraction_upper": (scenario.initial_gap_fraction or (1.0, 1.0))[0],
                "gap_fraction_lower": (scenario.initial_gap_fraction or (1.0, 1.0))[1]}
        from thsa_verify.verification.model_under_test.mapping import SCENARIO_DEFAULTS

        for fname, value in mode.items():
            if fname not in mm.scenario and value != SCENARIO_DEFAULTS[fname]:
                raise NotApplicable(f"the case runs with {fname} = {value} and the map gives the FMU no parameter for it")

    # ---------------------------------------------------------------- running it
    def _unzip_dir(self) -> str:
        from fmpy import extract

        if self._unzipped is None or self._unzipped[0] != os.getpid():
            d = extract(str(self.path))
            atexit.register(shutil.rmtree, d, True)
            self._unzipped = (os.getpid(), d)
            self._slave = None
        return self._unzipped[1]

    def _instance(self, log: list[str]):
        """One FMPy slave per process, reset between runs (instantiating once is what costs)."""
        from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, \
            fmi2CallbackFreeMemoryTYPE
        from fmpy import calloc, free

        unzip = self._unzip_dir()
        if self._slave is not None:
            self._sink[:] = []
            self._slave.reset()
            return self._slave
        self._sink = log

        def logger(_env, _inst, status, category, message):
            label = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"][status] if 0 <= status <= 5 else str(status)
            self._sink.append(f"[{label}] {(category or b'').decode('utf-8', 'replace')}: "
                              f"{(message or b'').decode('utf-8', 'replace')}")

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(logger)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:
            from fmpy.logging import addLoggerProxy
            from ctypes import byref

            addLoggerProxy(byref(cb))
        except Exception:  # the proxy only formats printf-style messages
            pass
        self._callbacks = cb
        slave = FMU2Slave(guid=self.md.guid, unzipDirectory=unzip, modelIdentifier=self.md.coSimulation.modelIdentifier,
                          instanceName="thsa_verify")
        slave.instantiate(callbacks=cb, loggingOn=True)
        self._slave = slave
        return slave

    def _drop_instance(self) -> None:
        slave, self._slave = self._slave, None
        if slave is not None:
            try:
                slave.freeInstance()
            except Exception:
                pass

    def _set(self, slave, e, value) -> None:
        v = self.vars[e.variable]
        vr = [v.valueReference]
        if v.type == "Boolean":
            slave.setBoolean(vr, [bool(value)])
        elif v.type in ("Integer", "Enumeration"):
            slave.setInteger(vr, [int(round(value))])
        else:
            slave.setReal(vr, [float(value)])

    def simulate(self, cfg, scenario, dt: float | None = None):
        """Co-simulate ``scenario`` (``dt`` is ignored: the FMU steps with its own solver)."""
        from fmpy.fmi1 import FMICallException

        from thsa_verify.model.profiles import sample
        from thsa_verify.model.result import SimResult

        mm = self.map
        self.check_case(cfg, scenario)
        h, D = mm.communication_step_s, float(scenario.duration_s)
        n = int(round(D / h))
        every = int(round(mm.output_interval_s / h))
        t_in = np.arange(n + 1) * h
        u = {"speed_cmd_mm_s": sample(scenario.command, t_in, 1.0, D), "load_force_N": sample(scenario.load, t_in, 1.0, D)}
        in_e = [mm.inputs[c] for c in INPUT_CHANNELS]
        in_vr = [self.vars[e.variable].valueReference for e in in_e]
        out_e = [e for e in mm.channels.values() if e.variable is not None]
        out_vr = [self.vars[e.variable].valueReference for e in out_e]
        fig_e = list(mm.figures.values())
        fig_vr = [self.vars[e.variable].valueReference for e in fig_e]
        log: list[str] = []
        stage, t_now = "load", 0.0
        start = time.perf_counter()
        rows = []
        try:
            slave = self._instance(log)
            log = self._sink
            stage = "set up"
            slave.setupExperiment(startTime=0.0, stopTime=D)
            for key, e in mm.parameters.items():
                self._set(slave, e, e.to_fmu(cfg.params[key].value))
            for eff, e in mm.effects.items():
                self._set(slave, e, bool(cfg.effects.get(eff, False)))
            gap = scenario.initial_gap_fraction or (1.0, 1.0)
            mode = {"drive": scenario.drive, "brakes_engaged": scenario.brakes_engaged, "monitors": scenario.monitors,
                    "gap_fraction_upper": gap[0], "gap_fraction_lower": gap[1]}
            for fname, e in mm.scenario.items():
                self._set(slave, e, mode[fname])
            for f in scenario.faults:
                for fname, value in f.as_dict().items():
                    e = mm.faults[f.kind].get(fname) if fname != "kind" else None
                    if e is not None:
                        self._set(slave, e, e.none if value is None else e.to_fmu(value))
            slave.setReal(in_vr, [e.to_fmu(u[e.ours][0]) for e in in_e])
            slave.enterInitializationMode()
            slave.exitInitializationMode()
            stage = "step"
            # The loop calls FMPy's low-level functions on arrays made once (its list wrappers cost more
            # than the kernel's step); inputs converted for the whole run up front.
            from ctypes import c_double, c_uint

            u_fmu = np.column_stack([e.to_fmu(u[e.ours]) for e in in_e])
            vr_in, val_in = (c_uint * len(in_vr))(*in_vr), (c_double * len(in_vr))()
            vr_out, val_out = (c_uint * len(out_vr))(*out_vr), (c_double * len(out_vr))()
            comp = slave.component
            for k in range(n + 1):
                t_now = k * h
                val_in[:] = u_fmu[k].tolist()
                slave.fmi2SetReal(comp, vr_in, len(in_vr), val_in)
                if k % every == 0 or k == n:
                    if out_vr:
                        slave.fmi2GetReal(comp, vr_out, len(out_vr), val_out)
                    rows.append(val_out[:])
                if k < n:
                    slave.fmi2DoStep(comp, t_now, h, 1)
            figs = slave.getReal(fig_vr) if fig_vr else []
            stage = "terminate"
            slave.terminate()
        except FMICallException as exc:
            self._drop_instance()
            when = f" at t = {t_now:.6g} s" if stage == "step" else ""
            raise FMUError(f"{exc.function} returned status {exc.status} "
                           f"({['ok', 'warning', 'discard', 'error', 'fatal', 'pending'][exc.status] if 0 <= exc.status <= 5 else '?'})"
                           f"{when} (case scenario of {D:g} s, {self.path.name}){_log_text(log)}",
                           path=str(self.path)) from None
        except Exception as exc:
            self._drop_instance()
            raise FMUError(f"the FMU fails to {stage}: {exc}{_log_text(log)}", path=str(self.path)) from None
        wall = time.perf_counter() - start
        idx = [k for k in range(n + 1) if k % every == 0 or k == n]
        t = np.array([k * h for k in idx])
        data = np.array(rows, dtype=float).reshape(len(idx), len(out_e))
        channels: dict[str, np.ndarray] = {"t": t}
        for c in INPUT_CHANNELS:
            channels[c] = u[c][idx]
        for j, e in enumerate(out_e):
            channels[e.ours] = e.to_ours(data[:, j])
        for e in mm.channels.values():
            if e.value is not None:
                channels[e.ours] = np.full(len(t), e.value)
        have = set(channels) - {"t"}
        for c in CHANNEL_UNITS:  # placeholders: metrics needing them are not applicable (run_case drops them)
            channels.setdefault(c, np.zeros(len(t)))
        given = {e.ours: float(e.to_ours(np.float64(v))) for e, v in zip(fig_e, figs)}
        if len({"x_freeze", "x_detect"} & set(given)) == 1:  # positions only compare within one frame
            given.pop("x_freeze", None), given.pop("x_detect", None)
        derived = figures_from_channels(t, channels, available_figures(have, set()) - set(given))
        summary = {name: PLACEHOLDER_FIGURES.get(name, 0.0) for name in FIGURE_UNITS}
        summary.update(derived)
        summary.update(given)
        ev = events_from_channels(t, {c: channels[c] for c in have})
        gear = cfg.si("gearbox.i") if "gearbox.i" in cfg.params else 1.0
        return SimResult(t=t, channels=channels, events=ev, summary=summary, sim_time_s=D, wall_s=wall, dt=h,
                         config_name=cfg.name, config_fingerprint=cfg.fingerprint(), gear_ratio=gear,
                         screw_lead_m=cfg.si("screw.l_s") if "screw.l_s" in cfg.params else None,
                         faults=[f.as_dict() for f in scenario.faults])

    def available(self) -> tuple[set[str], set[str]]:
        """(channels, figures) the metrics can read from this model."""
        return set(self.channels), available_figures(set(self.channels), set(self.figures))

    def identity(self) -> dict:
        md = self.md
        return {"kind": "fmu", "name": md.modelName, "file": self.path.name, "path": str(self.path),
                "sha256": self.sha256, "guid": md.guid, "fmi_version": md.fmiVersion,
                "generation_tool": md.generationTool, "generation_date": md.generationDateAndTime,
                "model_map": str(self.map.path), "model_map_sha256": hashlib.sha256(self.map.text.encode()).hexdigest(),
                "communication_step_s": self.map.communication_step_s, "represents": self.map.represents,
                "channels": sorted(self.channels), "figures": sorted(self.figures), "faults": sorted(self.map.faults)}
