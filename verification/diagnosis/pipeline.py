"""Measured data -> replay -> residuals -> candidate fits -> decision -> gain table.

``diagnose(measured, base)`` is the whole of ``verify diagnose`` except the reading and writing:

1. replay the record's inputs through ``base``; noise level from the residual's high-frequency
   content; every candidate's profile grid simulated in parallel; the AR noise model taken from
   the residual of the best grid point found;
2. step 1: every candidate alone (grid statistics, null distribution, blocked cross-validation,
   bounded robust refit with Jacobian intervals, signature);
3. step 2: the best accepted candidate plus each of the next best ones (pairs), fitted jointly,
   tested against replicates of the fitted single-effect model;
4. causes: the accepted ones; alternatives that the data do not tell apart are listed as ambiguous;
   step 3 re-tests each member of the final model against the others with the noise model of the
   final residual taken whole (slow noise included) and drops what no longer passes;
5. gain: baseline vs extended vs measured (fit %, NRMSE, held-out error on time blocks refitted
   without them, the paper's indexes).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from thsa_verify.model.params import Config

from thsa_verify.verification.diagnosis import decision as D
from thsa_verify.verification.diagnosis import residuals as R
from thsa_verify.verification.diagnosis.candidates import SENSOR, Candidate, candidates, grid_neighbours, merge
from thsa_verify.verification.diagnosis.data import Measured
from thsa_verify.verification.diagnosis.fitting import Engine, Fit, residual, sensor_basis
from thsa_verify.verification.diagnosis.noise import NoiseModel, coloured_model, white_model
from thsa_verify.verification.diagnosis.replay import FIT_CHANNELS, FIT_DT, REPORT_CHANNELS, configure, replay

PAIR_CANDIDATES = 6
REFINE_NFEV = 20
FOLD_NFEV = 8


@dataclass
class ModelState:
    """A fitted model: effect assignment, its free parameters and the sensor nuisance."""

    assign: dict = field(default_factory=dict)
    specs: list = field(default_factory=list)
    theta: list = field(default_factory=list)
    sensor: bool = False
    beta: list = field(default_factory=lambda: [0.0, 0.0])
    members: list = field(default_factory=list)  # candidate ids


@dataclass
class Diagnosis:
    measured: Measured
    base: Config
    noise: NoiseModel
    verdicts: list                # every Verdict of every step
    causes: list                  # accepted Verdicts, in order (ambiguous alternatives flagged)
    extended: ModelState
    gain: dict
    discrepancy: dict
    series: dict
    timing: dict


def _rng(seed: int, step: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([int(seed) & 0xFFFFFFFF, step, 7]))


def _candidate_points(c: Candidate, current: ModelState) -> list[dict]:
    if c.sensor:
        return [dict(current.assign)]
    return [merge(current.assign, g) for g in c.grid_points()]


def _whitened_parts(eng: Engine, noise: NoiseModel, assignment: dict, sensor: bool):
    Y = eng.problem.predict(assignment)
    m = noise.stack(Y)
    B = sensor_basis(noise, Y) if sensor else None
    return m, B


def _projected(e: np.ndarray, B):
    if B is None:
        return e, np.zeros(2)
    beta, *_ = np.linalg.lstsq(B, e, rcond=None)
    return e - B @ beta, beta


def _per_time(e: np.ndarray, n: int) -> np.ndarray:
    return np.sum(e.reshape(len(FIT_CHANNELS), n) ** 2, axis=0)


def evaluate_step(eng: Engine, noise: NoiseModel, current: ModelState, cands: list[Candidate], step: int,
                  seed: int, wins: dict, n_rep: int) -> list[D.Verdict]:
    P = eng.problem
    n = P.n
    N = n * len(FIT_CHANNELS)
    z = noise.stack(P.meas)
    blocks = D.block_ids(n, len(FIT_CHANNELS), P.measured.dt)
    m0, B0 = _whitened_parts(eng, noise, current.assign, current.sensor)
    e0_raw = z - m0
    e0, beta0 = _projected(e0_raw, B0)
    ssr0 = float(e0 @ e0)
    m0hat = z - e0
    Q0 = D.orthonormal(B0) if B0 is not None else None
    points = {c.id: _candidate_points(c, current) for c in cands}
    eng.predict_many([a for c in cands for a in points[c.id] if not c.sensor])
    pending = []
    for c in cands:
        sensor = current.sensor or c.sensor
        d, Q, ssr, e_raw, Bs = [], [] if sensor else None, [], [], []
        for a in points[c.id]:
            m, B = _whitened_parts(eng, noise, a, sensor)
            e, _ = _projected(z - m, B)
            ssr.append(float(e @ e))
            d.append(m - m0hat)
            e_raw.append(z - m)
            Bs.append(B)
            if sensor:
                Q.append(D.orthonormal(B))
        gs = D.GridStats(np.array(d), Q, Q0, np.array(ssr), ssr0)
        dbic_grid = max(ssr0 - float(np.min(gs.ssr)), 0.0) - c.n_params * math.log(N)
        cv = D.cv_gain(e0_raw, B0, e_raw, Bs, blocks)
        specs = list(current.specs) + list(c.params)
        if c.params:
            own = grid_neighbours(points[c.id], gs.ssr, list(c.params), ssr0=ssr0)
            starts = [list(current.theta) + s for s in own]
        else:
            starts = [list(current.theta)]
        pending.append([c, sensor, specs, starts, gs, None, dbic_grid, cv])
        del d, e_raw, Bs, Q
    nulls = D.null_statistics([p[4] for p in pending], [p[0].n_params for p in pending], N, _rng(seed, step), n_rep)
    for p, null in zip(pending, nulls):
        p[5] = D.threshold(null, len(cands))
        p[4].d = None  # the grid's predictions are no longer needed
    # Refine only what can still be accepted (the grid's BIC test decides): elsewhere the best grid
    # point is reported as it is, with the grid's cross-validation.
    todo = [i for i, (c, _s, _sp, _st, _g, thr, dbic_grid, cv) in enumerate(pending)
            if dbic_grid > max(thr, 0.0)]
    tasks = [(noise, pending[i][2], {}, pending[i][1], pending[i][3], None, REFINE_NFEV, True) for i in todo]
    refined = dict(zip(todo, eng.refine_many(tasks)))
    # Blocked cross-validation of the refined fits: refit on the other folds from the full-record
    # optimum, error on the held-out fold (the grid's per-fold choice is erratic in narrow valleys).
    cv_tasks = [(noise, pending[i][2], pending[i][1], refined[i][0].theta, blocks != j, FOLD_NFEV)
                for i in todo for j in range(D.N_FOLDS)]
    held = eng.cv_many(cv_tasks) if cv_tasks else []
    held0 = sum(D.base_heldout(e0_raw, B0, blocks))
    cv_refined = {i: (1.0 - sum(held[k * D.N_FOLDS:(k + 1) * D.N_FOLDS]) / held0 if held0 > 0 else 0.0)
                  for k, i in enumerate(todo)}
    verdicts = []
    for i, (c, sensor, specs, starts, gs, thr, dbic_grid, cv) in enumerate(pending):
        if i in refined:
            fit, cov, _J = refined[i]
            cv = cv_refined[i]
        else:
            k = int(np.argmin(gs.ssr))
            a = points[c.id][k]
            e, beta = residual(P, noise, a, sensor, None, z)
            theta = [a[p.effect][p.name] for p in specs]
            fit = Fit(theta, float(e @ e), list(map(float, beta)), 0, a)
            kk = len(specs) + (2 if sensor else 0)
            cov = np.full((kk, kk), np.inf)
        # unrefined (no gain on the grid): the grid's verdict stands, the current model being one of its points
        dbic = ssr0 - fit.ssr - c.n_params * math.log(N) if i in refined else dbic_grid
        e_fit, _ = residual(P, noise, fit.assignment, sensor, None, z)
        improvement = _per_time(e0, n) - _per_time(e_fit, n)
        sig = D.signature_match(improvement, wins, c.signature)
        own_idx = [j for j, p in enumerate(specs) if p.effect == c.id]
        if c.sensor:
            ivals = D.sensor_intervals(fit.beta, cov)
            params = {"gain": round(1.0 + fit.beta[0], 6), "offset_A": round(fit.beta[1], 6)}
        else:
            all_iv = D.intervals(specs, fit.theta, cov)
            ivals = {specs[j].name: all_iv[specs[j].name] for j in own_idx}
            params = {specs[j].name: float(fit.theta[j]) for j in own_idx}
        away, excl, reasons = D.parameter_checks(c, specs, fit.theta, ivals)
        v = D.Verdict(candidate=c, step=step, delta_bic=float(dbic), delta_bic_grid=float(dbic_grid),
                      null_threshold=float(thr), cv_gain=float(cv), parameters=params, intervals=ivals,
                      away_from_bounds=away, excludes_no_effect=excl, signature=sig, reasons=reasons,
                      fit=(fit, cov, sensor), specs=specs)
        verdicts.append(v)
    return verdicts


def _state_from(v: D.Verdict, members: list[str]) -> ModelState:
    fit, _cov, sensor = v.fit
    return ModelState(assign=dict(fit.assignment), specs=list(v.specs), theta=list(fit.theta), sensor=sensor,
                      beta=list(fit.beta), members=members)


def select(eng: Engine, noise: NoiseModel, cands: list[Candidate], seed: int, wins: dict, n_rep: int):
    v1 = evaluate_step(eng, noise, ModelState(), cands, 1, seed, wins, n_rep)
    verdicts = list(v1)
    acc = sorted([v for v in v1 if v.accepted], key=lambda v: -v.delta_bic)
    if not acc:
        return verdicts, [], ModelState(), noise
    best = acc[0]
    state = _state_from(best, [best.candidate.id])
    causes = [best]
    # The refined best fit leaves less systematic error than the grid point the noise was first taken
    # from: its residual gives the noise model of the pair step and of the gain table.
    noise = coloured_model(eng.problem.meas - _state_outputs(eng, state), eng.problem.meas, eng.problem.measured.dt)
    # Pairs: the best one with each other candidate that gained on its grid alone, accepted alone or
    # not (a second effect can fail alone while the first one's error dominates the residual; and its
    # rank alone says little: a candidate that mimics the first one ranks high and adds nothing).
    ranked = sorted([v for v in v1 if v is not best and v.delta_bic_grid > 0], key=lambda v: -v.delta_bic_grid)
    rest = [v.candidate for v in ranked[:PAIR_CANDIDATES]]
    second = []
    if rest:
        v2 = evaluate_step(eng, noise, state, rest, 2, seed, wins, n_rep)
        verdicts.extend(v2)
        second = sorted([v for v in v2 if v.accepted], key=lambda v: -v.delta_bic)
    if second:
        top = second[0]
        fit, _cov, _s = top.fit
        # the first cause's parameters as refitted jointly with the second
        own = [j for j, p in enumerate(top.specs) if p.effect == best.candidate.id]
        if own:
            best.parameters = {top.specs[j].name: float(fit.theta[j]) for j in own}
            all_iv = D.intervals(top.specs, fit.theta, top.fit[1])
            best.intervals = {top.specs[j].name: all_iv[top.specs[j].name] for j in own}
        elif best.candidate.sensor:
            best.parameters = {"gain": round(1.0 + fit.beta[0], 6), "offset_A": round(fit.beta[1], 6)}
            best.intervals = D.sensor_intervals(fit.beta, top.fit[1])
        causes.append(top)
        state = _state_from(top, [best.candidate.id, top.candidate.id])
        for other in second[1:]:
            if not D.told_apart(top, other):
                top.ambiguous_with.append(other.candidate.id)
                other.ambiguous_with.append(top.candidate.id)
                causes.append(other)
    else:
        for other in acc[1:]:
            if not D.told_apart(best, other):
                best.ambiguous_with.append(other.candidate.id)
                other.ambiguous_with.append(best.candidate.id)
                causes.append(other)
    return verdicts, causes, state, noise


def _without(state: ModelState, effect: str) -> ModelState:
    """The model less one member, the others at their fitted values."""
    if effect == SENSOR:
        return ModelState(dict(state.assign), list(state.specs), list(state.theta), False, [0.0, 0.0],
                          [m for m in state.members if m != effect])
    keep = [j for j, p in enumerate(state.specs) if p.effect != effect]
    return ModelState({e: v for e, v in state.assign.items() if e != effect}, [state.specs[j] for j in keep],
                      [state.theta[j] for j in keep], state.sensor, list(state.beta),
                      [m for m in state.members if m != effect])


def confirm(eng: Engine, cands: list[Candidate], causes: list, state: ModelState, seed: int, wins: dict, n_rep: int):
    """Re-test each member of the final model against the others, with the noise model of the final
    residual taken whole (no high-pass): if the model is right that residual is the noise, slow part
    included, so the tests are honest; a member that no longer passes is dropped."""
    noise = coloured_model(eng.problem.meas - _state_outputs(eng, state), eng.problem.meas,
                           eng.problem.measured.dt, high_pass_first=False)
    by_id = {c.id: c for c in cands}
    checks = []
    for member in list(state.members):
        rest = _without(state, member)
        v = evaluate_step(eng, noise, rest, [by_id[member]], 3, seed, wins, n_rep)[0]
        checks.append(v)
        for c in causes:
            if c.candidate.id == member:
                c.confirmation = v
        if not v.accepted:
            state = rest
    kept = set(state.members)
    causes = [c for c in causes if c.candidate.id in kept or
              (c.ambiguous_with and any(a in kept for a in c.ambiguous_with))]
    for c in causes:
        c.ambiguous_with = [a for a in c.ambiguous_with if a in kept or any(x.candidate.id == a for x in causes)]
    return checks, causes, state, noise


def _state_outputs(eng: Engine, state: ModelState) -> np.ndarray:
    Y = eng.problem.predict(state.assign).copy()
    if state.sensor:
        i = FIT_CHANNELS.index("motor_current_A")
        Y[i] = Y[i] * (1.0 + state.beta[0]) + state.beta[1]
    return Y


def _prediction(eng: Engine, state: ModelState, channels) -> tuple[dict, object]:
    P = eng.problem
    rep = replay(configure(P.base, state.assign), P.measured, P.scenario, P.dt, channels=channels)
    out = dict(rep.outputs)
    if state.sensor:
        out["motor_current_A"] = out["motor_current_A"] * (1.0 + state.beta[0]) + state.beta[1]
    return out, rep.result


def _heldout(eng: Engine, noise: NoiseModel, state: ModelState | None) -> dict:
    """Held-out error over time blocks; the extended model is refitted without each block."""
    P = eng.problem
    n = P.n
    folds = D.N_FOLDS
    tb = D.block_ids(n, 1, P.measured.dt)
    preds = []
    if state is None or (not state.specs and not state.sensor):
        Y = P.predict(state.assign if state else {})
        preds = [Y] * folds
    else:
        stacked = D.block_ids(n, len(FIT_CHANNELS), P.measured.dt)
        tasks = [(noise, state.specs, {}, state.sensor, [list(state.theta)], stacked != j, FOLD_NFEV, False)
                 for j in range(folds)]
        fits = eng.refine_many(tasks)
        for fit, _cov, _J in fits:
            Y = P.predict(fit.assignment).copy()
            if state.sensor:
                i = FIT_CHANNELS.index("motor_current_A")
                Y[i] = Y[i] * (1.0 + fit.beta[0]) + fit.beta[1]
            preds.append(Y)
    err = np.zeros_like(P.meas)
    for j in range(folds):
        m = tb == j
        err[:, m] = P.meas[:, m] - preds[j][:, m]
    rmse = {ch: float(np.sqrt(np.mean(err[i] ** 2))) for i, ch in enumerate(FIT_CHANNELS)}
    norm = math.sqrt(np.mean([(rmse[ch] / noise.marginal_sigma(ch)) ** 2 for ch in FIT_CHANNELS]))
    return {"heldout_rmse": {ch: round(v, 6) for ch, v in rmse.items()}, "heldout_error": round(norm, 4)}


def _gain_entry(meas: Measured, pred: dict, result, noise, held: dict, amplitude: float) -> dict:
    chans = {}
    for ch in FIT_CHANNELS + REPORT_CHANNELS:
        if meas.has(ch) and ch in pred:
            chans[ch] = R.channel_errors(meas[ch], pred[ch], meas.t, ch in R.BINARY_CHANNELS)
    return {"channels": chans, **held, "indexes": R.indexes(result, amplitude)}


def diagnose(measured: Measured, base: Config, effects: list[str] | None = None, seed: int = 0,
             jobs: int | None = None, dt: float = FIT_DT, n_rep: int = D.N_REPLICATES) -> Diagnosis:
    t_start = time.perf_counter()
    cands = candidates(base, effects)
    wins = R.windows(measured)
    amp = max(float(np.max(np.abs(measured["speed_cmd_mm_s"]))), 1e-9)
    with Engine(measured, base, dt, jobs) as eng:
        P = eng.problem
        Y0 = P.predict({})
        white = white_model(P.meas - Y0, P.meas)
        # Noise model: from the residual of the best grid point of any candidate (white weights to choose it).
        all_pts = [a for c in cands for a in c.grid_points()]
        eng.predict_many(all_pts)
        t_grid = time.perf_counter()
        z = white.stack(P.meas)
        best_res, best_ssr = P.meas - Y0, math.inf
        for a in [{}] + all_pts:
            for sensor in ((False, True) if (not a and any(c.sensor for c in cands)) else (False,)):
                e, _beta = residual(P, white, a, sensor, None, z)
                s = float(e @ e)
                if s < best_ssr:
                    Y = P.predict(a).copy()
                    if sensor:
                        i = FIT_CHANNELS.index("motor_current_A")
                        Y[i] += _beta[0] * Y[i] + _beta[1]
                    best_ssr, best_res = s, P.meas - Y
        noise = coloured_model(best_res, P.meas, measured.dt)
        verdicts, causes, state, noise = select(eng, noise, cands, seed, wins, n_rep)
        if causes:
            checks, causes, state, noise = confirm(eng, cands, causes, state, seed, wins, n_rep)
            verdicts.extend(checks)
        t_sel = time.perf_counter()
        all_ch = FIT_CHANNELS + REPORT_CHANNELS
        base_pred, base_res = _prediction(eng, ModelState(), all_ch)
        ext_pred, ext_res = _prediction(eng, state, all_ch)
        held_base = _heldout(eng, noise, None)
        held_ext = _heldout(eng, noise, state) if causes else held_base
        n_sims = P.n_sims
    has_ratchets = measured.has("ratchet_lower_blocked") and measured.has("ratchet_upper_blocked")
    gain = {
        "baseline": _gain_entry(measured, base_pred, base_res, noise, held_base, amp),
        "extended": _gain_entry(measured, ext_pred, ext_res, noise, held_ext, amp),
        "measured": {"indexes": R.indexes(R.RecordView(measured), amp, has_ratchets)},
    }
    b, x = gain["baseline"]["heldout_error"], gain["extended"]["heldout_error"]
    gain["extended"]["heldout_reduction_pct"] = round(100.0 * (1.0 - x / b), 2) if b > 0 else 0.0
    gain["extended"]["effects"] = {e: dict(v) for e, v in state.assign.items()}
    if state.sensor:
        gain["extended"]["current_sensor"] = {"gain": round(1 + state.beta[0], 6), "offset_A": round(state.beta[1], 6)}
    res_base = {ch: measured[ch] - base_pred[ch] for ch in FIT_CHANNELS}
    res_ext = {ch: measured[ch] - ext_pred[ch] for ch in FIT_CHANNELS}
    dec = max(1, int(round(0.002 / measured.dt)))
    discrepancy = {
        "channels": gain["baseline"]["channels"],
        "signature": {ch: R.signature((res_base[ch] / noise.marginal_sigma(ch)) ** 2, wins) for ch in FIT_CHANNELS},
        "signature_extended": {ch: R.signature((res_ext[ch] / noise.marginal_sigma(ch)) ** 2, wins) for ch in FIT_CHANNELS},
        "whiteness": {ch: R.whiteness(res_base[ch], measured, dec) for ch in FIT_CHANNELS},
        "whiteness_extended": {ch: R.whiteness(res_ext[ch], measured, dec) for ch in FIT_CHANNELS},
        "concentration": _concentration(measured, res_base, noise),
        "noise": noise.as_dict(),
    }
    series = {"t": measured.t, "measured": {ch: measured[ch] for ch in FIT_CHANNELS + ("speed_cmd_mm_s", "load_force_N")},
              "baseline": base_pred, "extended": ext_pred}
    timing = {"wall_s": round(time.perf_counter() - t_start, 3), "grid_s": round(t_grid - t_start, 3),
              "selection_s": round(t_sel - t_grid, 3), "simulations": n_sims, "jobs": eng.jobs}
    return Diagnosis(measured, base, noise, verdicts, causes, state, gain, discrepancy, series, timing)


def _concentration(measured: Measured, res: dict, noise: NoiseModel, n_windows: int = 20) -> dict:
    """Where in time the residual concentrates: energy share of each of n equal time windows."""
    n = measured.t.size
    e = sum((res[ch] / noise.marginal_sigma(ch)) ** 2 for ch in FIT_CHANNELS)
    edges = np.linspace(0, n, n_windows + 1).astype(int)
    share = [float(np.sum(e[a:b])) / float(np.sum(e)) for a, b in zip(edges[:-1], edges[1:])]
    k = int(np.argmax(share))
    return {"window_s": round(float(measured.t[-1]) / n_windows, 4), "energy_share": [round(s, 4) for s in share],
            "peak_window_s": [round(float(measured.t[edges[k]]), 3), round(float(measured.t[edges[k + 1] - 1]), 3)],
            "peak_share": round(share[k], 4)}
