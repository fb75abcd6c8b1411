"""The THSA model as an FMI 2.0 co-simulation slave (pythonfmu); `verify export --fmu` packages it.

The FMU carries this file and ``thsa_fmu.json`` (the exported configuration: every parameter of
the parameter file with its unit and source, the effect switches, the solver step; the identity of
the model code; where the exporting environment keeps its packages). The slave runs our compiled
kernel incrementally (verification/model_under_test/stepper.py): each ``do_step`` integrates the communication
step with the inputs held, and the outputs are the channels the kernel logs at that time.

Variables: inputs ``speed_cmd`` (mm/s, positive = trim up) and ``load_force`` (N, tensile positive);
outputs, one per logged channel (``trim_speed_mm_s``, ...) and ``run.<figure>`` for the kernel's
run-wide figures at its full step (SI); parameters ``<group>.<symbol>`` in the parameter file's unit,
``effects.<effect>``, ``solver.dt`` / ``solver.log_dt``, ``scenario.*`` (operating mode) and
``fault.<kind>.<field>`` (time_s < 0: not scheduled; NaN: "not given", e.g. a jam locked where
the surface is).
"""
import json
import math
import sys
from pathlib import Path

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status

SPEC_FILE = "thsa_fmu.json"


def _import_thsa_verify(spec: dict):
    """Import our package from the hosting Python; else from the exporting environment's folders."""
    try:
        import thsa_verify  # noqa: F401
    except ImportError:
        for p in spec["environment"]["sys_path"]:
            if p not in sys.path:
                sys.path.append(p)
        try:
            import thsa_verify  # noqa: F401
        except ImportError as exc:
            raise ImportError(f"the THSA FMU needs the Python package thsa-verify {spec['environment']['version']} "
                              f"(pip install thsa-verify, with numpy, numba, scipy, control, pyyaml); "
                              f"not found in this Python ({sys.executable}) nor in the exporting environment "
                              f"{spec['environment']['prefix']}: {exc}") from None
    from thsa_verify.verification.model_under_test.export import model_code_fingerprint

    have = model_code_fingerprint()
    if have != spec["model_fingerprint"]:
        raise ImportError(f"this FMU holds the THSA model of thsa-verify {spec['environment']['version']} "
                          f"(model code {spec['model_fingerprint']}); the thsa_verify found here has model code "
                          f"{have}: re-export the FMU with `verify export --fmu`")


class THSA(Fmi2Slave):

    author = "thsa-verify"
    description = "Electro-mechanical THSA (MBSE paper model), compiled fixed-step kernel stepped per communication step"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.spec = json.loads((Path(self.resources) / SPEC_FILE).read_text(encoding="utf-8"))
        _import_thsa_verify(self.spec)
        from thsa_verify.verification.model_under_test.needs import CHANNEL_UNITS, FIGURE_UNITS

        self.units: dict[str, str] = {}
        self.values: dict[str, object] = {}
        self.speed_cmd = 0.0
        self.load_force = 0.0
        self.stepper = None
        self.row: dict[str, float] = {}
        self.figs: dict[str, float] = {}
        self.dirty = True
        self.output_vrs: set[int] = set()

        def param(name, value, unit, desc, boolean=False):
            self.values[name] = value
            cls = Boolean if boolean else Real
            var = cls(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed, description=desc,
                      getter=lambda n=name: self.values[n], setter=lambda v, n=name: self.values.__setitem__(n, v))
            self.register_variable(var, nested=False)
            if not boolean:
                self.units[name] = unit

        for name, unit, desc in (("speed_cmd", "mm/s", "trim speed command, positive = trim upward"),
                                 ("load_force", "N", "load force on the nut, tensile positive")):
            self.register_variable(Real(name, causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                                        description=desc), nested=False)
            self.units[name] = unit
        for name, unit in CHANNEL_UNITS.items():
            var = Real(name, causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                       description=f"logged channel {name}", getter=lambda n=name: self.row[n])
            self.register_variable(var, nested=False)
            self.output_vrs.add(var.value_reference)
            self.units[name] = unit
        for name, unit in FIGURE_UNITS.items():
            var = Real(f"run.{name}", causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                       description=f"run-wide figure {name} so far (kernel step, SI)", getter=lambda n=name: self.figs[n])
            self.register_variable(var, nested=False)
            self.output_vrs.add(var.value_reference)
            self.units[f"run.{name}"] = unit
        for key, (value, unit, source) in sorted(self.spec["parameters"].items()):
            param(key, float(value), unit, source)
        for key, (value, unit, source) in sorted(self.spec["solver"].items()):
            param(f"solver.{key}", float(value), unit, source)
        for eff, on in sorted(self.spec["effects"].items()):
            param(f"effects.{eff}", bool(on), "-", f"effect {eff} switched on", boolean=True)
        param("scenario.drive", True, "-", "motor powered (inverter on)", boolean=True)
        param("scenario.brakes_engaged", False, "-", "both POBs engaged from t = 0", boolean=True)
        param("scenario.monitors", True, "-", "jam and load-path monitors on", boolean=True)
        param("scenario.gap_fraction_upper", 1.0, "-", "upper pawl free play / clearance at t = 0")
        param("scenario.gap_fraction_lower", 1.0, "-", "lower pawl free play / clearance at t = 0")
        for kind, fields in (("external_jam", (("position_m", "m", "stop position from the start; NaN: where the surface is"),
                                               ("stiffness_N_m", "N/m", "stop stiffness; NaN: ths.k_stop"))),
                             ("internal_jam", (("friction_factor", "-", "added to the screw-nut friction f_c"),
                                               ("friction_force_N", "N", "load-independent friction force"))),
                             ("load_path_failure", (("backlash_m", "m", "backlash inserted at the upper gimbal"),))):
            param(f"fault.{kind}.time_s", -1.0, "s", f"{kind} onset; negative: not scheduled")
            for fname, unit, desc in fields:
                default = {"position_m": math.nan, "stiffness_N_m": math.nan, "backlash_m": 0.01}.get(fname, 0.0)
                param(f"fault.{kind}.{fname}", default, unit, desc)

    # ---------------------------------------------------------------- model description
    def to_xml(self, model_options=dict()):
        """pythonfmu's description plus units (UnitDefinitions) and the initial unknowns: every output
        is calculated during initialization (FMI 2.0 section 2.2.8)."""
        from xml.etree.ElementTree import Element, SubElement

        root = super().to_xml(model_options)
        used = sorted(set(self.units.values()))
        unit_defs = Element("UnitDefinitions")
        for u in used:
            SubElement(unit_defs, "Unit", name=u)
        children = list(root)
        at = next(i for i, c in enumerate(children) if c.tag == "CoSimulation") + 1
        root.insert(at, unit_defs)
        for sv in root.find("ModelVariables"):
            real = sv.find("Real")
            if real is not None and sv.get("name") in self.units:
                real.set("unit", self.units[sv.get("name")])
            if real is not None and real.get("start") in ("nan", "inf", "-inf"):
                real.set("start", {"nan": "NaN", "inf": "INF", "-inf": "-INF"}[real.get("start")])
        structure = root.find("ModelStructure")
        outputs = structure.find("Outputs")
        if outputs is not None:
            initial = SubElement(structure, "InitialUnknowns")
            for u in outputs:
                SubElement(initial, "Unknown", index=u.get("index"))
        return root

    # ---------------------------------------------------------------- simulation
    def _start(self):
        from thsa_verify.model.params import Config, Param
        from thsa_verify.model.scenario import Fault, Scenario
        from thsa_verify.verification.model_under_test.stepper import KernelStepper

        v = self.values
        params = {k: Param(k, float(v[k]), unit, "FMU parameter") for k, (_x, unit, _s) in self.spec["parameters"].items()}
        solver = {k: Param(k, float(v[f"solver.{k}"]), unit, "FMU parameter") for k, (_x, unit, _s) in self.spec["solver"].items()}
        effects = {e: bool(v[f"effects.{e}"]) for e in self.spec["effects"]}
        cfg = Config(self.spec["config_name"], params, effects, solver, solver_method="fixed")  # KernelStepper's
        faults = []
        for kind in ("external_jam", "internal_jam", "load_path_failure"):
            t = float(v[f"fault.{kind}.time_s"])
            if t < 0:
                continue
            if kind == "external_jam":
                pos, k = float(v["fault.external_jam.position_m"]), float(v["fault.external_jam.stiffness_N_m"])
                faults.append(Fault(kind, t, position_m=None if math.isnan(pos) else pos,
                                    stiffness_N_m=None if math.isnan(k) else k))
            elif kind == "internal_jam":
                faults.append(Fault(kind, t, friction_factor=float(v["fault.internal_jam.friction_factor"]),
                                    friction_force_N=float(v["fault.internal_jam.friction_force_N"])))
            else:
                faults.append(Fault(kind, t, backlash_m=float(v["fault.load_path_failure.backlash_m"])))
        faults.sort(key=lambda f: f.time_s)
        gap = (float(v["scenario.gap_fraction_upper"]), float(v["scenario.gap_fraction_lower"]))
        scenario = Scenario(duration_s=0.0, command={}, load={}, faults=tuple(faults), drive=bool(v["scenario.drive"]),
                            brakes_engaged=bool(v["scenario.brakes_engaged"]), monitors=bool(v["scenario.monitors"]),
                            initial_gap_fraction=None if gap == (1.0, 1.0) else gap)
        self.stepper = KernelStepper(cfg, scenario, self.load_force)

    def exit_initialization_mode(self):
        self._start()
        self.dirty = True

    def set_real(self, vrs, values):
        super().set_real(vrs, values)
        self.dirty = True

    def get_real(self, vrs):
        if self.dirty and any(vr in self.output_vrs for vr in vrs):
            if self.stepper is None:
                self._start()
            self.row, self.figs = self.stepper.observe(self.speed_cmd * 1e-3, self.load_force)
            self.dirty = False
        return super().get_real(vrs)

    def do_step(self, current_time, step_size):
        from thsa_verify.verification.model_under_test.stepper import StepError

        if self.stepper is None:
            self._start()
        try:
            self.stepper.advance(step_size, self.speed_cmd * 1e-3, self.load_force)
        except StepError as exc:
            self.log(f"t = {current_time:.6g} s: {exc}", Fmi2Status.error)
            return False
        self.dirty = True
        return True
