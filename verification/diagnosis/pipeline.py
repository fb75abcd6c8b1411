"""Measured data -> calibrate -> explain -> localise -> say what stays unexplained.

``diagnose(measured, base)`` is the whole of ``verify diagnose`` except the reading and writing:

0. replay the record's inputs through ``base`` (the file's model, as it is);
1. calibrate: the declared calibration parameters (calibration.py: efficiency, viscous losses,
   speed-loop tuning, disk-spring and gear-mesh damping, input delays; sensor gain, offset and drift solved in
   closed form within bounds) are fitted first, bounded, robust (soft-L1), from several starts; the
   noise model (AR, above a high-pass) comes from the calibrated residual;
2. explain, step 1: every structural candidate alone, fitted jointly with all the calibration
   parameters (grid profile with the calibration held, then a joint robust refit); tests: a
   misfit-scaled BIC gain against its null distribution, linearised blocked cross-validation,
   parameters away from bounds with an interval excluding "no effect", and its signature: the
   gain must lie in its own windows (a candidate whose gain lies elsewhere is SUSPECT); a candidate
   that passes the significance and parameter tests has its cross-validation folds re-fitted by
   simulation (and the reference too): that figure, not the linearised one, is its CV gate;
3. step 2: the best accepted candidate with each of the next ones (pairs), jointly;
4. step 3: each member of the final model re-tested against the others with the noise model of the
   final residual taken whole (slow noise included); a member that fails is dropped, and says why;
5. intervals of the final causes: each own parameter first moved to the lowest point of its profile
   (the other parameters re-fitted by chord iterations at each trial: the joint fits stop short in a
   contact's valley along the calibration); profile likelihood, the threshold scaled by the time-block
   sandwich (what a block bootstrap converges to), widened by the model-form allowance (the
   estimates' shift under a finer replay step (scaled to the whole step error: Richardson, first order),
   under each declared regularisation constant at value / factor and value * factor, and with each
   input delay held one record sample off its value, root sum of squares: a rig is not our numerics, and noise-sized
   intervals would not cover the bias that difference gives); calibration intervals from that sandwich,
   widened by the same allowance;
6. gain and verdict: held-out error (noise units) of the file model, the calibrated model and the
   extended one; "unexplained discrepancy" when the extended model's held-out error stays above
   the null-calibrated noise level, "no significant discrepancy" only when the file model's does not.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from thsa_verify.model.params import Config

from thsa_verify.verification.diagnosis import decision as D
from thsa_verify.verification.diagnosis import residuals as R
from thsa_verify.verification.diagnosis.calibration import CAL, Calibration, declared
from thsa_verify.verification.diagnosis.candidates import Candidate, ParamSpec, assignment_from, candidates, merge
from thsa_verify.verification.diagnosis.data import Measured
from thsa_verify.verification.diagnosis.fitting import Engine, Fit, apply_sensor, project, residual
from thsa_verify.verification.diagnosis.noise import NoiseModel, coloured_model, white_model
from thsa_verify.verification.diagnosis.sensor_intervals import sensor_sd
from thsa_verify.verification.diagnosis.replay import (FIT_CHANNELS, FIT_DT, DEFAULT_LOAD_BANDWIDTH_HZ, LOAD_BANDWIDTH_HZ,
                                                      REPORT_CHANNELS, configure,
                                                      delays_of, replay, scenario_for)
from thsa_verify.verification.errors import InputError, SimulationDiverged

PAIR_CANDIDATES = 2
CAL_STARTS = 2          # calibration multi-start: the file values and a spread point of the box (one per core)
CAL_NFEV = 6
POLISH_NFEV = 4         # Levenberg-Marquardt iterations of the calibration under the coloured noise model
JOINT_NFEV = 2         # Levenberg-Marquardt iterations of the current model at the start of each step
CONFIRM_NFEV = 2
FINAL_LM = 4
FINE_DT = 2e-5          # s: the solver's own step (model/parameters/full.yaml solver.dt)
# Held-out error (RMS over the noise's standard deviation, noise units; simulated fold refits) above which
# a discrepancy is significant. Re-derived after the fold refits became simulated for every held-out figure
# and CV gate: `python tools/diagnose_null_sweep.py --seeds 10 --duration 8` (our model, AR-coloured and
# correlated noise, nothing hidden; 2026-12-15, 7e0ce61): 0/10 named, held-out error 1.044-1.137, mean 1.091;
# drawn-rig nulls (tools/bench_diagnose_rig.py prints each null's figure; 12 s records, session 4) 1.0-1.25.
# 1.5 stays: 0.36 above the largest null, while a rig whose form differs (tests/rig/lumped.py, nothing
# hidden) sits at 4.3. (Those nulls replayed the load raw, before the mesh damping was calibrated; with the load
# low-passed, seed 10000's 20 drawn nulls gave 1.0-1.18: not re-derived, the limit only got further from them.)
NOISE_LEVEL_LIMIT = 1.5
PROFILE_STEPS = 12


@dataclass
class ModelState:
    """A fitted model: free parameters (calibration first, then the members' effect parameters)."""

    specs: list = field(default_factory=list)
    theta: list = field(default_factory=list)
    beta: dict = field(default_factory=dict)
    members: list = field(default_factory=list)  # structural candidate ids
    ssr: float = math.inf
    J: np.ndarray | None = None

    @property
    def assign(self) -> dict:
        return assignment_from(self.specs, self.theta)

    def values(self, group: str) -> dict:
        return {p.name: float(v) for p, v in zip(self.specs, self.theta) if p.effect == group}


@dataclass
class Diagnosis:
    measured: Measured
    base: Config
    calibration: Calibration
    noise: NoiseModel
    verdicts: list
    causes: list
    extended: ModelState
    calibrated: ModelState
    gain: dict
    discrepancy: dict
    series: dict
    timing: dict
    verdict: dict                 # headline, unexplained
    cal_table: list
    load_bw: float | None = DEFAULT_LOAD_BANDWIDTH_HZ   # Hz: the recorded load replayed low-passed there; None: raw


def _rng(seed: int, step: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([int(seed) & 0xFFFFFFFF, step, 7]))


def _per_time(e: np.ndarray, n: int) -> np.ndarray:
    return np.sum(e.reshape(len(FIT_CHANNELS), n) ** 2, axis=0)


def check_excitation(measured: Measured) -> None:
    """A record in which neither the command nor the load moves cannot tell any effect apart."""
    v, f = measured["speed_cmd_mm_s"], measured["load_force_N"]
    if float(np.ptp(v)) < 0.5 and float(np.ptp(f)) < 500.0:
        raise InputError(f"the record does not excite the actuator: speed command spans {np.ptp(v):.3g} mm/s and load "
                         f"{np.ptp(f):.3g} N (at least 0.5 mm/s or 500 N needed); a standstill record can only show "
                         f"sensor offsets (motor_current_A mean {float(np.mean(measured['motor_current_A'])):.3g} A)",
                         path=measured.path, field="speed_cmd_mm_s")


def _spread_starts(cal: Calibration, k: int) -> list[list[float]]:
    """The file values, then points spread over the box (fixed fractions: deterministic)."""
    fr = [(0.25, 0.75), (0.75, 0.25), (0.5, 0.5)]
    starts = [cal.start()]
    for s in range(k - 1):
        a, b = fr[s % len(fr)]
        starts.append([e.lo + (a if j % 2 == 0 else b) * (e.hi - e.lo) for j, e in enumerate(cal.fitted)])
    return starts


def calibrate(eng: Engine, noise: NoiseModel, cal: Calibration) -> ModelState:
    specs = cal.specs()
    if not specs:
        e, beta = residual(eng.problem, noise, {})
        return ModelState([], [], beta, [], float(e @ e), np.zeros((e.size, 0)))
    tasks = [(noise, specs, {}, [s], None, CAL_NFEV, False) for s in _spread_starts(cal, CAL_STARTS)]
    fits = [f for f, _J in eng.refine_many(tasks)]
    best = min(fits, key=lambda f: f.ssr)
    return ModelState(specs, list(best.theta), best.beta, [], best.ssr)


def polish(eng: Engine, noise: NoiseModel, state: ModelState, iters: int) -> ModelState:
    """Levenberg-Marquardt iterations on the Gaussian SSR (after the robust fits) and the Jacobian."""
    (fit, J), = eng.gn_many([(noise, state.specs, state.theta, iters)])
    return ModelState(list(state.specs), list(fit.theta), fit.beta, list(state.members), fit.ssr, J)


def _joint_specs(state: ModelState, c: Candidate):
    """The state's parameters less the calibration entry the candidate takes over (and their columns of
    the state's Jacobian)."""
    keep = [j for j, p in enumerate(state.specs) if not (p.effect == CAL and p.name == c.calibration_key)]
    J = state.J[:, keep] if state.J is not None else None
    return [state.specs[j] for j in keep], [state.theta[j] for j in keep], J


def evaluate_step(eng: Engine, noise: NoiseModel, current: ModelState, cands: list[Candidate], step: int,
                  seed: int, wins: dict, n_rep: int, nfev: int = JOINT_NFEV, starts: dict | None = None,
                  joint_starts: dict | None = None) -> list[D.Verdict]:
    """Every candidate fitted jointly with ``current`` and tested. ``starts`` {candidate id: [{param: value}]}
    adds points to a candidate's grid (the final re-test starts a member from its own fitted value: under
    the whole-residual noise model a contact valley can be narrower than the grid's spacing);
    ``joint_starts`` {candidate id: [assignment]} adds whole assignments (the candidate and every parameter
    of ``current``) as points, a candidate whose best point is one of them fitted from there, its other
    parameters too (the final re-test starts a member from the joint fit it comes from: on the calibration
    without it, which takes up part of it again, its own value alone can lie outside its valley)."""
    P = eng.problem
    n = P.n
    N = n * len(FIT_CHANNELS)
    z = noise.stack(P.meas)
    blocks = D.block_ids(n, len(FIT_CHANNELS), P.measured.dt)
    seg = D.segment_ids(n, len(FIT_CHANNELS), P.measured.dt)
    # the reference: the current model refitted a little further (with this noise model), and its
    # Jacobian; every candidate starts from it and re-fits it (linearised) at each of its own trials
    if current.J is None:   # (a state just fitted brings its Jacobian; a reduced one gets it here)
        current = polish(eng, noise, current, nfev)
    J0 = current.J
    e0, _b0 = residual(P, noise, current.assign, None, z)
    ssr0 = float(e0 @ e0)
    whole = joint_starts or {}
    points = {c.id: [merge(current.assign, g) for g in c.grid_points()]
              + [merge(current.assign, {c.id: dict(x)}) for x in (starts or {}).get(c.id, [])]
              + list(whole.get(c.id, [])) for c in cands}
    eng.predict_many([a for c in cands for a in points[c.id]])
    grids, tasks = [], []
    for c in cands:
        specs, theta0, Jc = _joint_specs(current, c)
        first_whole = len(points[c.id]) - len(whole.get(c.id, []))
        ssr, d = [], []
        for i, a in enumerate(points[c.id]):
            e, _ = residual(P, noise, a, None, z)
            if i < first_whole and Jc.shape[1]:
                r = e + Jc @ D.gn_step(Jc, e)   # the current parameters re-fitted (linear)
            else:
                r = e                          # (a whole assignment is a joint fit already)
            ssr.append(float(r @ r))
            d.append(e0 - e)          # change of the model's (sensor-corrected) whitened prediction
        ssr = np.array(ssr) if ssr else np.array([ssr0])
        grids.append(D.GridStats(np.array(d) if d else np.zeros((1, N)), None, None, ssr, ssr0))
        k = int(np.argmin(ssr))
        own = [points[c.id][k][c.id][p.name] for p in c.params] if points[c.id] else [0.5 * (p.lo + p.hi) for p in c.params]
        if points[c.id] and k >= first_whole:
            # started in full from the joint fit: its other parameters are its own, not re-fitted on the
            # Jacobian of ``current`` (taken elsewhere); the candidate's fit ends in its joint step
            theta0 = [points[c.id][k][p.effect][p.name] for p in specs]
            Jc = np.zeros_like(Jc)
        gate = ssr0 - 2.0 * c.n_params * math.log(N)   # not even a BIC gain: no Jacobian, no joint step
        tasks.append((noise, specs, theta0, Jc, list(c.params), own, gate))
    # the reference gets the same final joint step as every candidate (none of its own parameters)
    fits = eng.candidates_many(tasks + [(noise, current.specs, current.theta, J0, [], [], None)])
    ref_fit, ref_J = fits.pop()
    e0, _b0 = residual(P, noise, ref_fit.assignment, None, z)
    ssr0 = float(e0 @ e0)
    held0 = float(np.sum(D.linear_cv(e0, ref_J, blocks)))
    for gs in grids:
        gs.ssr0 = ssr0
    nulls = D.null_statistics(grids, [c.n_params for c in cands], N, _rng(seed, step), n_rep)
    verdicts = []
    for c, gs, null, task, (fit, J) in zip(cands, grids, nulls, tasks, fits):
        specs = list(task[1]) + list(c.params)
        thr = D.threshold(null, len(cands))
        e_fit, _ = residual(P, noise, fit.assignment, None, z)
        ssr_k = float(e_fit @ e_fit)
        disp = max(1.0, ssr_k / N)   # misfit left after the fit (1 = noise level): scales the evidence
        dbic = (ssr0 - ssr_k) / disp - c.n_params * math.log(N)
        dbic_grid = (ssr0 - float(np.min(gs.ssr))) / disp - c.n_params * math.log(N)
        if J is None:  # gated: the line search found no gain (see fitting.fit_candidate)
            J = np.zeros((N, len(specs)))
            heldk = held0
        else:
            heldk = float(np.sum(D.linear_cv(e_fit, J, blocks)))
        cv = 1.0 - heldk / held0 if held0 > 0 else 0.0
        improvement = _per_time(e0, n) - _per_time(e_fit, n)
        sig = D.signature_match(improvement, wins, c.signature)
        own_idx = [j for j, p in enumerate(specs) if p.effect == c.id]
        naive, sand = D.block_sandwich(J, e_fit, seg)
        ivals = {}
        for j in own_idx:
            sd = math.sqrt(max(sand[j, j], naive[j, j], 0.0)) if np.isfinite(sand[j, j]) else math.inf
            ivals[specs[j].name] = [fit.theta[j] - D.Z95 * sd, fit.theta[j] + D.Z95 * sd]
        params = {specs[j].name: float(fit.theta[j]) for j in own_idx}
        away, excl, reasons = D.parameter_checks(c, specs, fit.theta, ivals)
        v = D.Verdict(candidate=c, step=step, delta_bic=float(dbic), delta_bic_grid=float(dbic_grid),
                      null_threshold=float(thr), cv_gain=float(cv), parameters=params, intervals=ivals,
                      away_from_bounds=away, excludes_no_effect=excl, signature=sig, reasons=reasons,
                      fit=(fit, J), specs=specs, dispersion=round(disp, 4))
        verdicts.append(v)
    # Every candidate that passes the significance and parameter tests has its cross-validation decided by
    # simulated fold refits (fitting.simulated_cv), and so does the reference it is compared with: the
    # linear prediction of a fold's refit fails where a parameter acts only inside one event of the record,
    # in either direction, so the linearised figure is no gate at all for these (it stays only on
    # candidates the other tests already reject). One gate for all: the accepted and the suspect verdicts
    # rest on the same simulated figure, whatever the linearised one said.
    recheck = [v for v in verdicts if v.fit[1] is not None and v.significant and v.away_from_bounds
               and v.excludes_no_effect]
    if recheck:
        tasks = [(noise, current.specs, ref_fit.theta, ref_J, blocks, D.N_FOLDS, D.CV_DAMPING)]
        tasks += [(noise, v.specs, v.fit[0].theta, v.fit[1], blocks, D.N_FOLDS, D.CV_DAMPING) for v in recheck]
        ref_cv, *cand_cv = eng.simulated_cv_many(tasks)
        h0 = float(np.sum(ref_cv))
        for v, folds in zip(recheck, cand_cv):
            v.cv_linear = v.cv_gain
            v.cv_gain = float(1.0 - float(np.sum(folds)) / h0) if h0 > 0 else 0.0
            v.cv_method = "simulated"
    return verdicts


def _state_from(v: D.Verdict, members: list[str]) -> ModelState:
    fit, J = v.fit
    return ModelState(list(v.specs), list(fit.theta), fit.beta, members, fit.ssr, J)


def select(eng, noise, cands, state0, seed, wins, n_rep, starts=None, joint_starts=None):
    v1 = evaluate_step(eng, noise, state0, cands, 1, seed, wins, n_rep, starts=starts, joint_starts=joint_starts)
    verdicts = list(v1)
    acc = sorted([v for v in v1 if v.accepted], key=lambda v: -v.delta_bic)
    if not acc:
        return verdicts, [], state0
    best = acc[0]
    state = _state_from(best, [best.candidate.id])
    causes = [best]
    # pairs: the best one with each other candidate that was significant alone (a second effect of a size
    # that matters shows alone too once the calibration has taken up the rig's own differences)
    ranked = sorted([v for v in v1 if v is not best and v.significant], key=lambda v: -v.delta_bic)
    rest = [v.candidate for v in ranked[:PAIR_CANDIDATES]]
    second = []
    if rest:
        v2 = evaluate_step(eng, noise, state, rest, 2, seed, wins, n_rep)
        verdicts.extend(v2)
        second = sorted([v for v in v2 if v.accepted], key=lambda v: -v.delta_bic)
    if second:
        top = second[0]
        causes.append(top)
        state = _state_from(top, [best.candidate.id, top.candidate.id])
    for other in acc[1:]:
        if other.candidate.id in state.members:
            continue
        if not D.told_apart(best, other):
            best.ambiguous_with.append(other.candidate.id)
            other.ambiguous_with.append(best.candidate.id)
            causes.append(other)
        else:   # accepted alone, not named: say why
            paired = next((w for w in verdicts if w.step == 2 and w.candidate.id == other.candidate.id), None)
            if paired is None:
                why = f"was not among the {PAIR_CANDIDATES} strongest tried alongside it"
            elif paired.accepted:
                why = "was accepted alongside it, but a stronger second cause was kept"
            else:
                why = f"was not accepted alongside it ({'; '.join(paired.failed_tests()[:2])})"
            other.dropped_because = (f"not named: {best.candidate.id} explains the record clearly better (BIC gain "
                                     f"{best.delta_bic:.1f} against {other.delta_bic:.1f}), and it {why}")
    return verdicts, causes, state


RESCUE_CANDIDATES = 2   # near misses and collapsed candidates refined and started again when the selection names nothing


def near_misses(verdicts: list) -> list:
    """Step-1 candidates that pass every test but the cross-validation: significant, in their own signature
    windows, away from their bounds and excluding the no-effect value. Their fit may have stopped in a
    local minimum the calibration shares with them (a drawn rig's load-path backlash of 0.518 mm fitted at
    0.084 mm, its held-out figure then worse than none), which refine_selected's starts and ladder leave;
    they were given only to the selected cause. The best RESCUE_CANDIDATES by BIC gain."""
    out = [v for v in verdicts if v.step == 1 and not v.accepted and v.significant and v.away_from_bounds
           and v.excludes_no_effect and v.signature.get("matches", False) and v.fit[1] is not None]
    return sorted(out, key=lambda v: -v.delta_bic)[:RESCUE_CANDIDATES]


def collapsed(verdicts: list) -> list:
    """Step-1 candidates significant and in their own signature windows whose own parameter ended at the edge of
    its range, at or next to the no-effect value: the calibration fitted without them took up part of their
    effect (a drawn rig's 0.372 mm load-path backlash, its disk damping fitted at 2.1e4 N s/m for the rig's 1.3e5,
    the backlash then fitted at 0.0085 mm with a BIC gain of 479 but a held-out loss), and the linearised joint
    steps from there do not leave that basin. refine_selected's ladder spans x0.5-2 of the collapsed value: it
    needs a start in the effect's own range (grid_profile). The best RESCUE_CANDIDATES by BIC gain."""
    out = [v for v in verdicts if v.step == 1 and not v.accepted and v.significant and not v.away_from_bounds
           and v.signature.get("matches", False) and v.fit[1] is not None and _at_neutral(v)
           and v.delta_bic > COLLAPSE_MIN_BIC]
    return sorted(out, key=lambda v: -v.delta_bic)[:RESCUE_CANDIDATES]


COLLAPSE_SHARE = 0.05   # of its range: an effect's size fitted this close to its no-effect value has collapsed
# A collapsed candidate's gain comes mostly from its joint calibration step, so a small one is what every record
# shows (seed 10000's null record 9: gear backlash 6.4 at 0.0036 deg, in its own windows), and the restart costs
# a null record 20-40 s a candidate (two processes, GRID_PROFILE_STARTS); the collapsed load-path backlash above
# gained 479. 100: ten times the "very strong" evidence of a BIC difference of 10 (Kass and Raftery 1995).
COLLAPSE_MIN_BIC = 100.0


def _size_at_neutral(specs, values: dict, effect: str, share: float) -> bool:
    """``effect``'s first parameter (its size) in ``values`` within ``share`` of its range of the no-effect value."""
    p0 = next((p for p in specs if p.effect == effect), None)
    if p0 is None or p0.neutral is None or p0.name not in values:
        return False
    return abs(values[p0.name] - p0.neutral) <= share * p0.span


def _at_neutral(v: D.Verdict) -> bool:
    """The verdict's first own parameter (its size) fitted within COLLAPSE_SHARE of its range of the no-effect value."""
    return _size_at_neutral(v.specs, v.parameters, v.candidate.id, COLLAPSE_SHARE)


def still_collapsed(state: ModelState, effect: str) -> bool:
    """A collapsed candidate's restart in its own range (grid_profile) that ended at its no-effect value again,
    within decision.BOUND_MARGIN of its range (the margin within which a fit counts as at its bound; stricter
    than collapsed()'s COLLAPSE_SHARE, so that a small size the refinement's ladder can still grow, e.g. a 0.518 mm
    load-path backlash once fitted at 0.084 mm, 4 % of its range, goes on to be refined): started at every grid
    point of its range with the calibration fitted afresh, its best fit is the effect vanishing, so the record
    holds it at no size in its range and the rescue stops there. Also when no grid point's fit beat the collapsed
    one (grid_profile returns it). Seed 10300's null record 8: a Stribeck rise and a gear backlash collapsed at
    BIC gains > 100, back at mu_s = mu_c + 4e-6 and 0.013 deg after the restart; refining and selecting them
    again had cost 100 of the record's 234 s."""
    values = {p.name: float(t) for p, t in zip(state.specs, state.theta) if p.effect == effect}
    return _size_at_neutral(state.specs, values, effect, D.BOUND_MARGIN)


def rescues(verdicts: list) -> list:
    """The near misses and the collapsed candidates, the best RESCUE_CANDIDATES of them by BIC gain."""
    return sorted(near_misses(verdicts) + collapsed(verdicts), key=lambda v: -v.delta_bic)[:RESCUE_CANDIDATES]


def without_refitted(eng: Engine, noise: NoiseModel, refined: ModelState, effect: str) -> ModelState:
    """The model without ``effect``, its calibration fitted afresh (robust, CAL_NFEV iterations, as the first
    calibration) from the refined joint fit's, then polished: the no-effect hypothesis given the calibration
    basin the refinement found, so that a rescue is not credited with a calibration the model without it
    reaches too (a few LM steps from the refined calibration less the effect may not)."""
    rest = _without(refined, effect)
    fixed = {e: dict(v) for e, v in rest.assign.items() if e != CAL}
    free = [p for p in rest.specs if p.effect == CAL]
    if not free:
        return polish(eng, noise, rest, POLISH_NFEV)
    fit, _J = eng.refine_many([(noise, free, fixed, [[t for p, t in zip(rest.specs, rest.theta) if p.effect == CAL]],
                                None, CAL_NFEV, False)])[0]
    others = [(p, t) for p, t in zip(rest.specs, rest.theta) if p.effect != CAL]
    st = ModelState(free + [p for p, _ in others], list(fit.theta) + [t for _, t in others], fit.beta,
                    list(rest.members), fit.ssr)
    return polish(eng, noise, st, POLISH_NFEV)


GRID_PROFILE_STARTS = 1
# The calibration at each grid point of a collapsed candidate is fitted from the file's values only, not also
# from the spread point of the box as the ladder's is: the grid already spreads the starts over the effect's
# range, and each start is one robust calibration per point (seed 10300's null record 8: two collapsed
# candidates' restarts 111 s with two starts, 59 s with one; seed 10100 record 2's load-path backlash, the
# collapsed cause the restart exists for, is named from one start: the slow regression test).


def grid_profile(eng: Engine, noise: NoiseModel, cal: Calibration, sel: ModelState) -> ModelState:
    """A collapsed candidate (``sel``: its step-1 joint fit) restarted in its own range: its first parameter set to
    each point of its diagnosis grid (candidates.Candidate.grid_points' values) away from its bounds and from the
    no-effect value, the calibration fitted afresh at each (robust, from the file's values: GRID_PROFILE_STARTS),
    the best LADDER_REFITS refitted jointly; the lowest SSR of those and ``sel``. A result still at the no-effect
    value (still_collapsed) ends the candidate's rescue."""
    cal_specs = [p for p in sel.specs if p.effect == CAL]
    own = [(p, v) for p, v in zip(sel.specs, sel.theta) if p.effect != CAL]
    if not own or not cal_specs:
        return sel
    p0 = own[0][0]
    lo, hi = p0.lo + D.BOUND_MARGIN * p0.span, p0.hi - D.BOUND_MARGIN * p0.span
    values = sorted({float(x) for x in (p0.grid[::2] if len(own) == 1 and len(p0.grid) > 8 else p0.grid)
                     if lo <= x <= hi and not _past_neutral(p0, 0.5 * (lo + hi), x)})
    points = [[x] + [w for _q, w in own[1:]] for x in values]
    runs = _profile_runs(eng, noise, cal, cal_specs, own, points, GRID_PROFILE_STARTS)
    if not runs:
        return sel
    specs, (fit, J) = min(runs, key=lambda r: r[1][0].ssr)
    if fit.ssr >= sel.ssr:
        return sel
    return ModelState(list(specs), list(fit.theta), fit.beta, list(sel.members), fit.ssr, J)


def refine_selected(eng: Engine, noise: NoiseModel, cal: Calibration, robust: ModelState, sel: ModelState,
                    ladder_starts: int = CAL_STARTS) -> ModelState:
    """The selected model refined jointly (calibration and effects) before its final re-test.

    The calibration was fitted without the effect, and the selection moved it by linearised steps only:
    what it absorbed of the effect (delays, phase margin, efficiency against a clearance's delay) stays
    absorbed. The runs, the lowest SSR of which wins: Levenberg-Marquardt from the selection's values and from
    the robust calibration (before the Gaussian polish, which a structural error can pull into a
    compensating basin, e.g. efficiency against sensor gain) with the effects' values; and a ladder of each
    effect's size (x0.5 .. x2; none at or past the no-effect value), the calibration re-fitted in full at
    each point from its first ``ladder_starts`` own starts, the best two points refitted jointly
    (fitting.refit_from_start: the effect line-searched, then Levenberg-Marquardt on everything).

    A rescue (diagnose: a near miss or a collapsed candidate refined before its second selection) needs a
    calibration fitted with the effect in, not the effect's final value: its ladder fits from the file's
    values only (RESCUE_LADDER_STARTS).

    No restarts from the calibration's own starts with the effect line-searched there (d081688's cure for a
    pawl clearance whose calibration had taken up its delay, from before the ladder): the ladder re-fits the
    calibration in full from those starts. Logging every run's SSR (scratch) in 16 refinements, the
    restarts won none. Seed 10500's final refinements of records 1-6 (one per effect) and of its Stribeck
    records 16, 26, 36, 46: the gn starts won 3, the ladder 7; the restarts came closest on record 36
    (48 403 against the ladder's 48 372) and record 4 (52 577 against 52 573). The six rescue records'
    refinements (seed 1000 record 22, seed 10100 record 2, seed 10400 record 3; the rescue's and the
    final): the ladder won each rescue's, by up to 4x (82.7 k against the restarts' 322 k), and seed 1000's
    final one a gn start (64.1 k, restarts 85.2 k). The restarts cost seed 10500's record 46 (a Stribeck
    rise, the bench's dearest record) 17 s of its 177 s (tools/time_diagnose_stages.py, quiet machine)."""
    names = [q.name for q in robust.specs]
    alt = [robust.theta[names.index(p.name)] if p.effect == CAL and p.name in names else v
           for p, v in zip(sel.specs, sel.theta)]
    cal_specs = [p for p in sel.specs if p.effect == CAL]
    own = [(p, v) for p, v in zip(sel.specs, sel.theta) if p.effect != CAL]
    runs = [(sel.specs, r) for r in eng.gn_many([(noise, sel.specs, sel.theta, FINAL_LM), (noise, sel.specs, alt, FINAL_LM)])]
    runs += _ladder_runs(eng, noise, cal, cal_specs, own, ladder_starts)
    specs, (fit, J) = min(runs, key=lambda r: r[1][0].ssr)
    return ModelState(list(specs), list(fit.theta), fit.beta, list(sel.members), fit.ssr, J)


RESCUE_LADDER_STARTS = 1   # a rescue's ladder fits the calibration at each point from the file's values (refine_selected)


# Factors applied to each selected effect parameter for a nonlinear profile with the calibration re-fitted
# in full at every point (refine_selected): a contact effect can share a narrow valley with a delay and a
# damping (load-path backlash, disk-spring damping and load delay on a record with one load reversal:
# SSR 16.1 k at the rig's values, 26.1 k at the basin the linearised steps reach, 68-70 k along the way),
# which no local step from the absorbed basin crosses.
LADDER = (0.5, 0.7, 1.4, 2.0)
LADDER_REFITS = 2       # the best points of the ladder carried on to a joint refit
# The ladder moves each effect's first parameter only: its size (clearance, backlash, f_c, f_v, mu_s), the
# one that shares a valley with the calibration. A second parameter is a shape (the Stribeck speed omega_st,
# poorly identified: tools/bench_diagnose_rig.py does not score it); it is re-fitted at the joint refits of
# the ladder's best points. Laddering it too doubled the Stribeck diagnosis' dearest step: 200-230 s a 25 s
# record on bench seed 5000, against the 180 s target (the one-parameter effects: 107-178 s).
LADDER_PARAMETERS = 1


def _past_neutral(p, v: float, x: float) -> bool:
    """A ladder point at or beyond the parameter's no-effect value, seen from the estimate ``v``: the model
    without the effect (the calibration the selection started from) or the effect reversed (the Stribeck
    rise's x0.5 point of a mu_s below 2 mu_c: static friction at or below the kinetic). Neither is the
    effect at another size, which is what the ladder looks for."""
    if p.neutral is None:
        return False
    return (x - p.neutral) * (v - p.neutral) <= 0.0 or abs(x - p.neutral) <= D.BOUND_MARGIN * p.span


def _ladder_runs(eng: Engine, noise: NoiseModel, cal: Calibration, cal_specs: list, own: list,
                 n_starts: int = CAL_STARTS) -> list:
    """Each own parameter of the selected model set to LADDER multiples of its value (the others held),
    the calibration fitted afresh there (robust, from its own starts: calibrate()); the best points
    then refitted jointly (fitting.refit_from_start: own parameters line-searched, then
    Levenberg-Marquardt on everything). [(specs, (fit, J))]."""
    if not own or not cal_specs:
        return []
    points = []
    firsts = {}
    for k, (p, _v) in enumerate(own):
        firsts.setdefault(p.effect, []).append(k)
    laddered = {k for ks in firsts.values() for k in ks[:LADDER_PARAMETERS]}
    for k, (p, v) in enumerate(own):
        if k not in laddered:
            continue
        for f in LADDER:
            x = min(max(v * f, p.lo + D.BOUND_MARGIN * p.span), p.hi - D.BOUND_MARGIN * p.span)
            if abs(x - v) <= 1e-3 * p.span or _past_neutral(p, v, x):
                continue
            vals = [x if i == k else w for i, (_q, w) in enumerate(own)]
            points.append(vals)
    return _profile_runs(eng, noise, cal, cal_specs, own, points, n_starts)


def _profile_runs(eng: Engine, noise: NoiseModel, cal: Calibration, cal_specs: list, own: list, points: list,
                  n_starts: int = CAL_STARTS) -> list:
    """The own parameters held at each of ``points`` (lists in ``own``'s order), the calibration fitted afresh
    there from its first ``n_starts`` own starts, the best LADDER_REFITS points refitted jointly. [(specs, (fit, J))]."""
    own_specs = [p for p, _ in own]
    keys = [e.key for e in cal.fitted]
    starts = [[s[keys.index(p.name)] for p in cal_specs] for s in _spread_starts(cal, n_starts)]
    if not points:
        return []
    tasks = [(noise, cal_specs, assignment_from(own_specs, vals), starts, None, CAL_NFEV, False) for vals in points]
    fits = [f for f, _J in eng.refine_many(tasks)]
    best = sorted(range(len(points)), key=lambda i: fits[i].ssr)[:LADDER_REFITS]
    refits = [(noise, cal_specs, list(fits[i].theta), own_specs, points[i], FINAL_LM) for i in best]
    return [(cal_specs + own_specs, r) for r in eng.refit_many(refits)]


def _without(state: ModelState, effect: str) -> ModelState:
    keep = [j for j, p in enumerate(state.specs) if p.effect != effect]
    return ModelState([state.specs[j] for j in keep], [state.theta[j] for j in keep], dict(state.beta),
                      [m for m in state.members if m != effect], math.inf, None)


def confirm(eng, cands, causes, state, seed, wins, n_rep, state0: ModelState | None = None):
    """Re-test each member against the others with the noise model of the final residual taken whole.

    The member is fitted from the model without it and also started from the joint fit it comes from
    (evaluate_step's ``joint_starts``), which had the refinement's starts and ladder; the model without it
    is then given the calibration fitted without any effect (``state0``, from its own starts) where that
    is the better under this noise model (a lone member), so that a better calibration the refinement
    found is not credited to the member."""
    P = eng.problem
    Y = apply_sensor(P, P.predict(state.assign), state.beta)
    noise = coloured_model(P.meas - Y, P.meas, P.measured.dt, high_pass_first=False)
    z = noise.stack(P.meas)
    by_id = {c.id: c for c in cands}
    checks = []
    for member in list(state.members):
        rest = polish(eng, noise, _without(state, member), CONFIRM_NFEV)
        if state0 is not None and state.members == [member]:
            e0, _b = residual(P, noise, state0.assign, None, z)
            if float(e0 @ e0) < rest.ssr:
                alt = polish(eng, noise, state0, CONFIRM_NFEV)
                rest = alt if alt.ssr < rest.ssr else rest
        v = evaluate_step(eng, noise, rest, [by_id[member]], 3, seed, wins, n_rep, CONFIRM_NFEV,
                          starts={member: [state.values(member)]}, joint_starts={member: [state.assign]})[0]
        checks.append(v)
        for c in causes:
            if c.candidate.id == member:
                c.confirmation = v
        if not v.accepted:
            for c in causes:
                if c.candidate.id == member:
                    c.dropped_because = ("dropped at the final re-test (noise model of the final residual, slow part "
                                         "included): " + "; ".join(v.failed_tests()))
            state = rest
        else:
            # the re-test fitted the member from the model without it (linearised steps from a calibration
            # that then takes up part of it again): its fit is the test; the model keeps whichever of it and
            # the incoming joint fit is the better under this noise model
            kept_state = polish(eng, noise, state, 0)
            state = _state_from(v, state.members)
            if kept_state.ssr < state.ssr:
                state = kept_state
    kept = set(state.members)
    causes = [c for c in causes if c.candidate.id in kept or (c.ambiguous_with and any(a in kept for a in c.ambiguous_with))]
    return checks, causes, state, noise


# The profile scan, in sandwich standard deviations, in stages: a stage runs only on a side whose scan has not
# yet risen above the limit (the crossing lies near 2 for a well-determined parameter; the far stages serve
# profiles that stay flat: poorly determined parameters), and a side's last point is its bound. A profile that
# rises above the limit and falls again further out is not followed there (the scan to the bound did that).
PROFILE_STAGES = ((0.5, 1.0, 2.0, 3.0), (5.0, 8.0), (13.0, 25.0))
CENTRE_STEPS = (0.01, 0.02, 0.04, 0.08, 0.16)   # relative offsets of an own parameter searched for a lower profile
CENTRE_PASSES = 2       # a second search from the first one's point, if that was the outermost trial


def centre_on_profile(eng: Engine, noise: NoiseModel, state: ModelState, j: int) -> tuple[ModelState, bool]:
    """Parameter j moved to the lowest point of its profile (the others re-fitted by chord iterations at
    each trial, fitting.refit_others), if that is below the fit: the joint fits stop where a contact
    parameter's valley turns along the calibration (a drawn rig's load-path backlash: fitted 0.4419 mm,
    the profile 1367 lower at the rig's 0.4207). Trials at x0 (1 +- CENTRE_STEPS), then the midpoints
    next to the best; the state returned carries its Jacobian at the new point, and whether the best was
    the grid's outermost trial (the search then goes on from there)."""
    P = eng.problem
    z = noise.stack(P.meas)
    e, _ = residual(P, noise, state.assign, None, z)
    ssr0 = float(e @ e)
    p, x0 = state.specs[j], state.theta[j]
    scale = max(abs(x0), 0.05 * p.span)
    lo, hi = p.lo + D.BOUND_MARGIN * p.span, p.hi - D.BOUND_MARGIN * p.span
    fit = Fit(list(state.theta), ssr0, state.beta, 0, state.assign)
    sides = [[v for v in (x0 + sg * f * scale for f in CENTRE_STEPS) if lo < v < hi] for sg in (-1.0, 1.0)]
    sides = [vals for vals in sides if vals]
    pts = [(x0, ssr0, list(state.theta))]
    for vals, prof in zip(sides, eng.profile_many([(noise, state.specs, fit, state.J, j, vals) for vals in sides])):
        pts += [(v, s_, th) for v, (s_, th) in zip(vals, prof)]
    pts.sort(key=lambda q: q[0])
    k = min(range(len(pts)), key=lambda i: pts[i][1])
    if pts[k][1] < ssr0:   # then the midpoints next to the best trial, re-fitted from it
        mids = [0.5 * (pts[k][0] + pts[i][0]) for i in (k - 1, k + 1) if 0 <= i < len(pts)]
        fk = Fit(list(pts[k][2]), pts[k][1], state.beta, 0, assignment_from(state.specs, pts[k][2]))
        for v, prof in zip(mids, eng.profile_many([(noise, state.specs, fk, state.J, j, [v]) for v in mids])):
            pts.append((v, prof[0][0], prof[0][1]))
    best = min(pts, key=lambda q: q[1])
    if not best[1] < ssr0 - 1e-6 * ssr0:
        return state, False
    (f2, J2), = eng.gn_many([(noise, state.specs, best[2], 0)])
    outer = abs(best[0] - x0) >= 0.5 * (CENTRE_STEPS[-1] + CENTRE_STEPS[-2]) * scale
    return ModelState(list(state.specs), list(f2.theta), f2.beta, list(state.members), f2.ssr, J2), outer


def profile_interval(eng: Engine, noise: NoiseModel, state: ModelState, j: int) -> tuple[list[float], list | None]:
    """95 % profile-likelihood interval of parameter j: {v : p(v) <= min p + chi2_1(0.95) s^2 kappa}, p the
    SSR with the other parameters re-fitted by chord iterations (fitting.refit_others), s^2 the residual
    dispersion and kappa the time-block sandwich's variance inflation (>= 1); the scan runs out from the
    estimate in steps of the sandwich's standard deviation, to the parameter's bound.

    Returns the interval and, when the state's own value lies outside it (the profile found a point so
    far below the state, or the scan crossed the limit between that point and the state), the lowest
    point's full parameter vector (else None): the estimate must then move there (_profile_causes), or it
    would be reported outside its own interval."""
    P = eng.problem
    z = noise.stack(P.meas)
    e, _ = residual(P, noise, state.assign, None, z)
    ssr0 = float(e @ e)
    N, k = e.size, len(state.specs)
    s2 = max(ssr0 / max(N - k, 1), 1.0)
    seg = D.segment_ids(P.n, len(FIT_CHANNELS), P.measured.dt)
    naive, sand = D.block_sandwich(state.J, e, seg)
    kappa = max(1.0, float(sand[j, j] / naive[j, j])) if naive[j, j] > 0 and np.isfinite(sand[j, j]) else 1.0
    limit = D.Z95 ** 2 * s2 * kappa
    p = state.specs[j]
    x0 = state.theta[j]
    sd = math.sqrt(max(sand[j, j], naive[j, j])) if np.isfinite(sand[j, j]) else 0.1 * p.span
    sd = min(max(sd, 1e-4 * p.span), 0.5 * p.span)
    fit = Fit(list(state.theta), ssr0, state.beta, 0, state.assign)
    thetas = {x0: list(state.theta)}
    pts = [(x0, ssr0)]
    open_sides = (-1.0, 1.0)      # both sides of a stage at once (one task each)
    for stage, factors in enumerate(PROFILE_STAGES):
        ends = []
        for sign in open_sides:
            edge = p.lo if sign < 0 else p.hi
            vals = [v for v in (x0 + sign * sd * f for f in factors) if (v > p.lo if sign < 0 else v < p.hi)]
            if (stage == len(PROFILE_STAGES) - 1 or len(vals) < len(factors)) and edge != x0:
                vals.append(edge)     # a side's scan ends at its bound
            if vals:
                ends.append((sign, vals))
        prof = eng.profile_many([(noise, state.specs, fit, state.J, j, vals) for _s, vals in ends])
        ssr_at = {}
        for (_s, vals), side in zip(ends, prof):
            for v, (ssr_v, theta_v) in zip(vals, side):
                pts.append((v, ssr_v))
                thetas[v] = list(theta_v)
                ssr_at[v] = ssr_v
        low = min(q[1] for q in pts)
        open_sides = tuple(sign for sign, vals in ends
                           if vals[-1] not in (p.lo, p.hi) and ssr_at[vals[-1]] - low <= limit)
        if not open_sides:
            break
    pts.sort()
    ssr_min = min(q[1] for q in pts)
    k = min(range(len(pts)), key=lambda i: pts[i][1])
    out = []
    for step, edge in ((-1, p.lo), (1, p.hi)):   # out from the lowest point to the first crossing of the limit
        lim, i = edge, k
        while 0 <= i + step < len(pts):
            (v0, s0), (v1, s1) = pts[i], pts[i + step]
            if s1 - ssr_min > limit:
                lim = _crossing(pts, i, step, ssr_min + limit)
                break
            i += step
        out.append(lim)
    lo_hi = [min(out), max(out)]
    lowest = thetas[pts[k][0]] if not lo_hi[0] <= x0 <= lo_hi[1] else None
    return lo_hi, lowest


def _crossing(pts: list, i: int, step: int, level: float) -> float:
    """Where the profile crosses ``level`` between pts[i] (below) and pts[i + step] (above): on the parabola
    through those two and the point inward of them (pts[i - step], the lowest point's other neighbour when i
    is the lowest point) where it is convex and its root falls between them, else linearly. A convex
    profile interpolated linearly is too narrow between scan points several standard deviations apart, as
    when the lowest point lies far from the fit (drawn-rig seed 5000 record 16, Stribeck mu_s: [0.0091,
    0.0091] linear, [0.00910, 0.00911] when profiled again from the lowest point)."""
    (v0, s0), (v1, s1) = pts[i], pts[i + step]
    linear = v0 + (level - s0) / (s1 - s0) * (v1 - v0) if s1 > s0 else v1
    if not 0 <= i - step < len(pts):
        return linear
    (xa, ya), (xb, yb), (xc, yc) = pts[i - step], pts[i], pts[i + step]
    a, b, c = np.polyfit([xa - xb, 0.0, xc - xb], [ya, yb, yc], 2)
    if not a > 0.0:
        return linear
    disc = b * b - 4.0 * a * (c - level)
    if disc < 0.0:
        return linear
    root = xb + (-b + math.copysign(1.0, (xc - xb) * a) * math.sqrt(disc)) / (2.0 * a)
    return root if min(v0, v1) <= root <= max(v0, v1) else linear


PROFILE_PASSES = 3   # passes over the causes' parameters while a profile moves the state


def _profile_causes(eng: Engine, noise: NoiseModel, state: ModelState, idx: list[int]) -> tuple[ModelState, dict]:
    """Profile intervals of the named causes' own parameters ``idx``, each estimate inside its own interval.

    A profile can find, with the other parameters re-fitted, a point so much lower than the joint fit that
    the fit's value falls outside the interval (drawn-rig bench seed 5000, record 16, Stribeck: mu_s 0.00907
    reported, its interval about [0.00910, 0.00910]; the truth 0.009105). The state then moves to that point
    (its full parameter vector, the Jacobian there), and every parameter is profiled again from there: a move
    lowers the minimum every interval is measured from. Passes repeat while one moves the state, at most
    PROFILE_PASSES; if the last still moves, the parameter that moved it is inside its interval (the interval
    runs out from the point moved to), the ones profiled before it in that pass may be wider than from there."""
    intervals: dict[int, list[float]] = {}
    for _ in range(PROFILE_PASSES):
        moved = False
        for j in idx:
            intervals[j], lowest = profile_interval(eng, noise, state, j)
            if lowest is not None:
                (f2, J2), = eng.gn_many([(noise, state.specs, lowest, 0)])
                state = ModelState(list(state.specs), list(f2.theta), f2.beta, list(state.members), f2.ssr, J2)
                moved = True
        if not moved:
            break
    return state, intervals


CHORD_STEPS = 2   # Gauss-Newton steps on the fit's Jacobian (one simulation each) per model-form variant


# The input delays are fitted from a record whose command and load are known at its samples only, linearly
# interpolated between: a delay within one sample period is what the record resolves worst, and the fit's
# finite-difference column for it has kinks at the replay step. (With the recorded load replayed raw, its
# cell noise made those kinks steep and the load delay ended within 0.04 ms of its start on 26 records of
# the drawn-rig bench, seed 9700: replay.replayed_load's note.) The other estimates' shift with each delay
# held one record sample either side of its value (the rest re-fitted by chord steps) joins the model-form
# allowance; the delay's own interval is widened by that sample.

LOAD_BANDWIDTH_FACTOR = 2.0   # the applied load's bandwidth (replay.LOAD_BANDWIDTH_HZ) is assumed, uncertain by 2 either way

STEP_ORDER = 1   # the kernel's convergence order in its step (model/adaptive.py: E_vmax at dt/2 .. dt/32)


def step_error_factor(h: float, h_fine: float, order: int = STEP_ORDER) -> float:
    """What the estimate's shift from step ``h`` to ``h_fine`` is multiplied by to give its whole step error
    at ``h`` (the shift to step 0): with the error c h^p, the shift is c (h^p - h_fine^p), so the factor is
    h^p / (h^p - h_fine^p) (Richardson extrapolation; 5/3 for 50 -> 20 us at first order). The kernel resolves
    contacts and stick/slip switches to its step, and its paper indexes converge at first order
    (model/adaptive.py, the load-path failure's E_vmax at dt/2 .. dt/32): a higher order would give a smaller
    factor, so first order is the cautious reading."""
    return h ** order / (h ** order - h_fine ** order)


def _shifted(P, noise: NoiseModel, state: ModelState, dt: float, extra: dict,
             load_bw: float | None | str = "fit", hold: tuple[int, float] | None = None) -> tuple[np.ndarray, dict] | None:
    """How far the fitted parameters move when the replay model is changed (step ``dt``, constants
    ``extra`` {parameter: value}, the recorded load low-passed at ``load_bw`` Hz, replay.replayed_load;
    "fit": at the fit's own, ``P.load_bw``): chord
    iterations (Gauss-Newton steps on the fit's own Jacobian, a simulation of the changed model at each),
    relative to the step the unchanged model would still take, and the sensor terms solved at the last of them.
    ``P``: the fitting.Problem."""
    load_bw = P.load_bw if load_bw == "fit" else load_bw
    z = noise.stack(P.meas)
    lo = np.array([p.lo for p in state.specs])
    hi = np.array([p.hi for p in state.specs])
    th0 = np.array(state.theta, dtype=float)
    th = th0.copy()
    free = np.ones(th.size, dtype=bool)
    if hold is not None:   # one parameter moved to a value and held there, the others re-fitted around it
        free[hold[0]] = False
        th[hold[0]] = hold[1]
    bv: dict = {}
    for _ in range(CHORD_STEPS):
        a = assignment_from(state.specs, list(th))
        if extra:
            a = merge(a, {CAL: {**a.get(CAL, {}), **extra}})
        try:
            rep = replay(configure(P.base, a), P.measured, scenario_for(P.measured, delays_of(a), load_bw), dt)
        except SimulationDiverged:  # a variant that diverges gives no figure; the others stand
            return None
        Yv = np.vstack([rep.outputs[ch] for ch in FIT_CHANNELS])
        ev, bv = project(P, noise, Yv, z)
        th[free] = np.clip(th[free] + D.gn_step(state.J[:, free], ev), lo[free], hi[free])
    return th - th0, bv


def _shift_task(args):
    """A model-form variant's chord iterations in a worker process (fitting's problem copy there)."""
    from thsa_verify.verification.diagnosis import fitting
    return _shifted(fitting._PROBLEM, *args)


def model_form_shifts(eng: Engine, noise: NoiseModel, cal: Calibration, state: ModelState) -> tuple[dict, dict]:
    """The estimates' shift under each model-form change the data cannot decide: the replay step refined
    (FIT_DT -> FINE_DT, scaled to the whole step error by step_error_factor), the recorded load low-passed
    at half and twice the replay's bandwidth (replay.replayed_load: the applied load's bandwidth is assumed;
    a load replayed raw against it low-passed at LOAD_BANDWIDTH_HZ; none above the record's Nyquist frequency),
    each declared regularisation constant (calibration.model_form) at value / factor and value * factor,
    and each input delay held one record sample either side of its value, within its bounds (for these
    three, the larger shift of the two values, per parameter). Each is relative to the same chord iterations on the unchanged replay model (what they
    move at a fit not fully converged), a held delay's to those with the delay held at its value.
    ({source: |shift| per parameter of ``state``}, {source: {(channel, sensor term): |shift|}})."""
    dt = eng.problem.dt
    # (source, _shifted's arguments, index of the variant it is measured from, scale)
    variants: list[tuple] = [(None, (dt, {}), 0, 1.0)]
    if FINE_DT < dt:
        # the shift between two steps is the step error's difference; against a rig that runs in continuous
        # time the error is the whole of it at the fit's step: Richardson at the kernel's first order
        variants.append((f"replay step {dt * 1e6:g} us against step 0 (Richardson from {dt * 1e6:g} -> "
                         f"{FINE_DT * 1e6:g} us)", (FINE_DT, {}), 0, step_error_factor(dt, FINE_DT)))
    bw0 = eng.problem.load_bw
    nyq = 0.5 / eng.problem.measured.dt
    if bw0 is not None:
        bws = [bw for bw in (bw0 / LOAD_BANDWIDTH_FACTOR, bw0 * LOAD_BANDWIDTH_FACTOR) if bw < nyq]
        variants += [(f"recorded load low-passed at {' .. '.join(f'{bw:g}' for bw in bws)} Hz (replayed at {bw0:g})",
                      (dt, {}, bw), 0, 1.0) for bw in bws]
    elif LOAD_BANDWIDTH_HZ < nyq:
        # replayed as recorded, the cell's noise included: the other reading is the applied load without it
        variants.append((f"recorded load low-passed at {LOAD_BANDWIDTH_HZ:g} Hz (replayed as recorded)",
                         (dt, {}, LOAD_BANDWIDTH_HZ), 0, 1.0))
    for f in cal.model_form:
        variants += [(f"{f.key} x1/{f.factor:g} .. x{f.factor:g}", (dt, {f.key: v}), 0, 1.0) for v in f.values()]
    span = eng.problem.measured.dt   # one sample of the record (s; the delays are in s): see the note above
    for j, p in enumerate(state.specs):
        if p.effect == CAL and p.name.startswith("replay.delay_"):
            v = float(state.theta[j])
            # measured from the same chord steps with the delay held at its value: what moving it does,
            # not what freeing it would
            at = len(variants)
            variants.append((None, (dt, {}, "fit", (j, v)), at, 1.0))
            variants += [(f"{p.name} held one record sample ({span * 1e3:g} ms) either side of its value",
                          (dt, {}, "fit", (j, x)), at, 1.0)
                         for x in (max(p.lo, v - span), min(p.hi, v + span))]
    res = eng._map(_shift_task, [(noise, state) + args for _src, args, _at, _s in variants])
    out: dict[str, np.ndarray] = {}
    sens: dict[str, dict] = {}
    for (src, _args, at, scale), r in zip(variants, res):
        ref = res[at]
        if src is None or r is None or ref is None:   # a variant that diverged gives no figure; the others stand
            continue
        d = scale * np.abs(r[0] - ref[0])
        out[src] = np.maximum(out[src], d) if src in out else d
        mine = sens.setdefault(src, {})
        for ch, b in r[1].items():
            for kind, x in b.items():
                w = scale * abs(x - ref[1].get(ch, {}).get(kind, 0.0))
                mine[(ch, kind)] = max(mine.get((ch, kind), 0.0), w)
    return out, sens


def interval_method(load_bw: float | None) -> str:
    """The named causes' interval method as the report states it, for the load replayed at ``load_bw``."""
    load = ("when the recorded load is low-passed at half and twice the bandwidth it is replayed at "
            f"({load_bw:g} Hz), " if load_bw is not None else
            f"when the recorded load, replayed as recorded, is low-passed at {LOAD_BANDWIDTH_HZ:g} Hz, ")
    return INTERVAL_METHOD.format(load=load)


INTERVAL_METHOD = ("95 % profile likelihood (other parameters re-fitted by chord iterations at each point, the estimate "
                   "moved to the profile's lowest point), its threshold scaled by the time-block "
                   "sandwich's variance inflation (what a block bootstrap over time blocks converges to), each end "
                   "then moved out by the model-form allowance: the root sum of squares of the estimate's shifts "
                   "when the replay step is refined (scaled to the whole step error by Richardson extrapolation at "
                   "the kernel's first order), {load}when each "
                   "declared regularisation constant (calibration.model_form) is set to value / factor and "
                   "value * factor, and when each input delay is held one record sample either side of its value")


def _heldout_many(eng: Engine, noise: NoiseModel, states: list) -> list[dict]:
    """Held-out error over time blocks, in noise units, of each state (None: the file's model as it is, no
    calibration, no sensor terms): each fold predicted by the model refitted without it (a simulated,
    step-controlled refit, fitting.simulated_folds: a linear prediction of the refit is meaningless where a
    parameter acts inside one event only). RMS of the held-out residual over the noise model's standard
    deviation, 1 = the noise level; per channel and overall."""
    P = eng.problem
    n = P.n
    z = noise.stack(P.meas)
    blocks = D.block_ids(n, len(FIT_CHANNELS), P.measured.dt)
    tasks, where = [], []
    rs: list = [None] * len(states)
    for i, state in enumerate(states):
        if state is None:
            rs[i] = z - noise.stack(P.predict({}))
        else:
            J = state.J if state.J is not None else np.zeros((z.size, 0))
            tasks.append((noise, state.specs, state.theta, J, blocks, D.N_FOLDS, D.LM_DAMPING))
            where.append(i)
    for i, r in zip(where, eng.simulated_folds_many(tasks)):
        rs[i] = r
    out = []
    for r in rs:
        # back in each channel's unit (un-whitened), over the noise's own standard deviation: a slow
        # discrepancy counts in full here, where whitening would have shrunk it to its edges
        raw = np.concatenate([noise.unwhiten(ch, r[i * n:(i + 1) * n]) / noise.marginal_sigma(ch)
                              for i, ch in enumerate(FIT_CHANNELS)])
        per = {ch: float(np.sqrt(np.mean(raw[i * n:(i + 1) * n] ** 2))) for i, ch in enumerate(FIT_CHANNELS)}
        out.append({"heldout_noise_units": {ch: round(v, 4) for ch, v in per.items()},
                    "heldout_error": round(float(np.sqrt(np.mean(raw ** 2))), 4), "_r": raw})
    return out


def _prediction(eng: Engine, state: ModelState | None, channels) -> tuple[dict, object]:
    P = eng.problem
    assign = state.assign if state is not None else {}
    delays = delays_of(assign)
    rep = replay(configure(P.base, assign), P.measured, scenario_for(P.measured, delays, P.load_bw), P.dt, channels=channels)
    out = dict(rep.outputs)
    if state is not None:
        Y = np.vstack([out[ch] for ch in FIT_CHANNELS])
        Y = apply_sensor(P, Y, state.beta)
        for i, ch in enumerate(FIT_CHANNELS):
            out[ch] = Y[i]
    return out, rep.result


def _gain_entry(meas: Measured, pred: dict, result, held: dict, amplitude: float) -> dict:
    chans = {}
    for ch in FIT_CHANNELS + REPORT_CHANNELS:
        if meas.has(ch) and ch in pred:
            chans[ch] = R.channel_errors(meas[ch], pred[ch], meas.t, ch in R.BINARY_CHANNELS)
    h = {k: v for k, v in held.items() if not k.startswith("_")}
    return {"channels": chans, **h, "indexes": R.indexes(result, amplitude)}


def _where(r: np.ndarray, n: int, wins: dict, measured: Measured) -> dict:
    """Where a held-out residual concentrates: window classes (enrichment), channels, time."""
    energy = _per_time(r, n)
    sig = R.signature(energy, wins)
    ranked = sorted([(v["enrichment"] or 0.0, k) for k, v in sig.items() if v["time_share"] > 0], reverse=True)
    top = [k for enr, k in ranked if enr > 1.2][:2] or [ranked[0][1]] if ranked else []
    per_ch = {ch: float(np.sqrt(np.mean(r[i * n:(i + 1) * n] ** 2))) for i, ch in enumerate(FIT_CHANNELS)}
    ch_top = max(per_ch, key=per_ch.get)
    conc = _concentration_energy(measured, energy)
    return {"windows": top, "enrichment": {k: sig[k]["enrichment"] for k in top}, "channel": ch_top,
            "channel_noise_units": {ch: round(v, 3) for ch, v in per_ch.items()}, "peak_time_s": conc["peak_window_s"],
            "peak_share": conc["peak_share"]}


TAKEN_OVER = "taken over by a named effect"


def calibration_row(entry) -> dict:
    """A calibration table row before its value is known: every key the HTML report's (strict) template reads,
    and as it stays for an entry a named effect takes over (its value None, a note saying so)."""
    return {"key": entry.key, "group": entry.group, "unit": entry.unit, "file_value": entry.file_value,
            "bounds": [entry.lo, entry.hi], "reason": entry.reason, "value": None, "interval": None,
            "at_bound": False, "note": None, "allowance": None, "interval_local": None}


def _intervals(v: float, sd: float, a: float, lo: float, hi: float) -> tuple[list[float], list[float]]:
    """(the 95 % sandwich interval widened by the allowance ``a``, the sandwich interval alone), within bounds."""
    return [max(lo, v - D.Z95 * sd - a), min(hi, v + D.Z95 * sd + a)], [max(lo, v - D.Z95 * sd), min(hi, v + D.Z95 * sd)]


def _calibration_table(cal: Calibration, state: ModelState, eng: Engine, noise: NoiseModel,
                       shifts: dict | None = None, sensor_shifts: dict | None = None) -> list[dict]:
    """The calibration's values and 95 % intervals: the block sandwich (local, conditional on the model's
    form) each end moved out by the model-form allowance, the root sum of squares of the value's shifts
    under the model-form variants (model_form_shifts), as the named causes' intervals are."""
    shifts, sensor_shifts = shifts or {}, sensor_shifts or {}
    P = eng.problem
    z = noise.stack(P.meas)
    e, beta = residual(P, noise, state.assign, None, z)
    seg = D.segment_ids(P.n, len(FIT_CHANNELS), P.measured.dt)
    sand = naive = None
    if state.J is not None and state.J.shape[1]:
        naive, sand = D.block_sandwich(state.J, e, seg)
    sd_sensor = sensor_sd(eng, noise, state, e, beta, seg, naive, sand)
    rows = []
    for e_ in cal.entries:
        row = calibration_row(e_)
        if e_.group in ("parameters", "replay"):
            j = next((k for k, p in enumerate(state.specs) if p.effect == CAL and p.name == e_.key), None)
            if j is None:
                row.update(note=TAKEN_OVER)
            else:
                v = state.theta[j]
                sd = math.sqrt(max(sand[j, j], naive[j, j])) if sand is not None and np.isfinite(sand[j, j]) else math.inf
                a = math.sqrt(sum(float(x[j]) ** 2 for x in shifts.values()))
                iv, local = _intervals(v, sd, a, e_.lo, e_.hi)
                row.update(value=v, interval=iv, interval_local=local, allowance=a,
                           at_bound=bool(min(v - e_.lo, e_.hi - v) < D.BOUND_MARGIN * (e_.hi - e_.lo)))
        else:
            short, _, term = e_.key.split(".", 1)[1].partition("_")
            ch = {"current": "motor_current_A", "speed": "trim_speed_mm_s"}[short]
            b = beta.get(ch, {})
            if term == "gain":
                v = 1.0 + b.get("gain", 0.0)
            elif term == "offset":
                v = b.get("offset", 0.0)
            else:
                v = [b.get("drift1", 0.0), b.get("drift2", 0.0)]
            lo_hi = (e_.lo, e_.hi)
            at = (any(min(abs(x - lo_hi[0]), abs(lo_hi[1] - x)) < 1e-6 * (lo_hi[1] - lo_hi[0]) for x in v)
                  if isinstance(v, list) else min(abs(v - lo_hi[0]), abs(lo_hi[1] - v)) < 1e-6 * (lo_hi[1] - lo_hi[0]))
            sd = sd_sensor.get(ch, {}).get(term)   # gain and offset (sensor_intervals); the drift terms: none
            iv = a = local = None
            if sd is not None and not isinstance(v, list) and math.isfinite(sd):
                # the gain's bounds are stated as a scale (1 + coefficient), as is its value
                a = math.sqrt(sum(x.get((ch, term), 0.0) ** 2 for x in sensor_shifts.values()))
                iv, local = _intervals(v, sd, a, e_.lo, e_.hi)
            row.update(value=v, interval=iv, at_bound=bool(at), allowance=a, interval_local=local)
        rows.append(row)
    return rows


def diagnose(measured: Measured, base: Config, effects: list[str] | None = None, seed: int = 0,
             jobs: int | None = None, dt: float = FIT_DT, n_rep: int = D.N_REPLICATES,
             load_bw: float | None = DEFAULT_LOAD_BANDWIDTH_HZ) -> Diagnosis:
    """``load_bw``: the recorded load is replayed low-passed at this bandwidth (Hz; replay.replayed_load), the
    raw record for None."""
    t_start = time.perf_counter()
    check_excitation(measured)
    cal = declared(base)
    cands = candidates(base, effects, cal)
    wins = R.windows(measured)
    amp = max(float(np.max(np.abs(measured["speed_cmd_mm_s"]))), 1e-9)
    with Engine(measured, base, cal, dt, jobs, load_bw) as eng:
        P = eng.problem
        n = P.n
        white = white_model(P.meas - P.predict({}), P.meas)
        state = calibrate(eng, white, cal)
        Yc = apply_sensor(P, P.predict(state.assign), state.beta)
        noise = coloured_model(P.meas - Yc, P.meas, measured.dt)
        state0 = polish(eng, noise, state, POLISH_NFEV)
        t_cal = time.perf_counter()
        verdicts, causes, final = select(eng, noise, cands, state0, seed, wins, n_rep)
        rescues_tried = restarted = stopped = 0
        reference = state0   # the model without any effect a rescued cause is re-tested against (confirm)
        if not causes:
            # near misses: refined as a selected cause would be (calibration re-fitted with the effect in), then
            # the selection run again from that calibration, the candidate also started from its refined value
            # and from the refined joint fit as a whole (evaluate_step's joint_starts: linearised from the
            # calibration without it, a collapsed candidate collapses again); a collapsed candidate (collapsed())
            # first restarted in its own range (grid_profile), and not rescued when that restart collapses again
            # (still_collapsed). The model without the effect that the rescue compares with is the better (lower
            # SSR) of the first calibration and the refined one less the effect, re-polished as the first was: the
            # refined calibration was fitted with the effect in, and less it, a few iterations from there could leave
            # it worse than the no-effect hypothesis can be, which would inflate the candidate's BIC and CV gains.
            # The no-effect side also gets the calibration fitted afresh from the refined one (without_refitted).
            collapsed_ids = {id(w) for w in collapsed(verdicts)}
            for v in rescues(verdicts):
                cid = v.candidate.id
                sel = _state_from(v, [cid])
                if id(v) in collapsed_ids:
                    restarted += 1
                    sel = grid_profile(eng, noise, cal, sel)
                    if still_collapsed(sel, cid):
                        stopped += 1
                        continue
                rescues_tried += 1
                refined = refine_selected(eng, noise, cal, state, sel, ladder_starts=RESCUE_LADDER_STARTS)
                ref = min([state0, polish(eng, noise, _without(refined, cid), POLISH_NFEV),
                           without_refitted(eng, noise, refined, cid)], key=lambda st: st.ssr)
                again, causes, final = select(eng, noise, cands, ref, seed, wins, n_rep,
                                              starts={cid: [dict(refined.assign[cid])]},
                                              joint_starts={cid: [refined.assign]})
                for w in again:
                    w.rescue = True
                if causes:
                    verdicts = verdicts + again
                    reference = ref
                    break
            else:
                final = state0
        final_noise = noise
        if causes:
            final = refine_selected(eng, noise, cal, state, final)
            checks, causes, final, final_noise = confirm(eng, cands, causes, final, seed, wins, n_rep, reference)
            verdicts.extend(checks)
        # final values and profile intervals of the named causes, widened by the model-form allowance: the
        # final model's Jacobian under the noise model of the intervals, each own parameter moved to the
        # lowest point of its profile (centre_on_profile), then the profiles (which may move it again:
        # _profile_causes) and the model-form shifts from where they leave it
        profiles = {}
        if causes:
            final = polish(eng, noise, final, 0)
            named = {c.candidate.id for c in causes}
            own = [j for j, p in enumerate(final.specs) if p.effect != CAL and p.effect in named]
            for j in own:
                for _ in range(CENTRE_PASSES):
                    final, outer = centre_on_profile(eng, noise, final, j)
                    if not outer:
                        break
            final, profiles = _profile_causes(eng, noise, final, own)
        shifts, sensor_shifts = model_form_shifts(eng, noise, cal, final if causes else state0)
        for c in causes:
            if c.candidate.id in final.members:
                idx = [j for j, p in enumerate(final.specs) if p.effect == c.candidate.id]
                c.parameters = {final.specs[j].name: float(final.theta[j]) for j in idx}
                c.intervals = {}
                c.interval_parts = {"method": interval_method(load_bw)}
                for j in idx:
                    lo, hi = profiles[j]
                    parts = {src: float(v[j]) for src, v in shifts.items()}
                    a = math.sqrt(sum(v * v for v in parts.values()))
                    p = final.specs[j]
                    c.intervals[p.name] = [max(p.lo, lo - a), min(p.hi, hi + a)]
                    c.interval_parts[p.name] = {"profile": [lo, hi], "model_form_shifts": parts, "allowance": a}
        t_sel = time.perf_counter()
        all_ch = FIT_CHANNELS + REPORT_CHANNELS
        base_pred, base_res = _prediction(eng, None, all_ch)
        cal_pred, cal_res = _prediction(eng, state0, all_ch)
        ext_pred, ext_res = _prediction(eng, final, all_ch)
        if causes:
            held_base, held_cal, held_ext = _heldout_many(eng, noise, [None, state0, final])
        else:
            held_base, held_cal = _heldout_many(eng, noise, [None, state0])
            held_ext = held_cal
        cal_table = _calibration_table(cal, final if causes else state0, eng, noise, shifts, sensor_shifts)
        n_sims = P.n_sims
    gain = {
        "baseline": _gain_entry(measured, base_pred, base_res, held_base, amp),
        "calibrated": _gain_entry(measured, cal_pred, cal_res, held_cal, amp),
        "extended": _gain_entry(measured, ext_pred, ext_res, held_ext, amp),
        "measured": {"indexes": R.indexes(R.RecordView(measured), amp,
                                          measured.has("ratchet_lower_blocked") and measured.has("ratchet_upper_blocked"))},
    }
    b, x = gain["baseline"]["heldout_error"], gain["extended"]["heldout_error"]
    gain["extended"]["heldout_reduction_pct"] = round(100.0 * (1.0 - x / b), 2) if b > 0 else 0.0
    gain["extended"]["effects"] = {e: dict(v) for e, v in final.assign.items() if e != CAL}
    verdict = _verdict(gain, causes, held_base, held_ext, n, wins, measured, cal_table)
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
              "baseline": base_pred, "calibrated": cal_pred, "extended": ext_pred}
    timing = {"wall_s": round(time.perf_counter() - t_start, 3), "calibration_s": round(t_cal - t_start, 3),
              "selection_s": round(t_sel - t_cal, 3), "simulations": n_sims, "jobs": eng.jobs,
              "rescues_refined": rescues_tried, "collapsed_restarts": restarted, "collapsed_stopped": stopped}
    return Diagnosis(measured, base, cal, noise, verdicts, causes, final, state0, gain, discrepancy, series, timing,
                     verdict, cal_table, load_bw)


UNCONSTRAINED = 0.5    # a calibration interval spanning this share of its declared range: not constrained by the record


def strained(cal_table: list[dict]) -> list[dict]:
    """Calibration entries fitted at the edge of their declared range, other than a physical zero (no delay,
    no loss: a lower bound of 0 reached from above). A rig within the declared ranges puts one there only
    when its own value is near the edge (the drawn rigs of tests/rig/drawn.py: the disk damping, drawn over
    its whole range); one that differs from the model beyond them does, and then what the fit could not take
    up went elsewhere. On the lumped rig (tests/rig/lumped.py: an ideal current
    source on a rigid body, whose current steps faster at a reversal than any speed-loop tuning of the model)
    the crossover sits at 170 rad/s, its upper bound, on every record; the efficiency and the current gain
    then trade with a level effect, and a hidden screw-nut friction f_c 0.0127 was named at 0.0046."""
    out = []
    for r in cal_table:
        if not r.get("at_bound") or r.get("value") is None:
            continue
        lo, hi = r["bounds"]
        iv = r.get("interval")
        if iv is not None and iv[1] - iv[0] >= UNCONSTRAINED * (hi - lo):
            continue   # the record hardly constrains it (its interval spans most of the range): a bound means little
        vals = r["value"] if isinstance(r["value"], list) else [r["value"]]
        edge = [v for v in vals if min(abs(v - lo), abs(hi - v)) < D.BOUND_MARGIN * (hi - lo)]
        if edge and all(lo == 0.0 and abs(v - lo) < D.BOUND_MARGIN * (hi - lo) for v in edge):
            continue
        out.append({"key": r["key"], "value": r["value"], "bounds": [lo, hi], "unit": r["unit"]})
    return out


def _verdict(gain, causes, held_base, held_ext, n, wins, measured, cal_table=()) -> dict:
    base_err = gain["baseline"]["heldout_error"]
    cal_err = gain["calibrated"]["heldout_error"]
    ext_err = gain["extended"]["heldout_error"]
    unexplained = None
    if ext_err > NOISE_LEVEL_LIMIT:
        where = _where(held_ext["_r"], n, wins, measured)
        unexplained = {"noise_units": ext_err, "limit": NOISE_LEVEL_LIMIT, **where}
    physical = [c.candidate.id for c in causes]
    # where the file's model is at the noise level the calibration was not needed: its bounds say nothing then
    edge = [] if base_err <= NOISE_LEVEL_LIMIT and not physical and unexplained is None else strained(cal_table)
    if base_err <= NOISE_LEVEL_LIMIT and not physical and unexplained is None:
        head = f"No significant discrepancy: the file's model is at the noise level ({base_err:.2f} noise units held out)"
    else:
        parts = []
        if physical:
            parts.append("Cause: " + ", ".join(physical))
        elif cal_err <= NOISE_LEVEL_LIMIT:
            parts.append(f"Calibration explains the discrepancy ({base_err:.2f} -> {cal_err:.2f} noise units): "
                         "no structural effect needed")
        if unexplained is not None:
            where = ", ".join(unexplained["windows"]) or "the whole record"
            parts.append(f"Unexplained discrepancy: {ext_err:.2f} noise units, concentrated in {where} windows "
                         f"({unexplained['channel']}; peak {unexplained['peak_time_s'][0]:g}-{unexplained['peak_time_s'][1]:g} s)")
        if edge:
            parts.append("calibration at the edge of its declared range: " + ", ".join(e["key"] for e in edge)
                         + (" (if the rig lies beyond it, the named values took up what the calibration could not, and "
                            "their intervals do not include that)" if physical else ""))
        head = "; ".join(parts)
    return {"headline": head, "unexplained": unexplained, "calibration_at_bounds": edge}


def _concentration_energy(measured: Measured, e: np.ndarray, n_windows: int = 20) -> dict:
    n = measured.t.size
    edges = np.linspace(0, n, n_windows + 1).astype(int)
    tot = float(np.sum(e)) or 1.0
    share = [float(np.sum(e[a:b])) / tot for a, b in zip(edges[:-1], edges[1:])]
    k = int(np.argmax(share))
    return {"window_s": round(float(measured.t[-1]) / n_windows, 4), "energy_share": [round(s, 4) for s in share],
            "peak_window_s": [round(float(measured.t[edges[k]]), 3), round(float(measured.t[edges[k + 1] - 1]), 3)],
            "peak_share": round(share[k], 4)}


def _concentration(measured: Measured, res: dict, noise: NoiseModel, n_windows: int = 20) -> dict:
    """Where in time the residual concentrates: energy share of each of n equal time windows."""
    e = sum((res[ch] / noise.marginal_sigma(ch)) ** 2 for ch in FIT_CHANNELS)
    return _concentration_energy(measured, e, n_windows)
