"""Bounded robust least-squares fits of candidate parameters, run in parallel worker processes.

A :class:`Problem` holds what every fit needs (the measured record, its replay scenario, the base
configuration, the step); each worker process builds one at start-up and warms the compiled
kernel with a short run. The residual of a fit is the whitened, stacked output error of
``noise.NoiseModel``; the current-sensor nuisance (gain, offset) enters linearly and is solved in
closed form inside each evaluation (variable projection).
"""
from __future__ import annotations

import multiprocessing
import os
from collections import OrderedDict
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares, lsq_linear, minimize_scalar

from thsa_verify.model.params import Config
from thsa_verify.model.scenario import Scenario

from thsa_verify.verification.diagnosis.calibration import SENSOR_CHANNELS, Calibration
from thsa_verify.verification.diagnosis.candidates import ParamSpec, assignment_from, key, merge
from thsa_verify.verification.diagnosis.data import Measured
from thsa_verify.verification.diagnosis.noise import NoiseModel
from thsa_verify.verification.errors import SimulationDiverged as VerifyDiverged
from thsa_verify.verification.diagnosis.replay import (FIT_CHANNELS, FIT_DT, DEFAULT_LOAD_BANDWIDTH_HZ, configure, delays_of, replay,
                                                      scenario_for)

ROBUST_LOSS = "soft_l1"
F_SCALE = 3.0          # whitened units: residual samples beyond ~3 sigma count less (robust loss)
JAC_STEP = 0.005       # forward-difference step, fraction of the parameter's physical range
CI_STEP = 0.01         # difference step of the Jacobians (fraction of value / range)
SECANT = 0.05          # of a structural parameter's value
CACHE = 256
DIVERGED_OFFSET = 1e3  # mm/s and A added to the outputs of a diverging candidate configuration


class Problem:
    """The measured record, its replay scenario and the base configuration; predicts outputs."""

    def __init__(self, measured: Measured, base: Config, cal: Calibration, dt: float = FIT_DT,
                 load_bw: float | None = DEFAULT_LOAD_BANDWIDTH_HZ):
        self.measured = measured
        self.base = base
        self.cal = cal
        self.dt = dt
        self.load_bw = load_bw   # Hz: the recorded load is replayed low-passed there (replay.replayed_load); None: raw
        self.scenario: Scenario = scenario_for(measured, None, load_bw)
        self.meas = np.vstack([measured[ch] for ch in FIT_CHANNELS])
        self._cache: OrderedDict = OrderedDict()
        self.n_sims = 0
        t = measured.t
        x = 2.0 * t / max(float(t[-1]), 1e-9) - 1.0          # Legendre drift terms over the record
        self.drift_basis = [x, 1.5 * x ** 2 - 0.5]
        self.sensor_bounds = {}
        for short, ch in SENSOR_CHANNELS.items():
            g, o, d = (cal.sensor(short, t_) for t_ in ("gain", "offset", "drift"))
            cols = []  # (kind, lo, hi): coefficient bounds of (gain - 1), offset, drift terms
            if g is not None:
                cols.append(("gain", g.lo - 1.0, g.hi - 1.0))
            if o is not None:
                cols.append(("offset", o.lo, o.hi))
            if d is not None:
                cols += [("drift1", d.lo, d.hi), ("drift2", d.lo, d.hi)]
            self.sensor_bounds[ch] = cols

    @property
    def n(self) -> int:
        return self.meas.shape[1]

    def predict(self, assignment: dict) -> np.ndarray:
        k = key(assignment)
        if k in self._cache:
            self._cache.move_to_end(k)
            return self._cache[k]
        try:
            delays = delays_of(assignment)
            scen = (scenario_for(self.measured, delays, self.load_bw) if any(v > 0 for v in delays.values())
                    else self.scenario)
            rep = replay(configure(self.base, assignment), self.measured, scen, self.dt)
            Y = np.vstack([rep.outputs[ch] for ch in FIT_CHANNELS])
        except VerifyDiverged:
            if not assignment:
                raise  # the base model itself cannot replay the record: an error for the user
            # a candidate setting that diverges is a model that cannot be right: it scores as a fit
            # off by far more than any measured discrepancy, so no grid or fit ever chooses it
            Y = self.predict({}) + DIVERGED_OFFSET
        self.n_sims += 1
        self.remember(assignment, Y)
        return Y

    def remember(self, assignment: dict, Y: np.ndarray) -> None:
        self._cache[key(assignment)] = Y
        self._cache.move_to_end(key(assignment))
        while len(self._cache) > CACHE:
            self._cache.popitem(last=False)


def sensor_columns(problem: Problem, ch: str, y_model: np.ndarray) -> list[np.ndarray]:
    """Raw (unwhitened) columns of the sensor terms of channel ``ch``: (gain - 1) * y, offset, drift."""
    out = []
    for kind, _lo, _hi in problem.sensor_bounds.get(ch, []):
        if kind == "gain":
            out.append(y_model)
        elif kind == "offset":
            out.append(np.ones_like(y_model))
        else:
            out.append(problem.drift_basis[int(kind[-1]) - 1])
    return out


def project(problem: Problem, noise: NoiseModel, Y: np.ndarray, z: np.ndarray, mask=None):
    """Whitened residual with the sensor terms of each channel fitted within their bounds (bounded
    linear least squares on the whitened columns; over ``mask`` if given), and their coefficients
    {channel: {kind: value}}. The model prediction ``Y`` is (n_channels, n)."""
    n = Y.shape[1]
    e = z - noise.stack(Y)
    beta: dict[str, dict[str, float]] = {}
    for i, ch in enumerate(FIT_CHANNELS):
        spec = problem.sensor_bounds.get(ch, [])
        if not spec:
            continue
        sl = slice(i * n, (i + 1) * n)
        B = np.column_stack([noise.whiten(ch, c) for c in sensor_columns(problem, ch, Y[i])])
        ei = e[sl]
        m = None if mask is None else mask[sl]
        Bm, em = (B, ei) if m is None else (B[m], ei[m])
        lo = np.array([s_[1] for s_ in spec])
        hi = np.array([s_[2] for s_ in spec])
        if not np.all(np.isfinite(Bm)) or Bm.shape[0] == 0:
            continue
        coef, *_ = np.linalg.lstsq(Bm, em, rcond=None)
        if np.any(coef < lo) or np.any(coef > hi):
            coef = lsq_linear(Bm, em, bounds=(lo, hi), method="bvls").x
        e[sl] = ei - B @ coef
        beta[ch] = {kind: float(c) for (kind, _l, _h), c in zip(spec, coef)}
    return e, beta


def apply_sensor(problem: Problem, Y: np.ndarray, beta: dict) -> np.ndarray:
    """Model outputs as the sensors would read them (sensor terms applied)."""
    Y = np.array(Y, dtype=float, copy=True)
    for i, ch in enumerate(FIT_CHANNELS):
        b = beta.get(ch)
        if not b:
            continue
        y = Y[i].copy()
        for (kind, _l, _h), c in zip(problem.sensor_bounds[ch], sensor_columns(problem, ch, y)):
            Y[i] = Y[i] + b[kind] * c
    return Y


def residual(problem: Problem, noise: NoiseModel, assignment: dict, mask=None, z=None):
    """Whitened residual (over ``mask`` if given) and the fitted sensor terms."""
    Y = problem.predict(assignment)
    z = noise.stack(problem.meas) if z is None else z
    e, beta = project(problem, noise, Y, z, mask)
    return (e if mask is None else e[mask]), beta


@dataclass
class Fit:
    theta: list[float]
    ssr: float             # Gaussian sum of squares of the whitened residual (over the fit's mask)
    beta: dict             # fitted sensor terms {channel: {kind: value}}
    nfev: int
    assignment: dict


def refine(problem: Problem, noise: NoiseModel, specs: list[ParamSpec], fixed: dict,
           starts: list[list[float]], mask=None, max_nfev: int = 30, profile: bool = True) -> Fit:
    """Bounded robust least squares from each start; the best (lowest Gaussian SSR) fit wins."""
    z = noise.stack(problem.meas)
    if not specs:
        e, beta = residual(problem, noise, fixed, mask, z)
        return Fit([], float(e @ e), beta, 1, fixed)
    lo = np.array([p.lo for p in specs])
    hi = np.array([p.hi for p in specs])
    span = hi - lo

    def fun(theta):
        return residual(problem, noise, merge(fixed, assignment_from(specs, theta)), mask, z)[0]

    def jac(theta):
        f0 = fun(theta)
        cols = []
        for j in range(len(theta)):
            h = JAC_STEP * span[j]
            th = np.array(theta, dtype=float)
            if th[j] + h > hi[j]:
                h = -h
            th[j] += h
            cols.append((fun(th) - f0) / h)
        return np.column_stack(cols)

    def robust_cost(theta):
        e = fun(theta)
        return float(0.5 * F_SCALE ** 2 * np.sum(2.0 * (np.sqrt(1.0 + (e / F_SCALE) ** 2) - 1.0)))

    best: Fit | None = None
    for x0 in starts:
        x0 = np.clip(np.asarray(x0, dtype=float), lo + 1e-9 * span, hi - 1e-9 * span)
        if profile:
            x0 = _profile_pass(robust_cost, x0, specs, lo, hi, span)
        e, beta = residual(problem, noise, merge(fixed, assignment_from(specs, x0)), mask, z)
        if best is None or float(e @ e) < best.ssr:  # a start (grid point) may beat the robust optimum in SSR
            best = Fit([float(v) for v in x0], float(e @ e), beta, 1, merge(fixed, assignment_from(specs, x0)))
        if max_nfev <= 0:
            continue
        sol = least_squares(fun, x0, jac=jac, bounds=(lo, hi), loss=ROBUST_LOSS, f_scale=F_SCALE,
                            x_scale=span, max_nfev=max_nfev, xtol=1e-3, ftol=1e-5)
        e, beta = residual(problem, noise, merge(fixed, assignment_from(specs, sol.x)), mask, z)
        fit = Fit([float(v) for v in sol.x], float(e @ e), beta, int(sol.nfev),
                  merge(fixed, assignment_from(specs, sol.x)))
        if fit.ssr < best.ssr:
            best = fit
    return best


def _profile_pass(cost, x0: np.ndarray, specs: list[ParamSpec], lo, hi, span) -> np.ndarray:
    """One bounded Brent line search per gridded parameter between the grid neighbours of its start.

    Contact effects give narrow valleys (a backlash is often pinned to 1 % of its range) that a
    coarse grid straddles and a Gauss-Newton step from the grid point overshoots."""
    x = np.array(x0, dtype=float)
    for j, p in enumerate(specs):
        if not p.grid:
            continue  # calibration parameters: smooth, left to the least-squares steps
        below = [g for g in p.grid if g < x[j] - 1e-12]
        above = [g for g in p.grid if g > x[j] + 1e-12]
        a = max(below[-1] if below else lo[j], lo[j])
        b = min(above[0] if above else hi[j], hi[j])
        if b - a <= 1e-9 * span[j]:
            continue

        def along(v, j=j):
            th = x.copy()
            th[j] = v
            return cost(th)

        sol = minimize_scalar(along, bounds=(a, b), method="bounded",
                              options={"xatol": 2e-4 * span[j], "maxiter": 14})
        if sol.fun < along(x[j]):
            x[j] = float(np.clip(sol.x, lo[j] + 1e-9 * span[j], hi[j] - 1e-9 * span[j]))
    return x


def jacobian(problem: Problem, noise: NoiseModel, specs: list[ParamSpec], fit: Fit, fixed: dict,
             central: bool = True) -> np.ndarray:
    """d whitened residual / d parameter at the fit (local step: contact valleys are narrow; the sensor
    terms re-solved at each point, i.e. the variable-projection Jacobian); central or forward differences."""
    z = noise.stack(problem.meas)
    cols = []
    f0 = None if central else residual(problem, noise, merge(fixed, fit.assignment), None, z)[0]
    for j, p in enumerate(specs):
        if p.grid:  # a contact effect: a secant over 5 % (kinks make the local slope meaningless elsewhere)
            h = min(CI_STEP * p.span, SECANT * abs(fit.theta[j]) + 5e-3 * p.span)
        else:
            h = min(CI_STEP * p.span, CI_STEP * abs(fit.theta[j]) + 1e-3 * p.span)
        up, dn = list(fit.theta), list(fit.theta)
        if central:
            up[j] = min(p.hi, up[j] + h)
            dn[j] = max(p.lo, dn[j] - h)
            fu = residual(problem, noise, merge(fixed, assignment_from(specs, up)), None, z)[0]
            fd = residual(problem, noise, merge(fixed, assignment_from(specs, dn)), None, z)[0]
        else:
            up[j] = up[j] + h if up[j] + h <= p.hi else up[j] - h
            fu = residual(problem, noise, merge(fixed, assignment_from(specs, up)), None, z)[0]
            fd = f0
        cols.append((fu - fd) / (up[j] - dn[j]))
    n = len(z)
    return np.column_stack(cols) if cols else np.zeros((n, 0))


PROFILE_CHORDS = 4   # chord steps per profile point (one simulation each)


def refit_others(problem: Problem, noise: NoiseModel, specs: list[ParamSpec], theta: list[float], J: np.ndarray,
                 j: int, value: float, chords: int = PROFILE_CHORDS, z: np.ndarray | None = None) -> tuple[float, list[float]]:
    """Parameter j held at ``value``, the others re-fitted by chord iterations: damped Gauss-Newton steps on
    the optimum's Jacobian (its other columns), one simulation each, kept while they lower the SSR (a
    rejected step is tried once at half length); the sensor terms exactly at each. (SSR, parameters).

    One linear step is not enough along a contact's valley: on a drawn rig's load-path backlash (25 s,
    b_pb 0.4207 mm, fitted 0.4419) the one-step profile put the true value 1580 above the optimum's SSR
    (limit 47), the chord iterations 14 591 -> 2045 -> -1260 -> -1364 -> -1366, i.e. below it: the
    valley is narrow across and long along the calibration (disk-spring damping, load delay)."""
    from thsa_verify.verification.diagnosis.decision import gn_step   # (decision knows nothing of fitting)

    z = noise.stack(problem.meas) if z is None else z
    others = [k for k in range(len(specs)) if k != j]
    lo = np.array([specs[k].lo for k in others])
    hi = np.array([specs[k].hi for k in others])
    th = np.array(theta, dtype=float)
    th[j] = float(value)
    e = residual(problem, noise, assignment_from(specs, list(th)), None, z)[0]
    ssr = float(e @ e)
    if not others:
        return ssr, [float(v) for v in th]
    Jo = J[:, others]
    for _ in range(chords):
        step = gn_step(Jo, e)
        for frac in (1.0, 0.5):
            cand = th.copy()
            cand[others] = np.clip(th[others] + frac * step, lo, hi)
            e2 = residual(problem, noise, assignment_from(specs, list(cand)), None, z)[0]
            if float(e2 @ e2) < ssr * (1.0 - 1e-9):
                th, e, ssr = cand, e2, float(e2 @ e2)
                break
        else:
            break
    return ssr, [float(v) for v in th]


def profile_points(problem: Problem, noise: NoiseModel, specs: list[ParamSpec], fit: Fit, J: np.ndarray,
                   j: int, values: list[float]) -> list[tuple[float, list[float]]]:
    """Profile of parameter j at ``values``: [(SSR, parameters)] with the other parameters re-fitted by
    chord iterations (:func:`refit_others`) on the Jacobian at the optimum, the sensor terms exactly."""
    z = noise.stack(problem.meas)
    return [refit_others(problem, noise, specs, fit.theta, J, j, v, z=z) for v in values]


def _damped(J: np.ndarray, e: np.ndarray, damping: float = 0.05) -> np.ndarray:
    A = J.T @ J
    A = A + damping * np.diag(np.diag(A)) + 1e-12 * np.eye(A.shape[0])
    return np.linalg.solve(A, -J.T @ e)


def fit_candidate(problem: Problem, noise: NoiseModel, specs: list[ParamSpec], theta0: list[float], J0: np.ndarray,
                  own: list[ParamSpec], start: list[float], gate: float | None = None) -> tuple[Fit, np.ndarray | None]:
    """Fit a candidate's own parameters jointly with the current model's (``specs``, at ``theta0``, whose
    Jacobian there is ``J0``): a Brent line search per own parameter between its grid neighbours, the
    current parameters re-fitted at every trial by a damped Gauss-Newton step on ``J0`` (one simulation
    per trial, variable projection); then one full joint Gauss-Newton step on a fresh Jacobian. A candidate
    whose line search leaves the SSR above ``gate`` gains nothing worth the Jacobian: it is returned
    without one (its verdict is the line search's)."""
    z = noise.stack(problem.meas)
    lo0 = np.array([p.lo for p in specs])
    hi0 = np.array([p.hi for p in specs])
    k0 = len(specs)

    def corrected(x_own):
        th = list(theta0) + list(x_own)
        e = residual(problem, noise, assignment_from(specs + own, th), None, z)[0]
        if k0 == 0:
            return float(e @ e), np.zeros(0)
        d = _damped(J0, e)
        r = e + J0 @ d
        return float(r @ r), d

    x = np.array(start, dtype=float)
    for _pass in range(2 if len(own) > 1 else 1):
        for j, p in enumerate(own):
            below = [g for g in p.grid if g < x[j] - 1e-12]
            above = [g for g in p.grid if g > x[j] + 1e-12]
            # two full-grid steps either side: the grid the candidate was started from is every other value
            a = max(below[-2] if len(below) > 1 else p.lo, p.lo)
            b = min(above[1] if len(above) > 1 else p.hi, p.hi)
            if b - a <= 1e-9 * p.span:
                continue

            def along(v, j=j):
                xx = x.copy()
                xx[j] = v
                return corrected(xx)[0]

            sol = minimize_scalar(along, bounds=(a, b), method="bounded", options={"xatol": 2e-4 * p.span, "maxiter": 12})
            if sol.fun < along(x[j]):
                x[j] = float(np.clip(sol.x, p.lo, p.hi))
    s_lin, d = corrected(x)
    cal = np.clip(np.array(theta0, dtype=float) + d, lo0, hi0) if k0 else np.zeros(0)
    all_specs = list(specs) + list(own)
    th = list(cal) + list(x)
    e, beta = residual(problem, noise, assignment_from(all_specs, th), None, z)
    fit = Fit([float(v) for v in th], float(e @ e), beta, 0, assignment_from(all_specs, th))
    if gate is not None and own and s_lin > gate:
        return Fit(fit.theta, min(fit.ssr, s_lin), beta, 0, fit.assignment), None
    J = jacobian(problem, noise, all_specs, fit, {}, central=False)
    # one joint damped Gauss-Newton step, kept if it lowers the SSR
    lo = np.array([p.lo for p in all_specs])
    hi = np.array([p.hi for p in all_specs])
    th2 = np.clip(np.array(th) + _damped(J, e), lo, hi)
    e2, beta2 = residual(problem, noise, assignment_from(all_specs, list(th2)), None, z)
    if float(e2 @ e2) < fit.ssr:
        fit = Fit([float(v) for v in th2], float(e2 @ e2), beta2, 0, assignment_from(all_specs, list(th2)))
    return fit, J


def refit_from_start(problem: Problem, noise: NoiseModel, specs: list[ParamSpec], start: list[float],
                     own: list[ParamSpec], own_start: list[float], iters: int) -> tuple[Fit, np.ndarray]:
    """The calibration re-fitted with the effects in the model, from one of the calibration's own starts.

    A calibration fitted without an effect takes up part of it (on a single-reversal record the delays,
    the loop's phase margin and the efficiency absorb a third of a pawl clearance's delay), and every
    joint step from there is local: it stays in that compensating basin. From ``start`` (the
    calibration's values there) the effects' own parameters are line-searched with the calibration
    re-fitted linearly on its Jacobian at ``start`` (:func:`fit_candidate`), then Levenberg-Marquardt
    on everything."""
    if not own:
        return gauss_newton(problem, noise, specs, start, iters)
    _f0, J0 = gauss_newton(problem, noise, specs, start, 0)
    fit, _J = fit_candidate(problem, noise, specs, start, J0, own, own_start, None)
    return gauss_newton(problem, noise, list(specs) + list(own), fit.theta, iters)


CV_HALVINGS = 3   # a fold's simulated refit step is halved at most this often before it counts as no step


def simulated_folds(problem: Problem, noise: NoiseModel, specs: list[ParamSpec], theta: list[float], J: np.ndarray,
                    blocks: np.ndarray, folds: int, damping: float) -> np.ndarray:
    """Held-out whitened residual of every fold (stacked like the record), the model refitted without the
    fold by a simulated, step-controlled refit.

    The linearised check (decision.linear_cv) predicts each fold's held-out residual from one Gauss-Newton
    step on the full record's Jacobian. Where a parameter acts only inside one event (a contact's damping
    inside a backlash band at the record's single load reversal) that step can swing it far along a
    direction the training folds barely see, and its linear prediction on the held-out event is then
    meaningless. Here each fold's step (the same damped step, relative to the step the whole record would
    still take) is simulated and accepted as a Levenberg-Marquardt iteration would be, only if it lowers
    the training folds' SSR, else halved (at most CV_HALVINGS times; none accepted: the full-record values
    stand); the held-out residual is then that of the simulation. The sensor terms are fitted on the
    training folds only (bounded variable projection over the mask)."""
    from thsa_verify.verification.diagnosis.decision import gn_step   # (decision knows nothing of fitting)

    z = noise.stack(problem.meas)
    lo = np.array([p.lo for p in specs])
    hi = np.array([p.hi for p in specs])
    th0 = np.array(theta, dtype=float)
    Y0 = problem.predict(assignment_from(specs, list(th0)))
    e_full, _ = project(problem, noise, Y0, z)
    d_all = gn_step(J, e_full, damping) if J.shape[1] else np.zeros(0)
    r = np.zeros_like(e_full)
    for j in range(folds):
        ho = blocks == j
        train = ~ho
        best, _ = project(problem, noise, Y0, z, train)
        best_train = float(best[train] @ best[train])
        if J.shape[1]:
            d = gn_step(J[train], e_full[train], damping) - d_all
            for h in range(CV_HALVINGS + 1):
                th = np.clip(th0 + d * 0.5 ** h, lo, hi)
                e, _ = project(problem, noise, problem.predict(assignment_from(specs, list(th))), z, train)
                if float(e[train] @ e[train]) < best_train:
                    best, best_train = e, float(e[train] @ e[train])
                    break
        r[ho] = best[ho]
    return r


def simulated_cv(problem: Problem, noise: NoiseModel, specs: list[ParamSpec], theta: list[float], J: np.ndarray,
                 blocks: np.ndarray, folds: int, damping: float) -> list[float]:
    """Held-out SSR of each fold under :func:`simulated_folds`."""
    r = simulated_folds(problem, noise, specs, theta, J, blocks, folds, damping)
    return [float(r[blocks == j] @ r[blocks == j]) for j in range(folds)]


# ---------------------------------------------------------------- worker processes
_PROBLEM: Problem | None = None


def _init_worker(measured: Measured, base: Config, cal: Calibration, dt: float, load_bw: float | None) -> None:
    global _PROBLEM
    _PROBLEM = Problem(measured, base, cal, dt, load_bw)
    _PROBLEM.predict({})  # compile / load the kernel and cache the base replay


def _predict_task(assignment):
    return _PROBLEM.predict(assignment)


def _refine_task(args):
    noise, specs, fixed, starts, mask, max_nfev, want_jac = args
    fit = refine(_PROBLEM, noise, specs, fixed, starts, mask, max_nfev, profile=mask is None and max_nfev > 0)
    J = jacobian(_PROBLEM, noise, specs, fit, fixed, central=False) if want_jac else None
    return fit, J


def gauss_newton(problem: Problem, noise: NoiseModel, specs: list[ParamSpec], theta: list[float], iters: int) -> tuple[Fit, np.ndarray]:
    """Levenberg-Marquardt iterations on the Gaussian SSR from ``theta`` (forward-difference Jacobian,
    damping raised on a rejected step); returns the fit and the Jacobian at it."""
    z = noise.stack(problem.meas)
    lo = np.array([p.lo for p in specs])
    hi = np.array([p.hi for p in specs])
    th = np.array(theta, dtype=float)
    e, beta = residual(problem, noise, assignment_from(specs, list(th)), None, z)
    fit = Fit(list(map(float, th)), float(e @ e), beta, 0, assignment_from(specs, list(th)))
    J = jacobian(problem, noise, specs, fit, {}, central=False)
    lam = 0.05
    for _ in range(iters):
        if not specs:
            break
        cand = np.clip(th + _damped(J, e, lam), lo, hi)
        e2, beta2 = residual(problem, noise, assignment_from(specs, list(cand)), None, z)
        if float(e2 @ e2) < fit.ssr * (1 - 1e-6):
            th, e = cand, e2
            fit = Fit(list(map(float, th)), float(e @ e), beta2, 0, assignment_from(specs, list(th)))
            J = jacobian(problem, noise, specs, fit, {}, central=False)
            lam = max(lam / 3.0, 1e-3)
        else:
            lam *= 10.0
    return fit, J


def _gn_task(args):
    noise, specs, theta, iters = args
    return gauss_newton(_PROBLEM, noise, specs, theta, iters)


def _refit_task(args):
    return refit_from_start(_PROBLEM, *args)


def _candidate_task(args):
    noise, specs, theta0, J0, own, start, gate = args
    return fit_candidate(_PROBLEM, noise, specs, theta0, J0, own, start, gate)


def _simcv_task(args):
    return simulated_cv(_PROBLEM, *args)


def _simfolds_task(args):
    return simulated_folds(_PROBLEM, *args)


def _jac_task(args):
    noise, specs, fit = args
    return jacobian(_PROBLEM, noise, specs, fit, {}, central=False)


def _profile_task(args):
    noise, specs, fit, J, j, values = args
    return profile_points(_PROBLEM, noise, specs, fit, J, j, values)


class Engine:
    """The problem in this process plus a pool of worker processes that each hold a copy."""

    def __init__(self, measured: Measured, base: Config, cal: Calibration, dt: float = FIT_DT, jobs: int | None = None,
                 load_bw: float | None = DEFAULT_LOAD_BANDWIDTH_HZ):
        self.problem = Problem(measured, base, cal, dt, load_bw)
        self.problem.predict({})
        self.jobs = max(1, min(jobs or os.cpu_count() or 1, 2 if jobs is None else jobs))
        self._pool = None
        if self.jobs > 1:
            ctx = multiprocessing.get_context("fork")
            self._pool = ProcessPoolExecutor(self.jobs, mp_context=ctx, initializer=_init_worker,
                                             initargs=(measured, base, cal, dt, load_bw))

    def _map(self, fn, items, chunksize=1):
        if self._pool is None:
            global _PROBLEM
            _PROBLEM = self.problem
            return [fn(t) for t in items]
        return list(self._pool.map(fn, items, chunksize=chunksize))

    def predict_many(self, assignments: list[dict]) -> list[np.ndarray]:
        todo = [a for a in assignments if key(a) not in self.problem._cache]
        out = self._map(_predict_task, todo, max(1, len(todo) // (4 * self.jobs)))
        for a, Y in zip(todo, out):  # keep them here too: later residuals need no re-run
            self.problem.remember(a, Y)
        return [self.problem.predict(a) for a in assignments]

    def refine_many(self, tasks: list[tuple]) -> list[tuple]:
        return self._map(_refine_task, tasks)

    def gn_many(self, tasks: list[tuple]) -> list[tuple]:
        return self._map(_gn_task, tasks)

    def refit_many(self, tasks: list[tuple]) -> list[tuple]:
        return self._map(_refit_task, tasks)

    def candidates_many(self, tasks: list[tuple]) -> list[tuple]:
        return self._map(_candidate_task, tasks)

    def simulated_cv_many(self, tasks: list[tuple]) -> list[list[float]]:
        return self._map(_simcv_task, tasks)

    def simulated_folds_many(self, tasks: list[tuple]) -> list[np.ndarray]:
        return self._map(_simfolds_task, tasks)

    def jacobian_many(self, tasks: list[tuple]) -> list[np.ndarray]:
        return self._map(_jac_task, tasks)

    def profile_many(self, tasks: list[tuple]) -> list[list[tuple[float, list[float]]]]:
        return self._map(_profile_task, tasks)

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
