"""`verify export --fmu FILE`: our THSA model as an FMI 2.0 co-simulation FMU (pythonfmu).

The FMU holds the slave (verification/model_under_test/thsa_slave.py), the configuration it was exported with
(``thsa_fmu.json``: every parameter of the parameter file with unit and source, effect switches,
solver step), the model map that lets `verify run --model` drive it (``thsa-verify-map.yaml``, also
written beside the FMU) and a ``requirements.txt`` for ``pythonfmu deploy``. It runs in a Python
that has thsa-verify installed (the pythonfmu wrapper uses the hosting interpreter when there is
one, e.g. FMPy's); if the hosting Python lacks it, the slave falls back on the exporting
environment's package folders, recorded at export.
"""
from __future__ import annotations

import hashlib
import json
import shutil
import site
import sys
import tempfile
from pathlib import Path

import yaml

from thsa_verify.verification.errors import InputError

SLAVE = Path(__file__).with_name("thsa_slave.py")
MAP_NAME = "thsa-verify-map.yaml"
SPEC_NAME = "thsa_fmu.json"
RUNTIME = ("numpy", "numba", "scipy", "control", "pyyaml")
DEFAULT_STEP_S = 1.0e-3


def model_code_fingerprint() -> str:
    """Hash of the code the FMU runs: the model package and the slave's engine."""
    import thsa_verify.model as model_pkg

    here = Path(__file__).parent
    files = sorted(Path(model_pkg.__file__).parent.rglob("*.py"))
    files += [here / n for n in ("stepper.py", "needs.py", "thsa_slave.py")]
    h = hashlib.sha256()
    for f in files:
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def spec_for(cfg) -> dict:
    from thsa_verify import __version__

    paths = [p for p in sys.path if p and Path(p).is_dir()]
    stepped = cfg.with_solver("fixed")   # the FMU steps the fixed kernel (stepper.KernelStepper), whatever the default
    return {
        "config_name": cfg.name,
        "config_fingerprint": stepped.fingerprint(),
        "parameters": {k: [p.value, p.unit, p.source] for k, p in sorted(cfg.params.items())},
        "solver": {k: [p.value, p.unit, p.source] for k, p in sorted(cfg.solver.items())},
        "effects": dict(sorted(cfg.effects.items())),
        "model_fingerprint": model_code_fingerprint(),
        "environment": {"version": __version__, "prefix": sys.prefix, "executable": sys.executable,
                        "sys_path": paths + [p for p in site.getsitepackages() if p not in paths]},
    }


def default_map(cfg, step_s: float = DEFAULT_STEP_S, fmu_name: str | None = None) -> str:
    """The model map of an exported FMU: every channel, figure, parameter, effect, mode and fault."""
    from thsa_verify.verification.model_under_test.needs import CHANNEL_UNITS, FIGURE_UNITS

    m: dict = {}
    if fmu_name:
        m["fmu"] = fmu_name
    m["description"] = (f"thsa-verify THSA model, configuration '{cfg.name}', exported by `verify export --fmu`; "
                        "variable names, units and signs are ours")
    m["communication_step_s"] = step_s
    m["output_interval_s"] = cfg.solver["log_dt"].si if "log_dt" in cfg.solver else step_s
    m["represents"] = cfg.name
    m["inputs"] = {"speed_cmd_mm_s": {"variable": "speed_cmd", "unit": "mm/s"},
                   "load_force_N": {"variable": "load_force", "unit": "N"}}
    m["channels"] = {c: {"variable": c, "unit": u} for c, u in CHANNEL_UNITS.items()}
    m["figures"] = {f: {"variable": f"run.{f}", "unit": u} for f, u in FIGURE_UNITS.items()}
    m["parameters"] = {k: {"variable": k, "unit": p.unit} for k, p in sorted(cfg.params.items())}
    m["effects"] = {e: {"variable": f"effects.{e}"} for e in sorted(cfg.effects)}
    m["scenario"] = {f: {"variable": f"scenario.{f}"} for f in
                     ("drive", "brakes_engaged", "monitors", "gap_fraction_upper", "gap_fraction_lower")}
    nan = float("nan")
    m["faults"] = {
        "external_jam": {"time_s": {"variable": "fault.external_jam.time_s", "unit": "s"},
                         "position_m": {"variable": "fault.external_jam.position_m", "unit": "m", "none": nan},
                         "stiffness_N_m": {"variable": "fault.external_jam.stiffness_N_m", "unit": "N/m", "none": nan}},
        "internal_jam": {"time_s": {"variable": "fault.internal_jam.time_s", "unit": "s"},
                         "friction_factor": {"variable": "fault.internal_jam.friction_factor", "unit": "-"},
                         "friction_force_N": {"variable": "fault.internal_jam.friction_force_N", "unit": "N"}},
        "load_path_failure": {"time_s": {"variable": "fault.load_path_failure.time_s", "unit": "s"},
                              "backlash_m": {"variable": "fault.load_path_failure.backlash_m", "unit": "m"}},
    }
    head = ("# Model map (thsa_verify/verification/model_under_test/mapping.py): how `verify run --model` drives this FMU.\n"
            "# Communication step: inputs are held over it; the kernel inside steps at solver.dt.\n")
    return head + yaml.safe_dump(m, sort_keys=False, width=120)


def export_fmu(out: str | Path, config: str = "full", step_s: float = DEFAULT_STEP_S) -> dict:
    """Build ``out`` (.fmu) from configuration ``config``; write its map beside it. Returns what was written."""
    from pythonfmu.builder import FmuBuilder

    from thsa_verify.model.params import ConfigError, resolve

    out = Path(out)
    if out.suffix.lower() != ".fmu":
        raise InputError("the FMU file name must end in .fmu", path=str(out), field="--fmu")
    if not out.resolve().parent.is_dir():
        raise InputError("output folder does not exist", path=str(out.resolve().parent), field="--fmu")
    try:
        cfg = resolve(config)
    except ConfigError as exc:
        raise InputError(str(exc), field="--config") from None
    from thsa_verify import __version__

    with tempfile.TemporaryDirectory(prefix="thsa_fmu_") as tmp:
        tmp = Path(tmp)
        script = tmp / SLAVE.name  # built from a copy: pythonfmu puts the script's folder on sys.path
        shutil.copy2(SLAVE, script)
        (tmp / SPEC_NAME).write_text(json.dumps(spec_for(cfg), indent=1, sort_keys=True), encoding="utf-8")
        (tmp / MAP_NAME).write_text(default_map(cfg, step_s), encoding="utf-8")
        (tmp / "requirements.txt").write_text(f"thsa-verify=={__version__}\n" + "".join(f"{r}\n" for r in RUNTIME))
        try:
            FmuBuilder.build_FMU(script, dest=out, project_files=[tmp / SPEC_NAME, tmp / MAP_NAME, tmp / "requirements.txt"],
                                 needsExecutionTool="true", canHandleVariableCommunicationStepSize="true")
        finally:
            while str(tmp) in sys.path:
                sys.path.remove(str(tmp))
            sys.modules.pop(script.stem, None)
    map_path = out.with_suffix(".map.yaml")
    map_path.write_text(default_map(cfg, step_s, out.name), encoding="utf-8")
    return {"fmu": out, "map": map_path, "config": cfg.name, "parameters": len(cfg.params)}
