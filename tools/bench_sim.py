"""Benchmark of the compiled simulator, its step-size convergence, and a solve_ivp (LSODA) cross-check.

For both paper scenarios (configuration ``full``) this prints:

1. the compiled kernel's wall time (warm: one run discarded so numba's compilation / cache load is
   excluded; median of several runs), real-time factor and steps per second;
2. step-size convergence: the paper's indexes at the configured dt and at dt/2, with the relative
   change of each (issue 2 asks for under 1 %);
3. the same scenario integrated by ``scipy.integrate.solve_ivp(method='LSODA')`` on the plain-Python
   transcription of the same equations (model/ivp_reference.py), with the speed ratio, the index
   agreement (``verification.metrics`` on both results) and the agreement of the sampled signals;
   and, to show where the E_vmax difference comes from, the kernel's E_vmax at dt/2, dt/4, dt/8
   (it converges to the LSODA value); and the reference's sensitivity to its own
   regularisation constants;
4. the adaptive solver (model/adaptive.py: multirate, the mechanics' error-controlled steps cross the
   EMCU samples, the EMCU ticks at every sample from the dense output) and the fixed-step kernel side by
   side, runs alternated, for paper-5.2, paper-5.1, a jam and a load-path failure: CPU time, real-time
   factor, steps, plant (right-hand-side) evaluations, Jacobians (each implicit mechanics step assembles its own
   analytically: as many as plant evaluations, no finite differences),
   and the agreement of every paper index, switching event and fault figure with the fixed kernel at
   dt/8 (at dt/32 on the load-path failure, where dt/8 is 0.6 % off the converged E_vmax:
   REFERENCE_DIVISOR) and with LSODA where section 3 ran; then where the adaptive steps go;
5. (``--floor`` only) the cost floor of any compiled variable-step solver that keeps the EMCU ticking at
   every dt_ctrl sample: the fixed kernel's time and the 5x and 1000x-real-time budgets per EMCU sample;
   the EMCU's own cost per sample (model/adaptive.py emcu_pass: tick, dense output, exact current) for
   steps of 1 and 10 samples, on the fixed kernel's recorded trajectory; one plant step (a right-hand
   side's worth); dense LU factorisation and solve; the EMCU coupling error alone (the kernel's exact
   mechanics, the EMCU reading a one-pass extrapolation over macro steps of 1-10 ms); LSODA's steps,
   Jacobians and Jacobian sparsity on the reference, and from them the cost of a 2-stage Rosenbrock.

Timings are from a machine whose two cores are shared with other work: treat them as pessimistic.
The load average is printed with them. Exit status 1 if a check fails (convergence >= 1 %,
kernel / LSODA disagreement beyond the stated tolerances, the adaptive solver's agreement in section 4),
else 0.

    python tools/bench_sim.py            # full run, a few minutes at most
    python tools/bench_sim.py --quick    # one timing run, 6 s LSODA windows, no diagnosis sections
    python tools/bench_sim.py --solvers  # section 4 only
    python tools/bench_sim.py --floor    # section 5 only (about a minute)
"""
from __future__ import annotations

import argparse
import importlib
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from thsa_verify.model import layout as L
from thsa_verify.model.drivetrain import run_chunk, run_kernel
from thsa_verify.model.simulator import build_parameters, fault_array, initial_state
from thsa_verify.model.profiles import sample

from thsa_verify.model.result import SimResult  # noqa: E402
from thsa_verify.model.simulator import simulate  # noqa: E402
from thsa_verify.model.ivp_reference import integrate  # noqa: E402
from thsa_verify.verification.evidence.cases import load_case  # noqa: E402
from thsa_verify.verification.evidence.case_run import case_config  # noqa: E402
from thsa_verify.verification.evidence.metrics import paper_indexes  # noqa: E402

CASES = ("paper-5.1-triangular-load", "paper-5.2-triangular-speed")
INDEXES = ("I_mo_A", "I_ma_A", "E_vmax_pct", "E_vmean_pct", "t_bf_l_s", "t_bf_u_s", "t_fb_l_s", "t_fb_u_s")
CONVERGENCE_LIMIT_PCT = 1.0
# Kernel vs LSODA reference: currents within 2 %, E_vmax within 5 % (a peak at a contact transient:
# the kernel's first-order step error and the continuous EMCU of the reference), E_vmean (a mean error near zero, in % of the amplitude) within 0.01
# percentage points, switching clocks within 5 ms (1 ms log resolution).
AGREE_PCT = {"I_mo_A": 2.0, "I_ma_A": 2.0, "E_vmax_pct": 5.0}
AGREE_ABS = {"E_vmean_pct": 0.01}
AGREE_CLOCK_S = 0.005
RTF_TARGET = 100.0          # issue 2: the 5.2 scenario at least 100x faster than real time
# The monolithic kernel before it was split into inline functions (issue 13), timed side by side.
OLD_KERNEL_REF = "469f637"
SLOWDOWN_LIMIT_PCT = 5.0     # issue 13: the split kernel no more than 5 % slower
REPO = Path(__file__).resolve().parents[1]
# Flat parameter vector of the old kernel (its model/layout.NAMES) from the new record's fields.
OLD_PARAMETER_NAMES = {
    "J_M": "derived.J_M", "fv_tot": "derived.fv_total", "k_t": "motor.k_t", "k_e": "motor.k_e", "R_s": "motor.R_s",
    "L_s": "motor.L_s", "U_dc": "motor.U_dc", "I_max": "motor.I_max", "T_pob": "brake.T_POB", "k_br": "brake.k_stick",
    "t_eng1": "brake.t_engage", "t_eng2": "brake.t_engage_backup", "i_g": "gearbox.i", "k_g": "gearbox.k_g",
    "d_g": "gearbox.d_g", "eta": "gearbox.eta", "T_tl": "gearbox.T_tl", "half_backlash_g": "derived.half_backlash_g",
    "F_p": "noback.F_p", "J_rw": "noback.J_rw", "T_rw": "noback.T_rw", "k_p": "noback.k_p", "d_p": "noback.d_p",
    "w_st": "noback.omega_st", "mu_s": "noback.mu_s", "mu_c": "noback.mu_c", "clearance": "noback.clearance",
    "T_block": "noback.T_block", "k_disk": "noback.k_stick", "lead": "screw.l_s", "R_e": "screw.R_e",
    "f_c": "screw.f_c", "alpha": None, "beta": "screw.beta", "m_b": "screw.m_b", "J_s": "screw.J_s",
    "k_sn": "screw.k_sn", "d_sn": "screw.d_sn", "b_sn": "screw.b_sn", "v_sn_band": "screw.v_slide",
    "k_ds": "load_path.k_ds", "d_ds": "load_path.d_ds", "d_pb": "load_path.d_pb", "k_pu": "load_path.k_p_u",
    "k_pl": "load_path.k_p_l", "b_pb": "load_path.b_pb", "b_rn": "load_path.b_rn", "b_tb": "load_path.b_tb",
    "m_st": "load_path.m_st", "m_ug": "load_path.m_ug", "k_att": "load_path.k_att", "d_att": "load_path.d_att",
    "k_sec": "load_path.k_sec", "d_sec": "load_path.d_sec", "m_hs": "ths.m_hs", "k_stop": "ths.k_stop",
    "d_stop": "ths.d_stop", "Kp_i": "derived.Kp_i", "Ki_i": "derived.Ki_i", "Kp_w": "derived.Kp_w",
    "Ki_w": "derived.Ki_w", "tau_cmd": "control.tau_cmd", "a_cmd": "control.a_cmd", "dt_ctrl": "control.dt_ctrl",
    "jam_w_thr": "monitor.jam_speed_threshold", "jam_t_thr": "monitor.jam_time_threshold",
    "jam_a_thr": "monitor.jam_angle_threshold", "lvdt_thr": "monitor.lvdt_threshold",
    "lvdt_t_thr": "monitor.lvdt_time_threshold", "tau_f": "monitor.speed_filter_tau", "dt": "run.dt",
    "log_every": "run.log_every", "drive_on": "run.drive_on", "brakes_initial": "run.brakes_initial",
    "monitors_on": "run.monitors_on",
}


def rel_pct(a, b):
    """Relative change of b from a in %, None if either is missing; 0 when both are zero."""
    if a is None or b is None:
        return None
    if a == b:
        return 0.0
    return abs(b - a) / max(abs(a), abs(b)) * 100.0


def fmt(v, nd=4):
    if v is None:
        return "-"
    if isinstance(v, float) and not math.isfinite(v):
        return "nan"
    return f"{v:.{nd}f}"


def truncate(res: SimResult, t_end: float) -> SimResult:
    """The first ``t_end`` seconds of a result (channels and events), for a windowed comparison."""
    keep = res.t <= t_end + 1e-9
    return replace(res, t=res.t[keep], channels={k: v[keep] for k, v in res.channels.items()},
                   events=[e for e in res.events if e[0] <= t_end + 1e-9], sim_time_s=t_end)


def kernel_timing(cfg, scenario, repeats):
    simulate(cfg, scenario, solver="fixed")                         # warm: numba compilation or cache load
    walls, totals = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        res = simulate(cfg, scenario, solver="fixed")
        totals.append(time.perf_counter() - start)
        walls.append(res.wall_s)
    return res, statistics.median(walls), statistics.median(totals)


def load_old_kernel(workdir: Path):
    """The kernel module of OLD_KERNEL_REF (drivetrain, layout, components, channel names), checked out
    from git into ``workdir`` as package ``_thsa_old_kernel``; None (with the reason) if git cannot."""
    files = ["model/drivetrain.py", "model/layout.py", "model/result.py", "model/components/__init__.py"]
    try:
        listing = subprocess.run(["git", "-C", str(REPO), "ls-tree", "--name-only", f"{OLD_KERNEL_REF}:model/components"],
                                 capture_output=True, text=True, check=True).stdout.split()
        files += [f"model/components/{name}" for name in listing if name.endswith(".py") and name != "__init__.py"]
        pkg = workdir / "_thsa_old_kernel"
        (pkg / "components").mkdir(parents=True)
        (pkg / "__init__.py").write_text("")
        for f in files:
            text = subprocess.run(["git", "-C", str(REPO), "show", f"{OLD_KERNEL_REF}:{f}"], capture_output=True,
                                  text=True, check=True).stdout
            text = text.replace("thsa_verify.model.components", "_thsa_old_kernel.components")
            text = text.replace("thsa_verify.model.layout", "_thsa_old_kernel.layout")
            (pkg / f.removeprefix("model/")).write_text(text)
    except (OSError, subprocess.CalledProcessError) as exc:
        return None, f"git could not check out {OLD_KERNEL_REF} ({exc})"
    sys.path.insert(0, str(workdir))
    return importlib.import_module("_thsa_old_kernel"), ""


def kernel_inputs(cfg, scenario):
    """Everything run_kernel reads, built once (so only the kernel is timed)."""
    p, _ = build_parameters(cfg, None, scenario.drive, scenario.brakes_engaged, scenario.monitors)
    dt, dt_ctrl = p["run"]["dt"], p["control"]["dt_ctrl"]
    n_steps = int(round(scenario.duration_s / dt))
    t_ctrl = np.arange(int(round(scenario.duration_s / dt_ctrl)) + 1) * dt_ctrl
    cmd = sample(scenario.command, t_ctrl, 1e-3, scenario.duration_s)
    load = sample(scenario.load, t_ctrl, 1.0, scenario.duration_s)
    x0 = initial_state(p, float(load[0]), scenario.initial_gap_fraction)
    return p, x0, cmd, load, fault_array(scenario, x0), n_steps


def time_new(inputs):
    p, x0, cmd, load, faults, n_steps = inputs
    log = np.zeros(n_steps // int(p["run"]["log_every"]) + 1, L.CHANNEL_DTYPE)
    events = np.zeros((L.MAX_EVENTS, 3))
    summary = np.zeros(1, L.SUMMARY_DTYPE)[0]
    start = time.thread_time()
    run_kernel(p, x0, cmd, load, faults, n_steps, log, events, summary)
    return time.thread_time() - start, {name: log[name] for name in L.CHANNELS}


def time_old(old, inputs):
    p, x0, cmd, load, faults, n_steps = inputs
    OL = old.layout
    flat = np.zeros(OL.N_PARAMS)
    for name, field in OLD_PARAMETER_NAMES.items():
        if field is None:   # the helix angle itself (the new record holds its sine and cosine)
            flat[OL.K_alpha] = math.atan(p["screw"]["l_s"] / (2 * math.pi * p["screw"]["R_e"]))
            continue
        group, sym = field.split(".")
        flat[getattr(OL, "K_" + name)] = p[group][sym]
    x = np.array([x0[name] for name in OL.STATE])
    log = np.zeros((n_steps // int(p["run"]["log_every"]) + 1, OL.N_CHANNELS))
    events = np.zeros((OL.MAX_EVENTS, 3))
    summary = np.zeros(OL.N_SUMMARY)
    start = time.thread_time()
    old.drivetrain.run_kernel(flat, x, cmd, load, faults, n_steps, log, events, summary)
    cpu = time.thread_time() - start
    return cpu, {old.result.PUBLIC_CHANNELS[name]: log[:, j] for j, name in enumerate(OL.CHANNELS)}


def old_vs_new(cases, cfgs, repeats, out):
    """Section 1b: the split kernel against the monolithic one, alternating runs, same inputs."""
    with tempfile.TemporaryDirectory() as tmp:
        old, why = load_old_kernel(Path(tmp))
        if old is None:
            out(f"    old kernel unavailable: {why}")
            return True
        old.drivetrain = importlib.import_module("_thsa_old_kernel.drivetrain")
        old.layout = importlib.import_module("_thsa_old_kernel.layout")
        old.result = importlib.import_module("_thsa_old_kernel.result")
        out(f"    {'case':<28}{'old s':>9}{'new s':>9}{'new/old':>9}{'median old':>12}{'median new':>12}  outputs")
        ok = True
        worst = -math.inf
        for case, cfg in zip(cases, cfgs):
            inputs = kernel_inputs(cfg, case.scenario)
            time_old(old, inputs)                   # warm both (compilation / cache load)
            time_new(inputs)
            t_old, t_new = [], []
            for _ in range(max(repeats, 9)):        # alternate so both see the same machine load
                w, ch_old = time_old(old, inputs)
                t_old.append(w)
                w, ch_new = time_new(inputs)
                t_new.append(w)
            same = all(np.array_equal(ch_old[k], ch_new[k], equal_nan=True) for k in ch_old)
            # CPU time of this thread (other work on the shared cores does not count), best of the runs:
            # cache and frequency effects of that work only ever add time.
            a, b = min(t_old), min(t_new)
            worst = max(worst, (b / a - 1.0) * 100.0)
            out(f"    {case.id:<28}{a:>9.4f}{b:>9.4f}{b / a:>9.3f}{statistics.median(t_old):>12.4f}"
                f"{statistics.median(t_new):>12.4f}  "
                f"{'bit-identical' if same else 'differ (the model changed since ' + OLD_KERNEL_REF + ')'}")
        verdict = worst <= SLOWDOWN_LIMIT_PCT
        out(f"    largest slowdown {worst:+.1f} % (limit {SLOWDOWN_LIMIT_PCT:g} %): {'PASS' if verdict else 'FAIL'}")
        ok &= verdict
        sys.path.remove(tmp)
        return ok


def index_table(rows, head, out):
    out(f"    {'index':<12}" + "".join(f"{h:>14}" for h in head))
    for name, vals in rows:
        out(f"    {name:<12}" + "".join(f"{v:>14}" for v in vals))


SOLVER_CASES = ("paper-5.2-triangular-speed", "paper-5.1-triangular-load", "paper-5.3-jam", "paper-5.3-load-path-failure")
# The accuracy reference is the fixed kernel at dt / REFERENCE_DIVISOR: dt/8 as issue 14 asks, except where
# dt/8 is itself farther from the converged answer than the 0.5 % judged against it. On the load-path failure
# the kernel's E_vmax converges at first order (dt/2 .. dt/32: 2581.9, 2558.8, 2545.3, 2538.2, 2534.1 %,
# Richardson limit 2530.0 %; model/adaptive.py), so dt/8 is 0.6 % off its limit: dt/32 is 0.16 % off it.
REFERENCE_DIVISOR = {"paper-5.3-load-path-failure": 32}
FIGURES = ("det_time", "brake1_time", "brake2_time", "post_freeze_drift", "max_disc", "max_lvdt")


def solver_cpu(cfg, scenario, solver, repeats):
    """Best CPU time (this thread) of ``simulate`` with ``solver`` and its result (warm: first run discarded)."""
    simulate(cfg, scenario, solver=solver)
    best, res = math.inf, None
    for _ in range(repeats):
        start = time.thread_time()
        res = simulate(cfg, scenario, solver=solver)
        best = min(best, time.thread_time() - start)
    return best, res


def agreement(ref, res, amp):
    """Worst index difference (%), worst clock difference (s), events identical, fault figures (rel. %)."""
    a, b = paper_indexes(ref, amp), paper_indexes(res, amp)
    idx = {}
    for k in INDEXES:
        if (a[k] is None) != (b[k] is None):
            idx[k] = math.inf
        elif a[k] is not None:
            idx[k] = abs(a[k] - b[k]) if k.startswith("t_") or k == "E_vmean_pct" else rel_pct(a[k], b[k])
    same = [(round(t, 4), n) for t, n, _ in ref.events] == [(round(t, 4), n) for t, n, _ in res.events]
    kinds = [n for _, n, _ in ref.events] == [n for _, n, _ in res.events]
    clock = max((abs(t1 - t2) for (t1, _, _), (t2, _, _) in zip(ref.events, res.events)), default=0.0) if kinds else math.inf
    return idx, same, clock


def solver_section(repeats, out, ivp=None):
    """Section 4: fixed vs adaptive side by side, agreement with fixed dt/8 (dt/32 where REFERENCE_DIVISOR says; and LSODA)."""
    ok = True
    la = os.getloadavg()
    out(f"    load average {la[0]:.1f} / {la[1]:.1f} / {la[2]:.1f}; CPU seconds of simulate() on this thread, best of "
        f"{repeats}, fixed and adaptive alternated case by case")
    out(f"    {'case':<28}{'sim s':>6}{'fixed s':>9}{'adapt s':>9}{'speed-up':>9}{'RTF fix':>8}{'RTF ada':>8}"
        f"{'steps fix':>10}{'steps ada':>10}{'plant ev':>10}{'rejected':>9}{'jac':>4}{'ref s':>8}")
    rows, times = [], []
    for cid in SOLVER_CASES:
        case = load_case(cid)
        cfg = case_config(case)
        dt = cfg.solver["dt"].si
        t_fix, r_fix = solver_cpu(cfg, case.scenario, "fixed", repeats)
        t_ada, r_ada = solver_cpu(cfg, case.scenario, "adaptive", repeats)
        start = time.thread_time()
        r8 = simulate(cfg, case.scenario, dt=dt / REFERENCE_DIVISOR.get(cid, 8), solver="fixed")
        t8 = time.thread_time() - start
        st = r_ada.solver
        rej = st["rejected for error"] + st["rejected at a switch"]
        out(f"    {cid:<28}{case.duration_s:>6.1f}{t_fix:>9.4f}{t_ada:>9.4f}{t_fix / t_ada:>8.2f}x"
            f"{case.duration_s / t_fix:>7.0f}x{case.duration_s / t_ada:>7.0f}x{r_fix.summary['steps']:>10.0f}"
            f"{st['accepted steps']:>10.0f}{st['plant evaluations']:>10.0f}{rej:>9.0f}{'=ev':>4}{t8:>8.3f}")
        rows.append((case, r_fix, r_ada, r8))
        times.append((t_fix, t_ada))
    out("    steps fix = fixed steps of dt; plant ev = plant steps the adaptive solver evaluated (3 per attempt: one of h,")
    out("    two of h/2); jac = Jacobian evaluations (=ev: every implicit step assembles its own, analytically, from the")
    out("    elements of its mode; no finite differences); ref s = the fixed kernel at dt/8 (the accuracy reference;")
    out("    dt/32 for " + ", ".join(REFERENCE_DIVISOR) + ", whose dt/8 is 0.6 % off the converged E_vmax)")
    out("")
    out("    agreement with the fixed kernel at dt/8, dt/32 where marked (issue 14: indexes 0.5 %, clocks 1 ms, events "
        "identical):")
    for case, r_fix, r_ada, r8 in rows:
        amp = case.amplitude_mm_s
        for label, res in (("adaptive", r_ada), ("fixed dt", r_fix)):
            idx, same, clock = agreement(r8, res, amp)
            worst_pct = max((v for k, v in idx.items() if not k.startswith("t_") and k != "E_vmean_pct"), default=0.0)
            worst_clk = max((v for k, v in idx.items() if k.startswith("t_")), default=0.0)
            d_mean = idx.get("E_vmean_pct", 0.0)
            figs = []
            for k in FIGURES:
                x, y = r8.summary[k], res.summary[k]
                if math.isfinite(x) and math.isfinite(y) and (x != 0.0 or y != 0.0) and x >= 0.0:
                    figs.append(f"{k} {rel_pct(x, y):.2f} %")
            good = worst_pct <= 0.5 and worst_clk <= 1e-3 + 1e-9 and clock <= 1e-3 + 1e-9 and d_mean <= 0.01
            if label == "adaptive":
                ok &= good
            ref = f"dt/{REFERENCE_DIVISOR.get(case.id, 8)}"
            out(f"      {case.id:<28}{label:<9} vs {ref:<5} indexes {worst_pct:.3f} %, E_vmean {d_mean:.4f} pt, clocks "
                f"{worst_clk * 1e3:.0f} ms, events {'identical' if same else 'differ'} (largest shift "
                f"{clock * 1e3:.2f} ms){'' if good else ' FAIL'}")
            if figs:
                out(f"        {'':<28}fault figures vs {ref}: " + ", ".join(figs))
        if ivp and case.id in ivp:
            r_ivp, t_end = ivp[case.id]
            idx, same, _clock = agreement(r_ivp, truncate(r_ada, t_end), amp)
            worst_pct = max((v for k, v in idx.items() if not k.startswith("t_") and k != "E_vmean_pct"), default=0.0)
            out(f"      {case.id:<28}{'vs LSODA':<9} indexes {worst_pct:.3f} %, ratchet events "
                f"{'identical' if same else 'differ'} (first {t_end:g} s)")
    worst_speedup = min(r_fix_t / r_ada_t for r_fix_t, r_ada_t in times)
    worst_rtf = min(case.duration_s / t for (case, *_rest), (_f, t) in zip(rows, times))
    out(f"    agreement of the adaptive solver with the reference on all {len(rows)} cases: {'PASS' if ok else 'FAIL'}")
    out(f"    speed targets (issue 14): >= 5x the fixed kernel: {'PASS' if worst_speedup >= 5 else 'FAIL'} (worst "
        f"{worst_speedup:.2f}x); >= 1000x real time: {'PASS' if worst_rtf >= 1000 else 'FAIL'} (worst {worst_rtf:.0f}x, "
        "cores shared)")
    out("")
    out("    where the adaptive steps go (which coordinate's error set the step; which mode's switch rejected steps):")
    for case, _r_fix, r_ada, _r8 in rows:
        st = r_ada.solver
        by = sorted(st["error set by"].items(), key=lambda kv: -kv[1])[:4]
        modes = sorted(st["rejections_by_mode"].items(), key=lambda kv: -kv[1])[:3]
        out(f"      {case.id}: mean step {case.duration_s / st['accepted steps'] * 1e6:.1f} us; error set by "
            + ", ".join(f"{k} {v}" for k, v in by) + "; switch rejections " + ", ".join(f"{k} {v}" for k, v in modes)
            + f"; {st['switches located at h_min']:.0f} switches located at h_min, "
            f"{st['chattering modes let through']:.0f} chattering modes let through; largest step "
            f"{st['largest step (s)'] * 1e6:.0f} us, {st['EMCU samples ticked']:.0f} EMCU samples ticked, "
            f"{st['steps cut at an EMCU decision']:.0f} steps cut at an EMCU decision")
    return ok


# ==================================================================== 5. the cost floor of a compiled variable-step solver
FLOOR_SPANS = (1, 10)            # EMCU samples per multirate step in the EMCU-pass timing
COUPLING_SPANS = (10, 50, 100)   # samples per macro step in the coupling-error emulation (1, 5, 10 ms)
LU_SIZES = (25, 12)              # the whole state; a reduced stiff block


def _floor_kernels():
    """numba helpers of section 5, compiled on first use (not cached: a benchmark's own code)."""
    from numba import njit
    from thsa_verify.model import adaptive as A
    from thsa_verify.model.drivetrain import run_chunk

    @njit
    def record(p, st, ctl, fx, active, memo, cmd, load, faults, n_samples, ce, log, events, summary, S, MM):
        # the fixed kernel, one EMCU sample per chunk (bit for bit the whole run): its state at every sample
        for k in range(n_samples):
            S[k] = st
            MM[k] = memo
            run_chunk(p, st, ctl, fx, active, memo, k > 0, cmd[k:], load[k:], faults, k * ce, ce, False, log, events,
                      summary)

    @njit
    def passes(p, ctl, fx, active, summ, events, cmd, load, faults, dt, S, span, ce, P0, V0, P1, V1):
        # adaptive.emcu_pass over steps of ``span`` samples, the dense output between the recorded step ends
        n = S.shape[0]
        k = 0
        cur = S[0].cur
        ticked = 0
        # no log rows recorded here (row_every 0): empty snapshot arrays
        _b0 = np.zeros(1, np.uint8); _b1 = np.zeros(1, np.uint8)
        _s0 = np.zeros((0, 1), np.uint8); _s1 = np.zeros((0, 1), np.uint8)
        _sc = np.zeros(0); _sk = np.zeros(0, np.int64); _ns = np.zeros(1, np.int64)
        while k + span < n:
            a = S[k]
            b = S[k + span]
            P0[0] = a.th_m; P0[1] = a.th_s; P0[2] = a.x_s; P0[3] = a.x_n
            V0[0] = a.w_m; V0[1] = a.w_s; V0[2] = a.v_s; V0[3] = a.v_n
            P1[0] = b.th_m; P1[1] = b.th_s; P1[2] = b.x_s; P1[3] = b.x_n
            V1[0] = b.w_m; V1[1] = b.w_s; V1[2] = b.v_s; V1[3] = b.v_n
            ta = k * ce * dt
            tb = (k + span) * ce * dt
            _c, _qi, _ql, cur, k2 = A.emcu_pass(p, ctl, fx, active, summ, events, cmd, load, faults, dt, k, ta, tb, ta,
                                                tb - ta, P0, V0, P1, V1, cur, 0, _b0, _b1, _s0, _s1, _sc, _sk, _ns)
            ticked += k2 - k
            k += span
        return ticked

    @njit
    def plant_calls(p, ctl, fx, S, MM, fig, row, h):
        # adaptive.plant_step (every force and the body updates: one right-hand side's worth) from each state
        p.run.dt = h
        acc = 0.0
        for k in range(S.shape[0]):
            _mode, a, _b = A.plant_step(p, ctl, fx, S[k:k + 1][0], MM[k:k + 1][0], fig, row, False, False, 0.1, ctl.F_L)
            acc += a
        return acc

    @njit
    def lu_bench(M0, reps, factor):
        # dense LU with partial pivoting and one solve (``factor``), or the solve alone on a kept factorisation
        n = M0.shape[0]
        LU = M0.copy()
        piv = np.zeros(n, np.int64)
        b = np.ones(n)
        acc = 0.0
        for r in range(reps + 1):
            if factor or r == 0:
                LU[:, :] = M0
                for j in range(n):
                    q = j
                    for i in range(j + 1, n):
                        if abs(LU[i, j]) > abs(LU[q, j]):
                            q = i
                    piv[j] = q
                    if q != j:
                        for c in range(n):
                            LU[j, c], LU[q, c] = LU[q, c], LU[j, c]
                    d = 1.0 / LU[j, j]
                    for i in range(j + 1, n):
                        LU[i, j] *= d
                        f = LU[i, j]
                        for c in range(j + 1, n):
                            LU[i, c] -= f * LU[j, c]
            b[:] = 1.0
            for j in range(n):
                if piv[j] != j:
                    b[j], b[piv[j]] = b[piv[j]], b[j]
            for i in range(n):
                for c in range(i):
                    b[i] -= LU[i, c] * b[c]
            for i in range(n - 1, -1, -1):
                for c in range(i + 1, n):
                    b[i] -= LU[i, c] * b[c]
                b[i] /= LU[i, i]
            acc += b[0]
        return acc

    return record, passes, plant_calls, lu_bench


def _coupled_kernel():
    """The fixed kernel (model/drivetrain.py run_chunk, its own source) with the EMCU's sensor readings taken
    from an array: the mechanics stay exact, only the EMCU sees a predicted or interpolated trajectory."""
    import inspect
    import textwrap
    from numba import njit
    import thsa_verify.model.drivetrain as D
    src = textwrap.dedent(inspect.getsource(D.run_chunk.py_func)).split("\n", 1)[1]
    head = "summary):"
    tick = ("emcu_tick(p, ctl, fx, active, faults, cmd, load, step // ctrl_every - k0, t, th_m, w_m, th_s, w_s, x_s, "
            "x_n,\n                      cur, events, summary)")
    if src.count(head) != 1 or src.count(tick) != 1:
        raise RuntimeError("tools/bench_sim.py section 5: run_chunk's signature or EMCU tick changed; update "
                           "_coupled_kernel")
    src = src.replace(head, "summary, sens, use_sens, rec):", 1).replace("def run_chunk(", "def run_chunk_sensed(", 1)
    src = src.replace(tick, (
        "kl = step // ctrl_every - k0\n"
        "            rec[kl, 0] = th_m; rec[kl, 1] = th_s; rec[kl, 2] = x_s; rec[kl, 3] = x_n\n"
        "            if use_sens:\n"
        "                emcu_tick(p, ctl, fx, active, faults, cmd, load, kl, t, sens[kl, 0], sens[kl, 1], sens[kl, 2],\n"
        "                          sens[kl, 3], sens[kl, 4], sens[kl, 5], cur, events, summary)\n"
        "            else:\n"
        "                emcu_tick(p, ctl, fx, active, faults, cmd, load, kl, t, th_m, w_m, th_s, w_s, x_s, x_n, cur,\n"
        "                          events, summary)"))
    ns = dict(vars(D))
    exec(compile(src, "<run_chunk_sensed>", "exec"), ns)   # noqa: S102 - the kernel's own source, one call changed
    return njit(error_model="numpy")(ns["run_chunk_sensed"])


def _sensed(m, H, P0, V0, P1, V1):
    """EMCU sensor rows (th_m, w_m, th_s, w_s, x_s, x_n) at samples 0..m of a step of H (adaptive.emcu_pass's
    dense output: cubic Hermite on the positions, linear speeds); P, V in the order th_m, th_s, x_s, x_n."""
    u = np.arange(m + 1)[:, None] / m
    a = 1.0 - u
    pos = (1 + 2 * u) * a * a * P0 + u * a * a * H * V0 + u * u * (3 - 2 * u) * P1 - u * u * a * H * V1
    vel = V0 + (V1 - V0) * u
    return np.column_stack([pos[:, 0], vel[:, 0], pos[:, 1], vel[:, 1], pos[:, 2], pos[:, 3]])


def coupling_run(sensed_kernel, inputs, m):
    """The kernel's run with the EMCU reading, over each macro step of m samples, the quadratic extrapolation of the
    last macro step (adaptive.py's full-step pass, one pass per step, no correction). Returns (log, events, summary)."""
    p, x0, cmd, load, faults, n_steps = inputs
    ce, dt, le = int(p["derived"]["ctrl_every"]), float(p["run"]["dt"]), int(p["run"]["log_every"])
    log = np.zeros(n_steps // le + 1, L.CHANNEL_DTYPE)
    events = np.zeros((L.MAX_EVENTS, 3))
    summ = np.zeros(1, L.SUMMARY_DTYPE)
    st = np.array([x0], L.STATE_DTYPE)
    ctl = np.zeros(1, L.CONTROLLER_DTYPE)
    fx = np.zeros(1, L.FAULT_EFFECTS_DTYPE)
    memo = np.zeros(1, L.MEMO_DTYPE)
    active = np.zeros(faults.shape[0], np.bool_)
    rec = np.zeros((m + 1, 4))
    H = m * ce * dt
    acc = np.zeros(4)
    for j in range(-(-n_steps // (m * ce))):
        step0 = j * m * ce
        n = min(m * ce, n_steps - step0)
        s = st[0]
        P0 = np.array([s["th_m"], s["th_s"], s["x_s"], s["x_n"]])
        V0 = np.array([s["w_m"], s["w_s"], s["v_s"], s["v_n"]])
        sens = _sensed(m, H, P0, V0, P0 + H * V0 + 0.5 * acc * H * H, V0 + acc * H)
        sensed_kernel(p, st[0], ctl[0], fx[0], active, memo[0], j > 0, cmd[j * m:], load[j * m:], faults, step0, n,
                      step0 + n == n_steps, log[-(-step0 // le):], events, summ[0], sens, True, rec)
        s = st[0]
        acc = (np.array([s["w_m"], s["w_s"], s["v_s"], s["v_n"]]) - V0) / H
    return log, events, summ[0]


def jacobian_sparsity(ref, atol, visited, n_states=80):
    """Structural nonzeros of the reference's Jacobian (union over ``n_states`` of the ``visited`` (t, y), by
    forward differences: an entry counts where it moves f by more than 1e-12 relative) and the number of RHS a
    compressed finite-difference Jacobian needs (greedy column colouring: columns with no row in common)."""
    n = ref.y0.size
    pat = np.zeros((n, n), dtype=bool)
    for i in np.linspace(0, len(visited) - 1, n_states).astype(int):
        t, y = visited[i]
        f0 = np.asarray(ref.rhs(t, y))
        for j in range(n):
            y2 = y.copy()
            y2[j] += 1e-7 * max(abs(y[j]), 10.0 * atol[j])
            pat[:, j] |= np.abs(np.asarray(ref.rhs(t, y2)) - f0) > 1e-12 * np.abs(f0)
    groups: list[list[int]] = []
    for j in np.argsort(-pat.sum(axis=0)):
        for g in groups:
            if not (pat[:, g].any(axis=1) & pat[:, j]).any():
                g.append(j)
                break
        else:
            groups.append([j])
    return int(pat.sum()), len(groups)


def _best(f, repeats):
    f()
    best = math.inf
    for _ in range(repeats):
        start = time.thread_time()
        f()
        best = min(best, time.thread_time() - start)
    return best


def floor_section(repeats, out):
    """Section 5: what a compiled variable-step solver must pay whatever its method (issue 14, step 1)."""
    from scipy.integrate import LSODA
    from thsa_verify.model import adaptive as A
    from thsa_verify.model.ivp_reference import Reference
    record, passes, plant_calls, lu_bench = _floor_kernels()
    sensed_kernel = _coupled_kernel()
    la = os.getloadavg()
    out(f"    load average {la[0]:.1f} / {la[1]:.1f} / {la[2]:.1f}; CPU seconds on this thread, best of {repeats}")
    lu = {}
    for n in LU_SIZES:
        M0 = np.eye(n) * 3.0 + np.random.default_rng(1).normal(size=(n, n))
        reps = 20000
        lu[n] = (_best(lambda: lu_bench(M0, reps, True), repeats) / reps,
                 _best(lambda: lu_bench(M0, reps, False), repeats) / reps)
    out("    dense LU (partial pivoting): " + "; ".join(f"n = {n}: factor + solve {f * 1e9:.0f} ns, solve {s * 1e9:.0f} ns"
                                                     for n, (f, s) in lu.items()))
    for cid in SOLVER_CASES:
        case = load_case(cid)
        cfg = case_config(case)
        inputs = kernel_inputs(cfg, case.scenario)
        p, x0, cmd, load, faults, n_steps = inputs
        ce, dt = int(p["derived"]["ctrl_every"]), float(p["run"]["dt"])
        n_samp = n_steps // ce
        dur = case.duration_s
        t_fix = _best(lambda: run_kernel(p, x0, cmd, load, faults, n_steps,
                                         np.zeros(n_steps // int(p["run"]["log_every"]) + 1, L.CHANNEL_DTYPE),
                                         np.zeros((L.MAX_EVENTS, 3)), np.zeros(1, L.SUMMARY_DTYPE)[0]), repeats)

        def fresh():
            """The EMCU records as run_kernel starts them (run_chunk with no step)."""
            recs = (np.array([x0], L.STATE_DTYPE), np.zeros(1, L.CONTROLLER_DTYPE), np.zeros(1, L.FAULT_EFFECTS_DTYPE),
                    np.zeros(1, L.MEMO_DTYPE), np.zeros(faults.shape[0], np.bool_), np.zeros((L.MAX_EVENTS, 3)),
                    np.zeros(1, L.SUMMARY_DTYPE))
            st, ctl, fx, memo, active, ev, summ = recs
            run_chunk(p, st[0], ctl[0], fx[0], active, memo[0], False, cmd, load, faults, 0, 0, False,
                      np.zeros(2, L.CHANNEL_DTYPE), ev, summ[0])
            return recs

        st, ctl, fx, memo, active, ev, summ = fresh()
        S = np.zeros(n_samp, L.STATE_DTYPE)
        MM = np.zeros(n_samp, L.MEMO_DTYPE)
        record(p, st[0], ctl[0], fx[0], active, memo[0], cmd, load, faults, n_samp, ce, np.zeros(2, L.CHANNEL_DTYPE),
               ev, summ[0], S, MM)
        det_kernel = summ[0]["det_time"]
        pass_t = {}
        for span in FLOOR_SPANS:
            recs = {}

            def one():
                r = fresh()
                recs["r"] = r
                passes(p, r[1][0], r[2][0], r[4], r[6][0], r[5], cmd, load, faults, dt, S, span, ce,
                       *[np.zeros(A.N_DENSE) for _ in range(4)])
            pass_t[span] = _best(one, repeats)
            det = recs["r"][6][0]["det_time"]
            if abs(det - det_kernel) > 1.5e-3:
                out(f"    note: {cid}: the EMCU passes detected at {det:g} s, the kernel at {det_kernel:g} s")
        pr = np.zeros(1, L.PARAMETER_DTYPE)
        pr[0] = p
        fig = np.zeros(1, L.SUMMARY_DTYPE)[0]
        row = np.zeros(1, L.CHANNEL_DTYPE)[0]
        t_plant = _best(lambda: plant_calls(pr[0], ctl[0], fx[0], S.copy(), MM.copy(), fig, row, 1e-4), repeats) / n_samp
        b5, b1000 = t_fix / 5.0, dur / 1000.0
        out(f"    {cid}: {dur:g} s, {n_steps} kernel steps, {n_samp} EMCU samples")
        out(f"      fixed kernel {t_fix * 1e3:.1f} ms ({t_fix / n_samp * 1e9:.0f} ns per sample); budget of >= 5x: "
            f"{b5 * 1e3:.1f} ms ({b5 / n_samp * 1e9:.0f} ns/sample), of >= 1000x real time: {b1000 * 1e3:.1f} ms "
            f"({b1000 / n_samp * 1e9:.0f} ns/sample)")
        for span, t in pass_t.items():
            out(f"      EMCU floor, steps of {span:>2d} sample(s) (tick + dense output + exact current, one pass): "
                f"{t * 1e3:.1f} ms = {t / n_samp * 1e9:.0f} ns/sample = {100 * t / b5:.0f} % of the 5x budget, "
                f"{100 * t / b1000:.0f} % of the 1000x one")
        out(f"      one plant step (every force + body updates: a right-hand side's worth): {t_plant * 1e9:.0f} ns")
        # ---- coupling error alone: the kernel's exact mechanics, the EMCU on a one-pass prediction
        ref = simulate(cfg, case.scenario, solver="fixed")
        amp = case.amplitude_mm_s
        parts = []
        for m in COUPLING_SPANS:
            log, events, s_ = coupling_run(sensed_kernel, inputs, m)
            n_ev = int(s_["n_events"])
            ev_ = [(float(events[k, 0]), L.EVENTS[int(events[k, 1])], float(events[k, 2])) for k in range(n_ev)]
            ch = {name: log[name].copy() for name in L.CHANNELS}
            res = replace(ref, t=ch["t"], channels=ch, events=ev_, summary={k: float(s_[k]) for k in L.SUMMARY})
            idx, same, clock = agreement(ref, res, amp)
            worst = max((v for k, v in idx.items() if not k.startswith("t_") and k != "E_vmean_pct"), default=0.0)
            parts.append(f"{m * ce * dt * 1e3:g} ms: {worst:.3f} %, E_vmean {idx.get('E_vmean_pct', 0.0):.4f} pt, "
                         f"events {'identical' if same else 'differ'} ({clock * 1e3:.1f} ms)")
        out("      coupling error alone (exact mechanics, EMCU on a one-pass extrapolation), worst index vs the kernel: "
            + "; ".join(parts))
        # ---- what the mechanics need: LSODA's steps on the continuous reference (nominal runs only)
        if not case.scenario.faults:
            rf = Reference(cfg, case.scenario)
            rtol, atol = rf.tolerances(1e-6)
            solver = LSODA(rf.rhs, 0.0, rf.y0, dur, rtol=rtol, atol=atol)
            visited = []
            while solver.status == "running":
                solver.step()
                visited.append((solver.t, solver.y.copy()))
            n_acc, n_jac = len(visited), solver.njev
            nz, n_rhs = jacobian_sparsity(rf, atol, visited)
            rhs, (fac25, sol25), (fac12, sol12) = t_plant, lu[25], lu[12]
            est = pass_t[10] + n_acc * (2 * rhs + 2 * sol25) + n_jac * (25 * rhs + fac25)
            est_c = pass_t[10] + n_acc * (2 * rhs + 2 * sol12) + n_jac * (n_rhs * rhs + fac12)
            out(f"      LSODA on the reference (rtol 1e-6): {n_acc} steps (mean {dur / n_acc * 1e3:.1f} ms), {n_jac} "
                f"Jacobians; its Jacobian has {nz} structural nonzeros of {rf.y0.size ** 2} (union over 80 of its "
                f"states), {n_rhs} RHS by compressed finite differences instead of {rf.y0.size}")
            out(f"      a compiled 2-stage Rosenbrock on as many steps and Jacobians plus the EMCU floor (no event location, "
                f"no rejection): 2 RHS + 2 solves a step, 25 RHS + 1 LU a Jacobian, n = 25: {est * 1e3:.1f} ms = "
                f"{100 * est / b5:.0f} % of the 5x budget ({100 * est / b1000:.0f} % of the 1000x one); compressed "
                f"({n_rhs} RHS) and a 12-state stiff block: {est_c * 1e3:.1f} ms = {100 * est_c / b5:.0f} % "
                f"({100 * est_c / b1000:.0f} %)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="one timing run, 6 s LSODA windows, no step / regularisation diagnosis")
    ap.add_argument("--repeats", type=int, default=None, help="timing runs of the kernel (default 7, quick 1)")
    ap.add_argument("--ivp-window", type=float, default=None,
                    help="integrate only the first S seconds with LSODA (default: the whole scenario; quick: 6)")
    ap.add_argument("--rtol", type=float, default=1e-6, help="LSODA relative tolerance (absolute: per state)")
    ap.add_argument("--solvers", action="store_true", help="only section 4: the adaptive solver against the fixed kernel")
    ap.add_argument("--floor", action="store_true", help="only section 5: the cost floor of a compiled variable-step "
                    "solver (EMCU, RHS, LU, coupling error, LSODA's steps)")
    args = ap.parse_args(argv)
    repeats = args.repeats or (1 if args.quick else 7)
    window = args.ivp_window if args.ivp_window is not None else (6.0 if args.quick else None)
    out = print
    ok = True
    t_start = time.perf_counter()

    la = os.getloadavg()
    out("THSA simulator benchmark (tools/bench_sim.py" + (" --quick" if args.quick else "") + ")")
    out(f"machine: {os.cpu_count()} CPUs, load average {la[0]:.1f} / {la[1]:.1f} / {la[2]:.1f} at start "
        "(cores shared with other work: timings are pessimistic)")
    cases = [load_case(cid) for cid in CASES]
    cfgs = [case_config(c) for c in cases]
    dt = cfgs[0].solver["dt"].si
    out(f"configuration: full (fingerprint {cfgs[0].fingerprint()[:12]}), kernel dt = {dt:g} s, "
        f"EMCU dt_ctrl = {cfgs[0].effective('control.dt_ctrl'):g} s, log period {cfgs[0].solver['log_dt'].si:g} s")

    if args.floor:
        out("")
        out("5. Cost floor of a compiled variable-step solver (issue 14): the EMCU ticks at every sample whatever the method")
        floor_section(max(repeats, 3) if args.repeats else 3, out)
        out("")
        out(f"benchmark wall time {time.perf_counter() - t_start:.0f} s (section 5 is a measurement: no verdict)")
        return 0

    if args.solvers:
        out("")
        out("4. Adaptive solver (model/adaptive.py) and fixed-step kernel side by side")
        ok = solver_section(max(repeats, 3) if args.repeats else 3, out)
        out("")
        out(f"overall: {'PASS' if ok else 'FAIL'}; benchmark wall time {time.perf_counter() - t_start:.0f} s")
        return 0 if ok else 1

    # ---------------------------------------------------------------- 1. kernel speed
    out("")
    out(f"1. Compiled kernel (numba), warm (first run discarded), median of {repeats} run(s)")
    out(f"    {'case':<28}{'sim s':>7}{'steps':>10}{'kernel s':>10}{'RTF':>8}{'Msteps/s':>10}{'ns/step':>9}"
        f"{'simulate() s':>14}{'kernel CPU s':>14}{'RTF CPU':>9}")
    base = {}
    cpu = {}
    for case, cfg in zip(cases, cfgs):
        res, wall, total = kernel_timing(cfg, case.scenario, repeats)
        inputs = kernel_inputs(cfg, case.scenario)
        cpu[case.id] = min(time_new(inputs)[0] for _ in range(max(repeats, 3)))
        steps = int(round(case.duration_s / dt))
        base[case.id] = (res, wall)
        out(f"    {case.id:<28}{case.duration_s:>7.1f}{steps:>10d}{wall:>10.4f}{case.duration_s / wall:>7.0f}x"
            f"{steps / wall / 1e6:>10.2f}{wall / steps * 1e9:>9.0f}{total:>14.4f}{cpu[case.id]:>14.4f}"
            f"{case.duration_s / cpu[case.id]:>8.0f}x")
    rtf52 = cases[1].duration_s / cpu[CASES[1]]
    verdict = "PASS" if rtf52 >= RTF_TARGET else "FAIL"
    out(f"    target (issue 2): {CASES[1]} at >= {RTF_TARGET:.0f}x real time on one core (kernel CPU time): "
        f"{rtf52:.0f}x {verdict} (wall clock, with the shared cores' load: {cases[1].duration_s / base[CASES[1]][1]:.0f}x)")
    out("    simulate() s = the whole call: parameters, speed-loop design (python-control), input sampling, kernel;")
    out("    kernel CPU s = CPU time of the kernel call on this thread (time.thread_time), best of the runs")
    out("")
    out(f"1b. The split kernel against the monolithic one of {OLD_KERNEL_REF} (checked out from git into a temp dir),"
        " same inputs, runs alternated, CPU seconds of the kernel call, best of the runs (and the median)")
    ok &= old_vs_new(cases, cfgs, repeats, out)

    # ---------------------------------------------------------------- 2. step convergence
    out("")
    out(f"2. Step-size convergence: indexes at dt = {dt:g} s and dt/2 = {dt / 2:g} s")
    worst_all = 0.0
    for case, cfg in zip(cases, cfgs):
        amp = case.amplitude_mm_s
        a = paper_indexes(base[case.id][0], amp)
        b = paper_indexes(simulate(cfg, case.scenario, dt=dt / 2, solver="fixed"), amp)
        out(f"  {case.id}")
        rows = []
        worst = 0.0
        for k in INDEXES:
            r = rel_pct(a[k], b[k])
            if (a[k] is None) != (b[k] is None):
                r = math.inf
            worst = max(worst, r or 0.0)
            rows.append((k, (fmt(a[k]), fmt(b[k]), "-" if r is None else f"{r:.3f} %")))
        index_table(rows, ("dt", "dt/2", "rel. change"), out)
        out(f"    largest change {worst:.3f} % (limit {CONVERGENCE_LIMIT_PCT:g} %): "
            f"{'PASS' if worst < CONVERGENCE_LIMIT_PCT else 'FAIL'}")
        worst_all = max(worst_all, worst)
    ok &= worst_all < CONVERGENCE_LIMIT_PCT
    out("    (switching clocks are recorded at the 1 ms log samples, so they move in 1 ms quanta)")

    # ---------------------------------------------------------------- 3. solve_ivp LSODA
    out("")
    out(f"3. scipy.integrate.solve_ivp(method='LSODA'), plain-Python RHS (model/ivp_reference.py), rtol = "
        f"{args.rtol:g}, per-state atol")
    if window is not None:
        out(f"   window: the first {window:g} s of each scenario (inputs of the full scenario; the kernel's "
            "result is cut at the same time)")
    out(f"    {'case':<28}{'window s':>9}{'LSODA s':>9}{'RTF':>8}{'nfev':>9}{'njev':>7}{'us/RHS':>8}"
        f"{'LSODA/kernel':>14}")
    ivp = {}
    for case, cfg in zip(cases, cfgs):
        t_end = case.duration_s if window is None else min(window, case.duration_s)
        runs = [integrate(cfg, case.scenario, t_end=t_end, rtol=args.rtol) for _ in range(1 if args.quick else 3)]
        r = runs[-1]
        wall = statistics.median(x.wall_s for x in runs)
        k_wall = base[case.id][1] * t_end / case.duration_s
        nfev = int(r.summary["nfev"])
        ivp[case.id] = (r, t_end)
        out(f"    {case.id:<28}{t_end:>9.1f}{wall:>9.3f}{t_end / wall:>7.1f}x{nfev:>9d}{int(r.summary['njev']):>7d}"
            f"{wall / nfev * 1e6:>8.1f}{wall / k_wall:>13.1f}x")
    out("    LSODA/kernel = LSODA wall time / compiled-kernel wall time for the same window (kernel time pro rata)")
    out("    nfev includes the finite-difference Jacobian columns (about 30 calls per njev)")
    out("    agreement tolerances: currents 2 %, E_vmax 5 %, E_vmean 0.01 percentage point, clocks 5 ms")

    for case, cfg in zip(cases, cfgs):
        r, t_end = ivp[case.id]
        k = truncate(base[case.id][0], t_end)
        amp = case.amplitude_mm_s
        a, b = paper_indexes(k, amp), paper_indexes(r, amp)
        out("")
        out(f"  {case.id}: paper indexes, kernel (dt = {dt:g} s) vs LSODA reference, first {t_end:g} s")
        rows = []
        for name in INDEXES:
            if name.startswith("t_"):
                d = None if (a[name] is None or b[name] is None) else abs(a[name] - b[name])
                bad = (a[name] is None) != (b[name] is None) or (d is not None and d > AGREE_CLOCK_S)
                rows.append((name, (fmt(a[name], 3), fmt(b[name], 3), "-" if d is None else f"{d * 1e3:.0f} ms")))
            elif name in AGREE_ABS:
                d = None if (a[name] is None or b[name] is None) else abs(a[name] - b[name])
                bad = (a[name] is None) != (b[name] is None) or (d is not None and d > AGREE_ABS[name])
                rows.append((name, (fmt(a[name]), fmt(b[name]), "-" if d is None else f"{d:.4f} pt")))
            else:
                d = rel_pct(a[name], b[name])
                bad = (a[name] is None) != (b[name] is None) or (d is not None and d > AGREE_PCT[name])
                rows.append((name, (fmt(a[name]), fmt(b[name]), "-" if d is None else f"{d:.2f} %")))
            ok &= not bad
            if bad:
                rows[-1] = (rows[-1][0], rows[-1][1][:2] + (rows[-1][1][2] + " FAIL",))
        index_table(rows, ("kernel", "LSODA", "difference"), out)
        n = min(len(k.t), len(r.t))
        for ch, unit in (("trim_speed_mm_s", "mm/s"), ("motor_current_A", "A"), ("noback_lower_torque_Nm", "N*m"),
                         ("nut_position_mm", "mm")):
            diff = k[ch][:n] - r[ch][:n]
            j = int(np.argmax(np.abs(diff)))
            out(f"    {ch:<24} max |diff| {abs(diff[j]):9.4f} {unit:<5} at t = {k.t[j]:6.3f} s, rms {np.sqrt(np.mean(diff ** 2)):8.4f}"
                f" (signal range {np.ptp(k[ch][:n]):8.3f})")
        same = [e[:2] for e in k.events] == [e[:2] for e in r.events]
        out(f"    ratchet switching events identical (time and kind, 1 ms samples): {'yes' if same else 'no'}")

    if not args.quick:
        out("")
        out("  E_vmax of the kernel at smaller steps (first-order convergence towards the LSODA value):")
        for case, cfg in zip(cases, cfgs):
            t_end = ivp[case.id][1]
            b = paper_indexes(ivp[case.id][0], case.amplitude_mm_s)["E_vmax_pct"]
            parts = []
            for div in (1, 2, 4, 8):
                res = base[case.id][0] if div == 1 else simulate(cfg, case.scenario, dt=dt / div, solver="fixed")
                a = paper_indexes(truncate(res, t_end), case.amplitude_mm_s)["E_vmax_pct"]
                parts.append(f"dt/{div}: {fmt(a, 3)} ({rel_pct(b, a):.2f} %)")
            out(f"    {case.id:<28} LSODA {fmt(b, 3)}; kernel " + ", ".join(parts))
        out("    the peak error sits at a contact transient (5.1: load-path backlash crossing; 5.2: pawl engagement"
            " at the reversal)")
        out("")
        out("  The reference's own regularisation (model/ivp_reference.py): largest index change against its defaults")
        variants = (("s_breakaway", 0.8), ("s_breakaway", 0.97), ("tau_project", 1e-5), ("p_layer", 1e-5),
                    ("w_eff_band", 0.002))
        for case in cases:
            cfg = case_config(case)
            r0, t_end = ivp[case.id]
            a = paper_indexes(r0, case.amplitude_mm_s)
            parts = []
            for key, val in variants:
                b = paper_indexes(integrate(cfg, case.scenario, t_end=t_end, rtol=args.rtol, **{key: val}),
                                  case.amplitude_mm_s)
                worst = max((rel_pct(a[n], b[n]) or 0.0) for n in AGREE_PCT)
                d_mean = abs((a["E_vmean_pct"] or 0.0) - (b["E_vmean_pct"] or 0.0))
                clocks = max((abs(a[n] - b[n]) for n in INDEXES if n.startswith("t_") and a[n] is not None
                              and b[n] is not None), default=0.0)
                same = all((a[n] is None) == (b[n] is None) for n in INDEXES)
                parts.append(f"{key}={val:g}: {worst:.3f} %, E_vmean {d_mean:.4f} pt, clocks {clocks * 1e3:.0f} ms"
                             + ("" if same else ", an event appears/disappears"))
            out(f"    {case.id}")
            for part in parts:
                out(f"      {part}")

    out("")
    out("4. Adaptive solver (model/adaptive.py, the default) and fixed-step kernel side by side (its verdict is")
    out("   part of this run's overall verdict and the exit status of --solvers)")
    ok = solver_section(repeats if args.quick else 3, out, ivp) and ok

    out("")
    out(f"overall: {'PASS' if ok else 'FAIL'}; benchmark wall time {time.perf_counter() - t_start:.0f} s")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
