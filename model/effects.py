"""The switchable physical effects of the model, each declared once.

An effect is a fidelity option of the brief (``--with EFFECT[:name=value,...]``, the ``effects``
switches of a parameter file). Its entry here is the only place that states:

- its parameters: the ``--with`` name (unit in the name), the parameter key it sets, the unit of
  the name, the physical bounds, the value that switches the effect off, and optionally a default
  (value and source) used when a parameter file does not give the key;
- the component implementing it and the paper's equation or section;
- how diagnosis looks for it: the profile grid of each parameter and the residual windows where
  its signature shows (``diagnose=None``: it cannot show in the diagnosis records);
- its one-line documentation (README, ``--help``, report legends).

Parameter handling (model/params.py), ``--with``, the diagnosis candidates
(verification/diagnosis/candidates.py), the README table and the ``--help`` text read this
registry. Adding an effect: its component function, one entry here, its call site in the kernel,
and a test.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class EffectParameter:
    name: str                     # --with name, unit in the name (clearance_deg)
    key: str                      # parameter key (group.symbol) it sets
    unit: str                     # unit of the name (model/units.py)
    bounds: tuple[float, float]   # physical range, in ``unit``
    off: float | str | None       # value (in ``unit``) with the effect switched off; a parameter key: that
    #                               parameter's value; None: irrelevant once the effect's other parameters are off
    grid: tuple[float, ...] = ()  # diagnosis profile grid, in ``unit`` (smallest values at the noise level)
    default: tuple[float, str] | None = None  # (value in ``unit``, source) when a parameter file lacks ``key``


@dataclass(frozen=True)
class Effect:
    id: str
    doc: str                      # one line: what it does to the actuator (README, --help, report legends)
    paper: str                    # equation / section of the paper
    component: str                # module.function implementing it
    parameters: tuple[EffectParameter, ...]
    diagnose: tuple[str, ...] | None  # residual window classes where diagnosis expects its signature

    def parameter(self, name: str) -> EffectParameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise KeyError(name)

    def usage(self) -> str:
        """``id:name1,name2`` as the README and ``--help`` show it."""
        return f"{self.id}:{','.join(p.name for p in self.parameters)}"


REGISTRY: tuple[Effect, ...] = (
    Effect(
        "noback_rotary_backlash",
        "circumferential clearance of the no-back ratchet pawls (eq. 8-9): delayed engagement after reversals",
        "section 3.3.2, eq. (8)-(9)", "model.components.noback.pawl_upper / pawl_lower",
        (EffectParameter("clearance_deg", "noback.clearance", "deg", (0.0, 20.0), 0.0,
                         (0.05, 0.1, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.5, 8.0, 10.0, 13.0, 16.0, 20.0)),),
        ("speed_reversal", "load_reversal"),
    ),
    Effect(
        "load_path_backlash",
        "load-path backlash b_pb (eq. 7): nonlinear compliance where the load crosses zero",
        "section 3.2, eq. (7)", "model.components.load_path.load_path_forces",
        (EffectParameter("b_pb_mm", "load_path.b_pb", "mm", (0.0, 2.0), 0.0,
                         (0.005, 0.01, 0.02, 0.05, 0.1, 0.15, 0.25, 0.35, 0.5, 0.65, 0.8, 1.0, 1.3, 1.6, 2.0)),),
        ("load_reversal",),
    ),
    Effect(
        "noback_stribeck",
        "Stribeck rise of the no-back disk friction at low sliding speed (eq. 10)",
        "section 3.3.2, eq. (10)", "model.components.friction.stribeck",
        (EffectParameter("mu_s_m", "noback.mu_s", "m", (1e-4, 2e-2), "noback.mu_c",   # off: static = kinetic (Coulomb)
                         (2.5e-3, 4.0e-3, 5.0e-3, 6.5e-3, 8.5e-3, 1.1e-2, 1.5e-2, 2.0e-2)),
         EffectParameter("omega_st_rpm", "noback.omega_st", "r/min", (0.5, 200.0), None, (3.0, 10.0, 30.0, 100.0))),
        ("low_speed", "speed_reversal"),
    ),
    Effect(
        "gear_backlash",
        "gear mesh backlash: motor turns without moving the screw while the torque reverses",
        "section 3 (gearbox; Table 2 gives none)", "model.components.gearbox.mesh_and_limiter",
        (EffectParameter("backlash_deg", "gearbox.backlash", "deg", (0.0, 5.0), 0.0,
                         (0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.45, 0.6, 0.8, 1.0, 1.3, 1.7, 2.2, 3.0, 4.0, 5.0)),),
        ("speed_reversal", "load_reversal"),
    ),
    Effect(
        "screw_nut_friction",
        "ball screw-nut Coulomb friction proportional to the axial load (eq. 5)",
        "section 3.1, eq. (4)-(5)", "model.drivetrain.screw_nut",
        (EffectParameter("f_c", "screw.f_c", "-", (0.0, 0.05), 0.0,
                         (0.0001, 0.0002, 0.0005, 0.001, 0.002, 0.003, 0.0045, 0.006, 0.008, 0.01, 0.013, 0.017,
                          0.022, 0.03, 0.04, 0.05)),),
        # Where a Coulomb friction proportional to the axial load acts: wherever the nut slides under load,
        # whatever the speed. In either power-flow phase (aiding / opposing), where it flips with the sliding
        # direction (speed reversals; the gear efficiency's power-flow switch flips there too), and in slow
        # motion (low_speed: outside the reversals, with no load condition of its own; on the excitation
        # records it is under load, mean |F| 19.5 kN), where the motor's viscous and inertial torques vanish.
        # Found on bench seed 1000 record 24 (f_c 0.0169 hidden: 44 % of the fit's gain in low_speed windows,
        # so it was suspect and nothing was named); the bench is scored on other seeds. On a loaded excitation
        # these windows cover nearly the whole record: the signature cannot localise this candidate there
        # (decision.LOCALISABLE_MAX_SHARE; the report says "not localised"), its naming rests on the
        # statistical tests. A record with long low-load phases would localise it.
        ("aiding_high_load", "opposing_high_load", "speed_reversal", "low_speed"),
    ),
    Effect(
        "motor_viscous_friction",
        "motor viscous friction: current proportional to motor speed",
        "section 2, Table 2 (f_v)", "model.drivetrain.motor_shaft",
        (EffectParameter("f_v_Nms_rad", "motor.f_v", "N*m*s/rad", (0.0, 3e-3), 0.0,
                         (5e-6, 1e-5, 2e-5, 5e-5, 1e-4, 1.5e-4, 2.2e-4, 3e-4, 4e-4, 5.5e-4, 7.5e-4, 1e-3, 1.4e-3,
                          2e-3, 3e-3)),),
        ("steady", "aiding_high_load", "opposing_high_load"),
    ),
    Effect(
        "torque_limiter_breakout",
        "torque-limiter breakout hysteresis: a stuck limiter lets through breakout_ratio x T_tl before it slips at T_tl",
        "section 2 (gearbox) and 5.3 (breakaway friction torque of the torque limiter)",
        "model.components.gearbox.mesh_and_limiter",
        (EffectParameter("breakout_ratio", "gearbox.breakout_ratio", "-", (1.0, 2.0), 1.0,
                         default=(1.25, "assumed: breakaway / sliding torque of the limiter's friction disks; the "
                                        "paper gives none, Table 2's no-back disks have mu_s / mu_c = 1.56, dry "
                                        "sintered disks 1.1-1.4")),),
        None,   # only a jam reaches the limiter: nominal diagnosis records cannot show it
    ),
)

BY_ID: dict[str, Effect] = {e.id: e for e in REGISTRY}


def effect(effect_id: str) -> Effect:
    return BY_ID[effect_id]


def effect_parameters_by_key() -> dict[str, tuple[Effect, EffectParameter]]:
    """Parameter key -> (effect, parameter) for every key an effect sets."""
    return {p.key: (e, p) for e in REGISTRY for p in e.parameters}


def table_markdown() -> str:
    """The README's effect table (tools/effects_table.py writes it; a test keeps it in step)."""
    rows = ["| effect (`--with`) | parameter -> key | range | off | what it models | paper |",
            "|---|---|---|---|---|---|"]
    for e in REGISTRY:
        cells = [[], [], []]
        for p in e.parameters:
            cells[0].append(f"`{p.name}` -> `{p.key}`")
            cells[1].append(f"{p.bounds[0]:g} .. {p.bounds[1]:g}")
            cells[2].append("-" if p.off is None else (f"= `{p.off}`" if isinstance(p.off, str) else f"{p.off:g}"))
        rows.append(f"| `{e.id}` | " + " | ".join("<br>".join(c) for c in cells) + f" | {e.doc} | {e.paper} |")
    return "\n".join(rows)


def help_text() -> str:
    """The ``--with`` effects as ``verify ... --help`` lists them."""
    width = max(len(e.usage()) for e in REGISTRY)
    return "effects (--with EFFECT[:name=value,...]):\n" + "\n".join(
        f"  {e.usage():<{width}}  {e.doc}" for e in REGISTRY)
