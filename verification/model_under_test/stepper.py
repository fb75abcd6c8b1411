"""Our compiled kernel advanced one communication step at a time (the exported FMU's engine).

:class:`KernelStepper` sets a run up exactly as :func:`thsa_verify.model.simulator.simulate` does
(parameter record, speed-loop design, static initial equilibrium under the initial load, fault
table) and then advances it with :func:`thsa_verify.model.drivetrain.run_chunk`, which leaves the
kernel's whole state in records between calls: stepping a scenario in pieces with the inputs
``simulate`` would sample gives its result bit for bit. Inputs are held over a step (the
co-simulation master's zero-order hold) and sampled at every EMCU tick inside it.
"""
from __future__ import annotations

import numpy as np

from thsa_verify.model import drivetrain, layout as L
from thsa_verify.model.simulator import FAIL_STATES, build_parameters, fault_array, initial_state

CAN_STEP = hasattr(drivetrain, "run_chunk")  # the kernel's resumable entry point


class StepError(RuntimeError):
    """A step the kernel cannot take (diverged, or a step that is not a whole number of EMCU ticks)."""


def _copy(record, dtype):
    return np.array([record], dtype=dtype)[0]


class KernelStepper:
    def __init__(self, cfg, scenario, F0: float):
        if not CAN_STEP:
            raise StepError("this build of the kernel cannot be stepped: model/drivetrain.py has no run_chunk")
        p, design = build_parameters(cfg, None, scenario.drive, scenario.brakes_engaged, scenario.monitors)
        self.p, self.design, self.cfg = p, design, cfg
        self.dt = float(p["run"]["dt"])
        self.ctrl_every = int(p["derived"]["ctrl_every"])
        self.log_every = int(p["run"]["log_every"])
        x0 = initial_state(p, float(F0), scenario.initial_gap_fraction, scenario.initial_mesh)
        self.faults = fault_array(scenario, x0)
        self.state = _copy(x0, L.STATE_DTYPE)
        self.ctl = np.zeros(1, L.CONTROLLER_DTYPE)[0]
        self.fx = np.zeros(1, L.FAULT_EFFECTS_DTYPE)[0]
        self.memo = np.zeros(1, L.MEMO_DTYPE)[0]
        self.active = np.zeros(self.faults.shape[0], dtype=np.bool_)
        self.events = np.zeros((L.MAX_EVENTS, 3))
        self.summary = np.zeros(1, L.SUMMARY_DTYPE)[0]
        self.step = 0
        self.started = False

    def steps_of(self, h: float) -> int:
        n = int(round(h / self.dt))
        if n < 0 or abs(n * self.dt - h) > 1e-9 * max(1.0, h) or n % self.ctrl_every:
            raise StepError(f"communication step {h:g} s is not a whole number of EMCU periods "
                            f"({self.ctrl_every * self.dt:g} s)")
        return n

    def advance(self, h: float, v_cmd: float, F_L: float) -> None:
        """Integrate one step ``h`` (s) with the trim speed command ``v_cmd`` (m/s) and load ``F_L`` (N) held."""
        n = self.steps_of(h)
        if n == 0:
            return
        ticks = n // self.ctrl_every + 1
        cmd = np.full(ticks, float(v_cmd))
        load = np.full(ticks, float(F_L))
        log = np.zeros(n // self.log_every + 2, L.CHANNEL_DTYPE)
        status = drivetrain.run_chunk(self.p, self.state, self.ctl, self.fx, self.active, self.memo, self.started,
                                      cmd, load, self.faults, self.step, n, False, log, self.events, self.summary)
        self.started = True
        self.step += n
        if status != 0:
            what = FAIL_STATES.get(int(self.summary["fail_code"]), "state")
            raise StepError(f"{what} left its physical range at t = {self.summary['fail_time']:.4f} s "
                            f"(configuration '{self.cfg.name}'; NaN or runaway)")

    def observe(self, v_cmd: float, F_L: float) -> tuple[dict[str, float], dict[str, float]]:
        """The logged channels and the run-wide figures at the current time with these inputs, as the
        whole-run kernel logs them at this step (nothing is integrated, nothing is kept)."""
        state, ctl = _copy(self.state, L.STATE_DTYPE), _copy(self.ctl, L.CONTROLLER_DTYPE)
        fx, memo = _copy(self.fx, L.FAULT_EFFECTS_DTYPE), _copy(self.memo, L.MEMO_DTYPE)
        summary = _copy(self.summary, L.SUMMARY_DTYPE)
        log = np.zeros(1, L.CHANNEL_DTYPE)
        drivetrain.run_chunk(self.p, state, ctl, fx, self.active.copy(), memo, self.started,
                             np.array([float(v_cmd)]), np.array([float(F_L)]), self.faults, self.step, 0, True,
                             log, self.events, summary)
        row = dict(zip(L.CHANNELS, log[0].tolist()))  # all float64 fields, in declaration order
        figs = dict(zip(L.SUMMARY, summary.tolist()))
        return row, figs
