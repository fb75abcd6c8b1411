"""The kernel's data layout is declared once (model/layout.py) and the kernel uses exactly that.

Names survive from the parameter file to the kernel (``noback.k_stick`` is ``p.noback.k_stick``) and
from the kernel to the result (``row.motor_current_A`` is ``result["motor_current_A"]``); no field is
declared that the kernel does not read or write, and no quantity is read that is not declared.
"""
import inspect
import re

import numpy as np

from thsa_verify.model import drivetrain, layout as L
from thsa_verify.model.params import load_config
from thsa_verify.model.scenario import Scenario
from thsa_verify.model.simulator import build_parameters, derived_values, simulate

KERNEL_SOURCE = inspect.getsource(drivetrain)


def test_every_declared_parameter_is_a_key_of_both_shipped_configurations_and_keeps_its_name():
    for name in ("full", "baseline"):
        cfg = load_config(name)
        p, _ = build_parameters(cfg)
        for key in L.PARAMETER_KEYS:
            group, sym = key.split(".")
            assert p[group][sym] == cfg.effective(key), key


def test_the_kernel_reads_every_declared_parameter_and_only_declared_ones():
    read = set(re.findall(r"\bp\.(\w+)\.(\w+)", KERNEL_SOURCE))
    # group aliases: ``lp = p.load_path`` then ``lp.k_ds``; ``nb = p.noback``; ``d = p.derived``; ``sn = p.screw``
    for alias, group in re.findall(r"\b(\w+) = p\.(\w+)\n", KERNEL_SOURCE):
        read |= {(group, sym) for sym in re.findall(rf"\b{alias}\.(\w+)", KERNEL_SOURCE)}
    declared = {(g, s) for g, syms in L.PARAMETERS.items() for s in syms} | {("derived", s) for s in L.DERIVED} \
        | {("run", s) for s in L.RUN}
    assert read - declared == set()
    # the others enter the kernel through the derived group (model.simulator.derived_values)
    assert declared - read == {("motor", "J_m"), ("motor", "n_rotors"), ("motor", "f_v"), ("gearbox", "backlash"),
                               ("screw", "l_s"), ("screw", "beta"), ("control", "omega_i"),
                               ("monitor", "speed_filter_tau")}


def test_derived_values_are_exactly_the_declared_ones():
    p, design = build_parameters(load_config("full"))
    assert set(derived_values(p, 2e-5, 1e-4, design)) == set(L.DERIVED)


def test_the_state_record_is_the_kernels_state_and_the_log_row_the_results_channels():
    # run_chunk reads the state record and leaves the state it reached in it (and in its memo record)
    assert set(re.findall(r"= state\.(\w+)", KERNEL_SOURCE)) == set(L.STATE)
    assert set(re.findall(r"\bstate\.(\w+) =", KERNEL_SOURCE)) == set(L.STATE)
    assert set(re.findall(r"\bmemo\.(\w+) =", KERNEL_SOURCE)) == set(re.findall(r"= memo\.(\w+)", KERNEL_SOURCE)) == set(L.MEMO)
    written = set(re.findall(r"\brow\.(\w+) =", KERNEL_SOURCE))
    assert written == set(L.CHANNELS)
    summary_fields = set(re.findall(r"\bsummary\.(\w+)", KERNEL_SOURCE))
    assert summary_fields == set(L.SUMMARY)
    r = simulate(load_config("full"), Scenario(duration_s=0.05, command={"shape": "constant", "value": 5.0},
                                               load={"shape": "constant", "value": 1000.0}))
    assert list(r.channels) == list(L.CHANNELS)
    assert list(r.summary) == list(L.SUMMARY)
    assert r["speed_cmd_mm_s"][-1] == 5.0 and r["load_force_N"][0] == 1000.0


def test_event_codes_are_distinct_and_named():
    assert len(set(L.EVENTS.values())) == len(L.EVENTS)
    assert (L.E_UPPER_BLOCKED, L.E_FAULT) == (1, 8)
    assert np.dtype(L.PARAMETER_DTYPE).names[:len(L.PARAMETERS)] == tuple(L.PARAMETERS)
