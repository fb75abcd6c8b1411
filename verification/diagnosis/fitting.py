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
from scipy.optimize import least_squares, minimize_scalar

from thsa_verify.model.params import Config
from thsa_verify.model.scenario import Scenario

from thsa_verify.verification.diagnosis.candidates import ParamSpec, assignment_from, key, merge
from thsa_verify.verification.diagnosis.data import Measured
from thsa_verify.verification.diagnosis.noise import NoiseModel
from thsa_verify.verification.errors import SimulationDiverged as VerifyDiverged
from thsa_verify.verification.diagnosis.replay import FIT_CHANNELS, FIT_DT, configure, replay, scenario_for

ROBUST_LOSS = "soft_l1"
F_SCALE = 3.0          # whitened units: residual samples beyond ~3 sigma count less (robust loss)
JAC_STEP = 0.005       # forward-difference step, fraction of the parameter's physical range
CI_STEP = 0.01         # central-difference step for the Jacobian-based intervals
CACHE = 256
DIVERGED_OFFSET = 1e3  # mm/s and A added to the outputs of a diverging candidate configuration


class Problem:
    """The measured record, its replay scenario and the base configuration; predicts outputs."""

    def __init__(self, measured: Measured, base: Config, dt: float = FIT_DT):
        self.measured = measured
        self.base = base
        self.dt = dt
        self.scenario: Scenario = scenario_for(measured)
        self.meas = np.vstack([measured[ch] for ch in FIT_CHANNELS])
        self._cache: OrderedDict = OrderedDict()
        self.n_sims = 0

    @property
    def n(self) -> int:
        return self.meas.shape[1]

    def predict(self, assignment: dict) -> np.ndarray:
        k = key(assignment)
        if k in self._cache:
            self._cache.move_to_end(k)
            return self._cache[k]
        try:
            rep = replay(configure(self.base, assignment), self.measured, self.scenario, self.dt)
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


def sensor_basis(noise: NoiseModel, Y: np.ndarray) -> np.ndarray:
    """Whitened columns of the current-sensor nuisance: (gain - 1) * I_model + offset."""
    zero = np.zeros_like(Y[0])
    i = FIT_CHANNELS.index("motor_current_A")
    cols = []
    for col in (Y[i], np.ones_like(Y[i])):
        rows = [zero] * len(FIT_CHANNELS)
        rows[i] = col
        cols.append(noise.stack(np.vstack(rows)))
    return np.column_stack(cols)


def residual(problem: Problem, noise: NoiseModel, assignment: dict, sensor: bool, mask=None, z=None):
    """Whitened residual (over ``mask`` if given) and the sensor coefficients (gain - 1, offset)."""
    Y = problem.predict(assignment)
    z = noise.stack(problem.meas) if z is None else z
    e = z - noise.stack(Y)
    beta = np.zeros(2)
    if sensor:
        B = sensor_basis(noise, Y)
        Bm, em = (B, e) if mask is None else (B[mask], e[mask])
        beta, *_ = np.linalg.lstsq(Bm, em, rcond=None)
        e = e - B @ beta
    return (e if mask is None else e[mask]), beta


@dataclass
class Fit:
    theta: list[float]
    ssr: float             # Gaussian sum of squares of the whitened residual (over the fit's mask)
    beta: list[float]      # sensor (gain - 1, offset) when the model has the sensor nuisance
    nfev: int
    assignment: dict


def refine(problem: Problem, noise: NoiseModel, specs: list[ParamSpec], fixed: dict, sensor: bool,
           starts: list[list[float]], mask=None, max_nfev: int = 30, profile: bool = True) -> Fit:
    """Bounded robust least squares from each start; the best (lowest Gaussian SSR) fit wins."""
    z = noise.stack(problem.meas)
    if not specs:
        e, beta = residual(problem, noise, fixed, sensor, mask, z)
        return Fit([], float(e @ e), list(map(float, beta)), 1, fixed)
    lo = np.array([p.lo for p in specs])
    hi = np.array([p.hi for p in specs])
    span = hi - lo

    def fun(theta):
        return residual(problem, noise, merge(fixed, assignment_from(specs, theta)), sensor, mask, z)[0]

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
        e, beta = residual(problem, noise, merge(fixed, assignment_from(specs, x0)), sensor, mask, z)
        if best is None or float(e @ e) < best.ssr:  # a start (grid point) may beat the robust optimum in SSR
            best = Fit([float(v) for v in x0], float(e @ e), list(map(float, beta)), 1,
                       merge(fixed, assignment_from(specs, x0)))
        sol = least_squares(fun, x0, jac=jac, bounds=(lo, hi), loss=ROBUST_LOSS, f_scale=F_SCALE,
                            x_scale=span, max_nfev=max_nfev, xtol=1e-3, ftol=1e-5)
        e, beta = residual(problem, noise, merge(fixed, assignment_from(specs, sol.x)), sensor, mask, z)
        fit = Fit([float(v) for v in sol.x], float(e @ e), list(map(float, beta)), int(sol.nfev),
                  merge(fixed, assignment_from(specs, sol.x)))
        if best is None or fit.ssr < best.ssr:
            best = fit
    return best


def _profile_pass(cost, x0: np.ndarray, specs: list[ParamSpec], lo, hi, span) -> np.ndarray:
    """One bounded Brent line search per parameter between the grid neighbours of its start.

    Contact effects give narrow valleys (a backlash is often pinned to 1 % of its range) that a
    coarse grid straddles and a Gauss-Newton step from the grid point overshoots."""
    x = np.array(x0, dtype=float)
    for j, p in enumerate(specs):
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


def covariance(problem: Problem, noise: NoiseModel, specs: list[ParamSpec], fit: Fit, fixed: dict, sensor: bool):
    """Jacobian-based covariance of (theta..., [gain - 1, offset]) at the fit, scaled by SSR / (n - k),
    and the Jacobian itself (d whitened residual / d parameter)."""
    z = noise.stack(problem.meas)
    cols = []
    for j, p in enumerate(specs):
        h = min(CI_STEP * p.span, CI_STEP * abs(fit.theta[j]) + 1e-4 * p.span)  # local: contact valleys are narrow
        up = list(fit.theta)
        dn = list(fit.theta)
        up[j] = min(p.hi, up[j] + h)
        dn[j] = max(p.lo, dn[j] - h)
        fu = _fixed_beta_residual(problem, noise, merge(fixed, assignment_from(specs, up)), sensor, fit.beta, z)
        fd = _fixed_beta_residual(problem, noise, merge(fixed, assignment_from(specs, dn)), sensor, fit.beta, z)
        cols.append((fu - fd) / (up[j] - dn[j]))
    if sensor:
        B = sensor_basis(noise, problem.predict(fit.assignment))
        cols.extend([-B[:, 0], -B[:, 1]])
    J = np.column_stack(cols)
    k = J.shape[1]
    s2 = fit.ssr / max(len(z) - k, 1)
    try:
        cov = np.linalg.inv(J.T @ J) * s2
    except np.linalg.LinAlgError:
        cov = np.full((k, k), np.inf)
    return cov, J


def _fixed_beta_residual(problem, noise, assignment, sensor, beta, z):
    Y = problem.predict(assignment)
    e = z - noise.stack(Y)
    if sensor:
        e = e - sensor_basis(noise, Y) @ np.asarray(beta)
    return e


# ---------------------------------------------------------------- worker processes
_PROBLEM: Problem | None = None


def _init_worker(measured: Measured, base: Config, dt: float) -> None:
    global _PROBLEM
    _PROBLEM = Problem(measured, base, dt)
    _PROBLEM.predict({})  # compile / load the kernel and cache the base replay


def _predict_task(assignment):
    return _PROBLEM.predict(assignment)


def _refine_task(args):
    noise, specs, fixed, sensor, starts, mask, max_nfev, want_cov = args
    # a fit on a fold's training blocks starts at the full-record optimum: no line search needed
    fit = refine(_PROBLEM, noise, specs, fixed, sensor, starts, mask, max_nfev, profile=mask is None)
    cov, J = covariance(_PROBLEM, noise, specs, fit, fixed, sensor) if want_cov else (None, None)
    return fit, cov, J


def heldout_ssr(problem: Problem, noise: NoiseModel, specs, sensor: bool, start, train: np.ndarray, max_nfev: int) -> float:
    """Refit on the training samples (from ``start``), return the SSR on the others."""
    fit = refine(problem, noise, specs, {}, sensor, [list(start)], train, max_nfev, profile=False)
    e = _fixed_beta_residual(problem, noise, fit.assignment, sensor, fit.beta, noise.stack(problem.meas))
    held = e[~train]
    return float(held @ held)


def _cv_task(args):
    noise, specs, sensor, start, train, max_nfev = args
    return heldout_ssr(_PROBLEM, noise, specs, sensor, start, train, max_nfev)


class Engine:
    """The problem in this process plus a pool of worker processes that each hold a copy."""

    def __init__(self, measured: Measured, base: Config, dt: float = FIT_DT, jobs: int | None = None):
        self.problem = Problem(measured, base, dt)
        self.problem.predict({})
        self.jobs = max(1, min(jobs or os.cpu_count() or 1, 2 if jobs is None else jobs))
        self._pool = None
        if self.jobs > 1:
            ctx = multiprocessing.get_context("fork")
            self._pool = ProcessPoolExecutor(self.jobs, mp_context=ctx, initializer=_init_worker,
                                             initargs=(measured, base, dt))

    def predict_many(self, assignments: list[dict]) -> list[np.ndarray]:
        if self._pool is None:
            return [self.problem.predict(a) for a in assignments]
        out = list(self._pool.map(_predict_task, assignments, chunksize=max(1, len(assignments) // (4 * self.jobs))))
        for a, Y in zip(assignments, out):  # keep them here too: later residuals need no re-run
            self.problem.remember(a, Y)
        return out

    def refine_many(self, tasks: list[tuple]) -> list[tuple]:
        if self._pool is None:
            global _PROBLEM
            _PROBLEM = self.problem
            return [_refine_task(t) for t in tasks]
        return list(self._pool.map(_refine_task, tasks))

    def cv_many(self, tasks: list[tuple]) -> list[float]:
        if self._pool is None:
            global _PROBLEM
            _PROBLEM = self.problem
            return [_cv_task(t) for t in tasks]
        return list(self._pool.map(_cv_task, tasks))

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
