"""Compiled integration of one run for stiff stretches: Radau IIA of order 5, located switches.

Same contract as :func:`airsusp.engine.batch_integrator.advance` (same
signature, same hybrid semantics, same samples), with the three-stage
Radau IIA collocation method (:mod:`airsusp.engine.tableau`, after Hairer
and Wanner's RADAU5) in place of Dormand-Prince. With the valve open and
the pressures nearly equal, the orifice conductance makes the pressure
equalisation stiff (an eigenvalue of about -2000 1/s for the default set,
from the regularised laminar slope of
:func:`~airsusp.physics.orifice.orifice_mass_flow`): an explicit method is
held at steps of about 1.6 ms by stability alone; this L-stable, stiffly
accurate method is not, and its steps follow the accuracy of the slow
motion (measured at 0.5 Hz on the default set: 110 steps per input period
against Dormand-Prince's 1200).

Each step solves the collocation equations by a simplified Newton
iteration (Hairer and Wanner 1996, IV.8): the Jacobian ``df/dy`` by forward
differences of the model's own right-hand side (n evaluations), kept from
step to step while Newton converges fast; the LU factorisations of one real
system of the state's size and of the complex one (in its real form, of
twice the size)
factorisation of the state's size per step; three evaluations per Newton
iteration, started from the previous step's collocation polynomial. The
collocation polynomial is also the dense output, for the output samples and
to locate switch instants; the state at a located switch is then recomputed
by a step of exactly that length, so the restart state has the method's
own accuracy.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from airsusp.engine.batch_integrator import (
    EVALUATIONS,
    REJECTED,
    STEPS,
    begin,
    derivative,
    fill_samples,
    finish,
    mode_of,
    polynomial_point,
    record_violation,
    restart_at_switch,
    switch_in_step,
    trial_step,
)
from airsusp.engine.tableau import RADAU_C as _C
from airsusp.engine.tableau import RADAU_E as _E
from airsusp.engine.tableau import RADAU_MU_COMPLEX as _MU_COMPLEX
from airsusp.engine.tableau import RADAU_MU_REAL as _MU_REAL
from airsusp.engine.tableau import RADAU_P as _P
from airsusp.engine.tableau import RADAU_T as _T
from airsusp.engine.tableau import RADAU_TI as _TI
from airsusp.errors import STATUS_NONFINITE

__all__ = ["advance_radau"]


_NEWTON_MAXITER = 6
#: Newton stops when its estimated remaining error is below this fraction of
#: the local error tolerance (Hairer and Wanner's kappa).
_NEWTON_TOL = 0.03
_SAFETY = 0.9
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0
#: Keep the Jacobian while Newton contracts at least this fast [-].
_SLOW_CONVERGENCE = 1e-3

# Outcomes of the Newton iteration.
_CONVERGED = 0
_DIVERGED = 1


@njit(cache=True, _nrt=False)
def _lu_factor(a, pivots):
    """LU factorisation with partial pivoting in place; False if singular."""
    n = a.shape[0]
    for k in range(n):
        p = k
        largest = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > largest:
                largest = abs(a[i, k])
                p = i
        pivots[k] = p
        if not largest > 0.0 or not math.isfinite(largest):
            return False
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
        for i in range(k + 1, n):
            a[i, k] /= a[k, k]
            for j in range(k + 1, n):
                a[i, j] -= a[i, k] * a[k, j]
    return True


@njit(cache=True, _nrt=False)
def _lu_solve(lu, pivots, b):
    """Solve with the factors of :func:`_lu_factor`, in place of b."""
    n = b.shape[0]
    for i in range(n):
        p = pivots[i]
        if p != i:
            b[i], b[p] = b[p], b[i]
    for i in range(n):
        acc = b[i]
        for j in range(i):
            acc -= lu[i, j] * b[j]
        b[i] = acc
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for j in range(i + 1, n):
            acc -= lu[i, j] * b[j]
        b[i] = acc / lu[i, i]


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def _jacobian(problem, t, y, f0, mode, atol, jac, probe, fprobe):
    """Forward-difference df/dy at (t, y); returns a status."""
    n = y.shape[0]
    root_eps = 1.4901161193847656e-08
    for j in range(n):
        for i in range(n):
            probe[i] = y[i]
        delta = root_eps * max(abs(y[j]), 1e4 * atol[j])
        probe[j] = y[j] + delta
        delta = probe[j] - y[j]
        status = derivative(problem, t, probe, fprobe, mode)
        if status != 0:
            return status
        for i in range(n):
            jac[i, j] = (fprobe[i] - f0[i]) / delta
    return 0


@njit(cache=True, _nrt=False)
def _factorise(jac, h, lu_real, pivots_real, lu_pair, pivots_pair):
    """LU of (MU_REAL/h I - J) and of (MU_COMPLEX/h I - J); False if singular.

    The complex matrix ``A + i c I`` (``A = Re(MU_COMPLEX)/h I - J``,
    ``c = Im(MU_COMPLEX)/h``) is factorised in its real form
    ``[[A, -c I], [c I, A]]`` (unknowns: real parts, then imaginary parts).
    """
    n = jac.shape[0]
    real_part = _MU_COMPLEX.real / h
    imaginary_part = _MU_COMPLEX.imag / h
    for i in range(n):
        for j in range(n):
            lu_real[i, j] = -jac[i, j]
            lu_pair[i, j] = -jac[i, j]
            lu_pair[n + i, n + j] = -jac[i, j]
            lu_pair[i, n + j] = 0.0
            lu_pair[n + i, j] = 0.0
        lu_real[i, i] += _MU_REAL / h
        lu_pair[i, i] += real_part
        lu_pair[n + i, n + i] += real_part
        lu_pair[i, n + i] = -imaginary_part
        lu_pair[n + i, i] = imaginary_part
    if not _lu_factor(lu_real, pivots_real):
        return False
    return _lu_factor(lu_pair, pivots_pair)


@njit(cache=True, _nrt=False)
def _scaled_rms(v, weights):
    """Root mean square of v / weights (per state) over all its entries [-]."""
    rows, n = v.shape
    total = 0.0
    for r in range(rows):
        for i in range(n):
            total += (v[r, i] / weights[i]) ** 2
    return math.sqrt(total / (rows * n))


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def _newton(problem, t, y, h, Z, W, F, dW, weights, lu_real, pivots_real, lu_pair,
            pivots_pair, mode, eta, stage, rhs_real, rhs_pair, counters):
    """Simplified Newton iteration on the collocation equations from the guess Z.

    Returns (outcome, iterations, contraction rate, eta for the next step,
    status). ``eta`` carries the previous convergence rate so that a first
    iteration that is already small enough can stop (Hairer and Wanner).
    """
    n = y.shape[0]
    m_real = _MU_REAL / h
    alpha = _MU_COMPLEX.real / h
    beta = -_MU_COMPLEX.imag / h
    for r in range(3):
        for i in range(n):
            W[r, i] = _TI[r, 0] * Z[0, i] + _TI[r, 1] * Z[1, i] + _TI[r, 2] * Z[2, i]
    previous = -1.0
    rate = 0.0
    eta = max(eta, 2.220446049250313e-16) ** 0.8
    for k in range(_NEWTON_MAXITER):
        for s in range(3):
            for i in range(n):
                stage[i] = y[i] + Z[s, i]
            status = derivative(problem, t + _C[s] * h, stage, F[s], mode)
            counters[EVALUATIONS] += 1
            if status != 0:
                return _DIVERGED, k + 1, rate, eta, status
        for i in range(n):
            rhs_real[i] = (_TI[0, 0] * F[0, i] + _TI[0, 1] * F[1, i] + _TI[0, 2] * F[2, i]
                           - m_real * W[0, i])
            # (TI_1 + i TI_2) F - (MU_COMPLEX/h) (W_1 + i W_2), real and imaginary parts
            rhs_pair[i] = (_TI[1, 0] * F[0, i] + _TI[1, 1] * F[1, i] + _TI[1, 2] * F[2, i]
                           - alpha * W[1, i] - beta * W[2, i])
            rhs_pair[n + i] = (_TI[2, 0] * F[0, i] + _TI[2, 1] * F[1, i] + _TI[2, 2] * F[2, i]
                               - alpha * W[2, i] + beta * W[1, i])
        _lu_solve(lu_real, pivots_real, rhs_real)
        _lu_solve(lu_pair, pivots_pair, rhs_pair)
        for i in range(n):
            dW[0, i] = rhs_real[i]
            dW[1, i] = rhs_pair[i]
            dW[2, i] = rhs_pair[n + i]
        size = _scaled_rms(dW, weights)
        if not math.isfinite(size):
            return _DIVERGED, k + 1, rate, eta, 0
        if previous >= 0.0:
            rate = size / previous
            if rate >= 1.0 or rate ** (_NEWTON_MAXITER - k) / (1.0 - rate) * size > _NEWTON_TOL:
                return _DIVERGED, k + 1, rate, eta, 0
            eta = rate / (1.0 - rate)
        for r in range(3):
            for i in range(n):
                W[r, i] += dW[r, i]
        for r in range(3):
            for i in range(n):
                Z[r, i] = _T[r, 0] * W[0, i] + _T[r, 1] * W[1, i] + _T[r, 2] * W[2, i]
        if size == 0.0 or eta * size <= _NEWTON_TOL:
            return _CONVERGED, k + 1, rate, eta, 0
        previous = size
    return _DIVERGED, _NEWTON_MAXITER, rate, eta, 0


@njit(cache=True, _nrt=False)
def _polynomial(Z, D):
    """The collocation polynomial as powers of theta: D = (Z^T P)^T, D[3] = 0.

    For :func:`~airsusp.engine.batch_integrator.polynomial_point`.
    """
    n = Z.shape[1]
    for k in range(3):
        for i in range(n):
            D[k, i] = Z[0, i] * _P[0, k] + Z[1, i] * _P[1, k] + Z[2, i] * _P[2, k]
    for i in range(n):
        D[3, i] = 0.0


@njit(cache=True, _nrt=False)
def _guess(y_old, D, h_old, t_old, t, h, y, Z):
    """Stage increments predicted by the last step's polynomial (zero if none)."""
    n = y.shape[0]
    for s in range(3):
        if h_old > 0.0:
            polynomial_point(y_old, D, (t + _C[s] * h - t_old) / h_old, Z[s])
            for i in range(n):
                Z[s, i] -= y[i]
        else:
            for i in range(n):
                Z[s, i] = 0.0


@njit(cache=True, _nrt=False)
def _predict(h, h_old, err, err_old):
    """Step factor from the error (Gustafsson's predictive controller, HW IV.8 (8.25))."""
    if err == 0.0:
        return _MAX_FACTOR
    multiplier = 1.0
    if h_old > 0.0 and err_old > 0.0:
        multiplier = h / h_old * (err_old / err) ** 0.25
    return min(1.0, multiplier) * err ** -0.25


@njit(cache=True, no_cpython_wrapper=True)
def advance_radau(problem, switching, fresh, t, t_end, y, K, work, h, signs, rtol, atol,
                  h_max, sample_times, samples, next_sample, counters, max_steps, violation):
    """Integrate one run from t to exactly t_end with Radau IIA (order 5).

    Same parameters and returns as
    :func:`airsusp.engine.batch_integrator.advance` (``K`` row 0: f(t, y);
    ``work`` rows: scratch).
    """
    n = y.shape[0]
    f0 = K[0]
    y_new = work[0]
    stage = work[1]
    probe = work[2]
    fprobe = work[3]
    Z = np.empty((3, n))
    W = np.empty((3, n))
    F = np.empty((3, n))
    dW = np.empty((3, n))
    D = np.zeros((4, n))
    weights = np.empty(n)
    y_old = np.empty(n)
    error = np.empty((1, n))
    jac = np.empty((n, n))
    lu_real = np.empty((n, n))
    lu_pair = np.empty((2 * n, 2 * n))
    pivots_real = np.empty(n, np.int64)
    pivots_pair = np.empty(2 * n, np.int64)
    rhs_real = np.empty(n)
    rhs_pair = np.empty(2 * n)
    mode = mode_of(signs) if switching else 0
    next_sample, status = begin(problem, fresh, t, y, f0, mode, sample_times, samples,
                                next_sample, counters, violation)
    if status != 0:
        return t, h, next_sample, status
    last_switch = -1e300
    rapid = np.int64(0)  # not a literal (one specialisation of restart_at_switch)
    need_jacobian = True
    current_jacobian = False
    eta = 1.0
    h_old = 0.0
    err_old = 0.0
    t_old = t
    h_previous = 0.0  # length of the last accepted step, 0 after a restart
    rejected = False
    steps = np.int64(0)  # not a literal (one specialisation of trial_step)
    while t < t_end:
        h, h_try, last, status = trial_step(h, h_max, t, t_end, steps, max_steps, y, violation)
        if status != 0:
            return t, h, next_sample, status
        steps += 1
        if need_jacobian:
            status = _jacobian(problem, t, y, f0, mode, atol, jac, probe, fprobe)
            counters[EVALUATIONS] += n
            if status != 0:
                record_violation(violation, t, y)
                return t, h, next_sample, status
            need_jacobian = False
            current_jacobian = True
        if not _factorise(jac, h_try, lu_real, pivots_real, lu_pair, pivots_pair):
            h = 0.5 * h_try
            counters[REJECTED] += 1
            continue
        for i in range(n):
            weights[i] = atol[i] + rtol * abs(y[i])
        _guess(y_old, D, h_previous, t_old, t, h_try, y, Z)
        outcome, iterations, rate, eta, status = _newton(
            problem, t, y, h_try, Z, W, F, dW, weights, lu_real, pivots_real, lu_pair,
            pivots_pair, mode, eta, stage, rhs_real, rhs_pair, counters)
        if outcome != _CONVERGED:
            counters[REJECTED] += 1
            if status == 0 and not current_jacobian:
                # Slow or no convergence with an old Jacobian: a fresh one first.
                need_jacobian = True
                continue
            if h_try <= 1e-13 * max(1.0, abs(t)):
                record_violation(violation, t + h_try, stage)
                return t, h_try, next_sample, status if status > 0 else STATUS_NONFINITE
            h = 0.5 * h_try
            eta = 1.0
            continue
        # Error estimate (HW IV.8 (8.20)); after a rejection, once improved.
        for i in range(n):
            y_new[i] = y[i] + Z[2, i]
            error[0, i] = f0[i] + (_E[0] * Z[0, i] + _E[1] * Z[1, i] + _E[2] * Z[2, i]) / h_try
        ze = rhs_real
        for i in range(n):
            ze[i] = error[0, i] - f0[i]
        for i in range(n):
            weights[i] = atol[i] + rtol * max(abs(y[i]), abs(y_new[i]))
        _lu_solve(lu_real, pivots_real, error[0])
        err = _scaled_rms(error, weights)
        if rejected and err > 1.0:
            for i in range(n):
                probe[i] = y[i] + error[0, i]
            status = derivative(problem, t, probe, fprobe, mode)
            counters[EVALUATIONS] += 1
            if status == 0:
                for i in range(n):
                    error[0, i] = fprobe[i] + ze[i]
                _lu_solve(lu_real, pivots_real, error[0])
                err = _scaled_rms(error, weights)
        safety = _SAFETY * (2 * _NEWTON_MAXITER + 1) / (2 * _NEWTON_MAXITER + iterations)
        if not err <= 1.0:
            counters[REJECTED] += 1
            rejected = True
            factor = _predict(h_try, h_old, err, err_old) if math.isfinite(err) else _MIN_FACTOR
            h = h_try * max(_MIN_FACTOR, safety * factor)
            if h <= 1e-13 * max(1.0, abs(t)):
                record_violation(violation, t, y)
                return t, h, next_sample, STATUS_NONFINITE
            continue
        rejected = False
        counters[STEPS] += 1
        factor = min(_MAX_FACTOR, safety * _predict(h_try, h_old, err, err_old))
        h_next = h_try * factor
        if last and h_next < h:
            h_next = h
        h_old = h_try
        err_old = err
        _polynomial(Z, D)
        status = derivative(problem, t + h_try, y_new, fprobe, mode)
        counters[EVALUATIONS] += 1
        if status != 0:
            record_violation(violation, t + h_try, y_new)
            return t, h_try, next_sample, status
        which, theta_switch, theta_second, t_switch = switch_in_step(
            problem, switching, y, D, y_new, t, h_try, t_end, last, signs, probe)
        if which >= 0:
            next_sample = fill_samples(y, D, t, h_try, t_switch, y_new, np.inf, sample_times,
                                       samples, next_sample)
            # The state at the switch from a step of exactly that length.
            h_switch = t_switch - t
            polynomial_point(y, D, theta_switch, y_new)
            if h_switch > 0.0 and _factorise(jac, h_switch, lu_real, pivots_real, lu_pair,
                                              pivots_pair):
                _guess(y, D, h_try, t, t, h_switch, y, Z)
                outcome, _, _, _, status = _newton(
                    problem, t, y, h_switch, Z, W, F, dW, weights, lu_real, pivots_real,
                    lu_pair, pivots_pair, mode, eta, stage, rhs_real, rhs_pair,
                    counters)
                if outcome == _CONVERGED:
                    for i in range(n):
                        y_new[i] = y[i] + Z[2, i]
            mode, rapid, status = restart_at_switch(problem, t_switch, y_new, y, f0, signs,
                                                    which, theta_switch, theta_second, h_try,
                                                    mode, counters, last_switch, rapid,
                                                    violation)
            t = last_switch = t_switch
            if status != 0:
                return t, h_next, next_sample, status
            # The right-hand side changed: a new Jacobian, no prediction.
            need_jacobian = True
            h_previous = 0.0
            h_old = 0.0
            err_old = 0.0
            eta = 1.0
            h = max(h_next, 1e-9)
            continue
        t_new = t_end if last else t + h_try
        next_sample = fill_samples(y, D, t, h_try, t_new, y_new, t_end if last else np.inf,
                                   sample_times, samples, next_sample)
        for i in range(n):
            y_old[i] = y[i]
            y[i] = y_new[i]
            f0[i] = fprobe[i]
        t_old = t
        h_previous = h_try
        t = t_new
        # Keep the Jacobian while Newton converges fast (HW IV.8).
        current_jacobian = False
        if iterations > 2 and rate > _SLOW_CONVERGENCE:
            need_jacobian = True
        h = h_next
    return t, h, next_sample, finish(problem, t, y, work[3], counters, violation)
