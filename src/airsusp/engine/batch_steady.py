"""Compiled steady-state search of one run: settling, Newton shooting, classification.

The semantics are the reference engine's (docs/model.md section 6,
:func:`~airsusp.engine.reference.steady_state_reference`): the response is
periodic with multiple ``k`` when the state at the input-period boundaries
repeats after ``k`` periods; the smallest such ``k <= max_multiple`` is
reported, 0 (not periodic) when none settles within ``max_time``. What
differs is how little is integrated to find it.

The run is integrated forward period by period, its samples and boundary
states kept as in the reference. At each boundary:

1. **Settled?** :func:`~airsusp.engine.periodicity.detect_period_multiple`,
   the reference's own test, on the boundary states.
2. **Extrapolate?** Reduced rank extrapolation of the last ``q + 2``
   boundary states (q = number of modes off the conserved quantities) to
   the fixed point of the period map; accepted when one period integrated
   from there closes on itself. Cuts the settling of strongly damped runs
   (low frequencies) from 10-14 periods to 6-7.
3. **Shoot?** Newton's method on the k-period map ``x -> F^k(x)`` from the
   current boundary state, when that is cheaper than settling: right after
   ``min_periods`` for k = 1 when ``(n + 5) k T`` is well below the typical
   settling time; for any k once the lag-k differences contract, but too
   slowly; and for k = 1 when lag 1 does not contract (to learn whether the
   forced orbit is stable). The Jacobian of the map is taken by finite
   differences (``n`` extra integrations of k periods, once more from the
   current iterate if Newton stalls) and updated by Broyden's rank-one
   formula. Failed shots are work lost: a shot at k >= 2 is tried only while
   the periods already lost to shots that found no stable orbit, plus its
   own least cost ``(n + 1) k``, stay within the periods the run has
   integrated itself. The conserved quantities (the total air mass; each chamber's
   when the valve never opens; both pressures without an air spring) are
   appended as equations: the map leaves them unchanged, so without them
   Newton would drift along that neutral direction onto a neighbouring
   orbit with another air mass.
4. **Is the run heading there?** A Newton solution is only a candidate. Its
   Floquet multipliers (eigenvalues of the Jacobian on the tangent space of
   the conserved quantities; spectral radius by repeated squaring, from a
   fresh Jacobian when it is near or above 1) must lie inside the unit
   circle, and the run itself must then approach it: the forward
   integration goes on, and the orbit is accepted once the run's deviation
   from it follows the linearised map (``J^m e0`` within 20 % of the first
   deviation) or has halved; it is rejected as soon as it strays. This
   guards against a stable orbit that coexists with the attractor the run
   actually goes to (switching laws have such). A stable orbit that the
   reference test could not confirm before ``max_time`` (contraction too
   slow) is reported not periodic, as the reference would.
5. **Never?** When the forced (1T) orbit is unstable or was rejected, and
   the period-to-period differences at no lag ``k <= max_multiple`` contract
   from one window (half the settle window, at least 2k periods) to the next
   fast enough for the reference test to pass before ``max_time``, the
   response is reported not periodic without integrating on to ``max_time``.

Distances are scaled by each state's oscillation amplitude (the
reference's rule), and "below the tolerance" means below ``max(tolerance,
noise_factor * integrator_tolerance)``, or three times the noise floor at
which a Newton iteration stalled: differences smaller than the numerical
noise of the period map cannot be resolved.

References
----------
[1] T. S. Parker, L. O. Chua, Practical Numerical Algorithms for Chaotic
    Systems, Springer (1989), ch. 5 (shooting on the Poincare map, Floquet
    multipliers). DOI 10.1007/978-1-4612-3486-9
[2] C. G. Broyden, "A class of methods for solving nonlinear simultaneous
    equations", Math. Comp. 19 (1965) 577-593. DOI 10.1090/S0025-5718-1965-0198670-6
[3] G. H. Golub, C. F. Van Loan, Matrix Computations, 4th ed., Johns Hopkins
    (2013), section 5.3 (least squares by Householder QR).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types

from airsusp.engine.batch_integrator import (
    ADVANCE_TYPE,
    COUNTERS,
    PROBE_TIME,
    PROBLEM_TYPE,
    SWITCHES,
    factor_count,
    initial_signs,
    input_values,
    mode_of,
    response_value,
)
from airsusp.engine.batch_integrator import EVALUATIONS as _EVALUATIONS_COUNTER
from airsusp.engine.periodicity import detect_period_multiple, fourier_coefficient
from airsusp.excitation import excitation_input
from airsusp.models.compiled import model_invariants
from airsusp.models.invariants import (
    INVARIANT_CHAMBER_MASSES,
    INVARIANT_PRESSURES,
    INVARIANT_TOTAL_MASS,
)
from airsusp.models.registry import MAX_INVARIANTS, MAX_STATES

__all__ = [
    "INVARIANT_CHAMBER_MASSES",
    "INVARIANT_PRESSURES",
    "INVARIANT_TOTAL_MASS",
    "RESULT_FLOATS",
    "RESULT_INTS",
    "SEED_SIZE",
    "SETTINGS",
    "STEADY_STATE_SIGNATURE",
    "STEADY_STATE_TYPE",
    "air_masses",
    "chamber_masses",
    "spectral_radius",
    "steady_state_case",
]

# Indices of the settings vector.
TOLERANCE = 0
MAX_MULTIPLE = 1
MIN_PERIODS = 2
SETTLE_WINDOW = 3
MAX_TIME = 4
MAX_PERIODS = 5
INTEGRATOR_TOLERANCE = 6
SHOOTING = 7
EARLY_EXIT = 8
SETTLE_GUESS = 9
FD_STEP = 10
MAX_STEPS = 11
NOISE_FACTOR = 12
STIFF_TRIAL = 13
SETTINGS = 14

#: Share of the first input period integrated by Dormand-Prince to measure
#: its cost before choosing the method [-].
PROBE_FRACTION = 0.125

# Indices of the float results.
SIMULATED_TIME = 0
SWITCHES_PER_PERIOD = 1
SPECTRAL_RADIUS = 2
RESULT_FLOATS = 3

# Indices of the int results.
PERIOD_MULTIPLE = 0
STATUS = 1
METHOD = 2
EVALUATIONS = 3
RESULT_INTS = 4

# How a result was found (METHOD).
NOT_PERIODIC_AT_MAX_TIME = 0
SETTLED = 1
SHOT = 2
NOT_PERIODIC_EARLY = 3
EXTRAPOLATED = 4
#: 6: Newton shooting from the orbit of the neighbour in the run's chain (5 is
#: the reference engine's, :data:`airsusp.engine.batch.METHOD_REFERENCE`).
WARM_SHOT = 6
#: 7: extrapolated boundary states of a run started from the neighbour's orbit.
WARM_EXTRAPOLATED = 7

# The seed of a warm start: one row per run, written by the run for the next
# one in its chain (airsusp.engine.chains), read by that one.
SEED_VALID = 0     # 1: the run found a period-1 orbit; its boundary state follows
SEED_JACOBIAN = 1  # 1: and the period map's Jacobian at it, in scaled coordinates
SEED_AGE = 2       # runs since that Jacobian was last taken by finite differences
SEED_STREAK = 3    # period-1 results in a row in the chain, this one included
SEED_STIFF = 4     # 1: the run ended on Radau IIA (the method the next one starts with)
SEED_PERIOD = 5    # the run's input period [s]
SEED_BEFORE = 6    # 1: the seed before it (its input period and state below) was valid
SEED_BEFORE_PERIOD = 7
SEED_STATE = 8     # the orbit's state at a period boundary [SI]
SEED_SCALE = SEED_STATE + MAX_STATES   # the oscillation scale of the Jacobian's coordinates
SEED_MATRIX = SEED_SCALE + MAX_STATES  # the Jacobian, n x n, row by row
SEED_BEFORE_STATE = SEED_MATRIX + MAX_STATES * MAX_STATES  # the state of the seed before
#: 1: the run found no period-1 orbit, but an unstable forced (1T) one; its
#: state, scale and Jacobian (the finite-difference one at the solution) are
#: in the SEED_STATE, SEED_SCALE and SEED_MATRIX slots (SEED_VALID is 0).
SEED_UNSTABLE = SEED_BEFORE_STATE + MAX_STATES
#: 1: the seed two before (its input period and state below) was valid too:
#: the predictor along the chain is then quadratic in frequency.
SEED_EARLIER = SEED_UNSTABLE + 1
SEED_EARLIER_PERIOD = SEED_EARLIER + 1
SEED_EARLIER_STATE = SEED_EARLIER_PERIOD + 1
SEED_SIZE = SEED_EARLIER_STATE + MAX_STATES
#: A Jacobian handed on (and updated by Broyden's formula) this many times is
#: taken afresh by finite differences, for a switching law and for a fixed
#: valve (whose orbit is always stable: there the Jacobian sets Newton's speed
#: only, not the verdict) [-].
SEED_MAX_AGE = 4
SEED_MAX_AGE_FIXED = 12
#: How far a handed-on Jacobian's spectral radius may be off per run of age,
#: for a switching law (measured on the direct law at 3.5-4.7 Hz: 0.02-0.03
#: per run); above ``0.97 - SEED_DRIFT * (age + 1)`` a fresh one decides.
SEED_DRIFT = 0.05
#: A switching law's run starts warm only after this many period-1 results
#: in a row: a period-1 orbit between responses that are not periodic may be
#: an island that the next frequency's run from rest does not reach (measured:
#: the direct law, isothermal, at 10.8 Hz) [-].
SEED_STREAK_SWITCHING = 2
#: Largest ratio of the input frequencies of a run and its seed's run for a
#: warm start (a stepped sine's step; the paper workload's is 1.042) [-].
SEED_MAX_STEP = 1.25

EXTRAPOLATE_STEP = 1e-1
#: Iterations moving a warm extrapolation's predicted start onto the
#: conserved air mass [-].
PROJECTION_ITERATIONS = 3
#: The test for "never" (step 5) measures each lag's contraction over two
#: windows of this share of the settle window (at least 2k periods for lag k)
#: [-] ...
EXIT_WINDOW = 0.25
#: ... and counts a lag as contracting when it shrinks faster than this per
#: half the settle window (at least 2k periods), the rate the test was first
#: written with, on windows of that length [-].
EXIT_CONTRACTION = 0.9

# Conserved quantities of the period map: INVARIANT_TOTAL_MASS,
# INVARIANT_CHAMBER_MASSES, INVARIANT_PRESSURES (airsusp.models.invariants),
# their values from the model's declared hook.

# Outcomes of a shooting attempt.
_SHOT_FAILED = 0
_SHOT_STABLE = 1
_SHOT_UNSTABLE = 2


@njit(cache=True)
def air_masses(problem, t, x):
    """The conserved air masses of the model at (t, x) [kg] (any valve opening).

    docs/model.md section 2: ``m_i = (P_sp,e / (R T_e)) (P_i / P_sp,e)^(1/n) V_i``
    (:func:`~airsusp.physics.gas.air_mass`), summed over each air-spring
    circuit (spring and reservoir; springs joined by an interconnection are
    one circuit), from the model's declared invariant hook.

    Parameters
    ----------
    problem : tuple
        From :func:`~airsusp.engine.batch_integrator.make_problem`.
    t : float
        Time [s].
    x : ndarray
        State [SI].

    Returns
    -------
    ndarray
        The total air mass of each circuit [kg].
    """
    out = np.empty(MAX_INVARIANTS)
    m = _invariant_values(problem, INVARIANT_TOTAL_MASS, t, x, out)
    return out[:m].copy()


@njit(cache=True)
def chamber_masses(problem, t, x):
    """The air mass of every chamber at (t, x) [kg]: :func:`air_masses`, per chamber."""
    out = np.empty(MAX_INVARIANTS)
    m = _invariant_values(problem, INVARIANT_CHAMBER_MASSES, t, x, out)
    return out[:m].copy()


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def _invariant_values(problem, kind, t, x, out):
    """Values of the conserved quantities at (t, x); returns how many there are."""
    return model_invariants(problem[0], kind, problem[2], problem[3], problem[4], problem[5],
                            x, input_values(problem, t), out)


@njit(cache=True, no_cpython_wrapper=True)
def _invariant_rows(problem, kind, t, x, scale, g0, rows, rhs):
    """Scaled, normalised gradients of the invariants and the rhs ``g0 - g(x)``."""
    n = x.shape[0]
    values = np.empty(MAX_INVARIANTS)
    plus = np.empty(MAX_INVARIANTS)
    minus = np.empty(MAX_INVARIANTS)
    m = _invariant_values(problem, kind, t, x, values)
    probe = x.copy()
    eps = 1e-6
    for i in range(n):
        probe[i] = x[i] + eps * scale[i]
        _invariant_values(problem, kind, t, probe, plus)
        probe[i] = x[i] - eps * scale[i]
        _invariant_values(problem, kind, t, probe, minus)
        probe[i] = x[i]
        for r in range(m):
            rows[r, i] = (plus[r] - minus[r]) / (2.0 * eps)
    for r in range(m):
        norm = 0.0
        for i in range(n):
            norm += rows[r, i] ** 2
        norm = math.sqrt(norm)
        if norm == 0.0:
            norm = 1.0
        for i in range(n):
            rows[r, i] /= norm
        rhs[r] = (g0[r] - values[r]) / norm
    return m


@njit(cache=True, no_cpython_wrapper=True)
def _least_squares(matrix, rhs, rows, cols, solution):
    """Least-squares solution of ``matrix[:rows, :cols] x = rhs[:rows]`` (Householder QR)."""
    a = np.empty((rows, cols))
    b = np.empty(rows)
    for i in range(rows):
        b[i] = rhs[i]
        for j in range(cols):
            a[i, j] = matrix[i, j]
    v = np.empty(rows)
    for k in range(cols):
        norm = 0.0
        for i in range(k, rows):
            norm += a[i, k] * a[i, k]
        norm = math.sqrt(norm)
        if norm == 0.0:
            continue
        alpha = -norm if a[k, k] > 0.0 else norm
        length = 0.0
        for i in range(k, rows):
            v[i] = a[i, k]
        v[k] -= alpha
        for i in range(k, rows):
            length += v[i] * v[i]
        if length == 0.0:
            continue
        for j in range(k, cols):
            dot = 0.0
            for i in range(k, rows):
                dot += v[i] * a[i, j]
            factor = 2.0 * dot / length
            for i in range(k, rows):
                a[i, j] -= factor * v[i]
        dot = 0.0
        for i in range(k, rows):
            dot += v[i] * b[i]
        factor = 2.0 * dot / length
        for i in range(k, rows):
            b[i] -= factor * v[i]
    largest = 0.0
    for k in range(cols):
        largest = max(largest, abs(a[k, k]))
    for k in range(cols - 1, -1, -1):
        acc = b[k]
        for j in range(k + 1, cols):
            acc -= a[k, j] * solution[j]
        if abs(a[k, k]) <= 1e-13 * largest:
            solution[k] = 0.0
        else:
            solution[k] = acc / a[k, k]


@njit(cache=True)
def spectral_radius(jacobian, rows, m):
    """Largest |eigenvalue| of ``jacobian`` on the null space of ``rows[:m]`` [-].

    The orthogonal projector ``P`` onto that tangent space gives ``J P``,
    whose eigenvalues are those of J restricted to it (J maps it into
    itself) plus m zeros. Its spectral radius is ``lim ||(JP)^N||^(1/N)``,
    taken with N = 2^12 by repeated squaring with rescaling (Gelfand's
    formula).

    Parameters
    ----------
    jacobian : ndarray, shape (n, n)
        Jacobian of the period map (scaled coordinates).
    rows : ndarray, shape (>= m, n)
        Gradients of the conserved quantities.
    m : int
        Number of conserved quantities.

    Returns
    -------
    float
        Spectral radius [-] (inf for a non-finite Jacobian).
    """
    n = jacobian.shape[0]
    basis = np.zeros((MAX_INVARIANTS, n))
    count = 0
    for r in range(m):
        for i in range(n):
            basis[count, i] = rows[r, i]
        for q in range(count):
            dot = 0.0
            for i in range(n):
                dot += basis[q, i] * basis[count, i]
            for i in range(n):
                basis[count, i] -= dot * basis[q, i]
        norm = 0.0
        for i in range(n):
            norm += basis[count, i] ** 2
        norm = math.sqrt(norm)
        if norm > 1e-12:
            for i in range(n):
                basis[count, i] /= norm
            count += 1
    projector = np.zeros((n, n))
    for i in range(n):
        projector[i, i] = 1.0
        for j in range(n):
            for q in range(count):
                projector[i, j] -= basis[q, i] * basis[q, j]
    power = np.zeros((n, n))
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for q in range(n):
                acc += jacobian[i, q] * projector[q, j]
            if not math.isfinite(acc):
                return np.inf
            power[i, j] = acc
    square = np.empty((n, n))
    total = 0.0
    weight = 1.0
    for level in range(13):
        largest = 0.0
        for i in range(n):
            for j in range(n):
                largest = max(largest, abs(power[i, j]))
        if largest == 0.0:
            return 0.0
        total += weight * math.log(largest)
        for i in range(n):
            for j in range(n):
                power[i, j] /= largest
        if level == 12:
            break
        for i in range(n):
            for j in range(n):
                acc = 0.0
                for q in range(n):
                    acc += power[i, q] * power[q, j]
                square[i, j] = acc
        for i in range(n):
            for j in range(n):
                power[i, j] = square[i, j]
        weight *= 0.5
    return math.exp(total)


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def _period_map(problem, switching, advance, x, signs, t0, span, atol, h_max, h0, out,
                signs_out, K, work, counters, violation, max_steps, no_times, no_samples):
    """x -> state after ``span`` seconds from (t0, x) with the given factor signs."""
    n = x.shape[0]
    for i in range(n):
        out[i] = x[i]
    for i in range(signs.shape[0]):
        signs_out[i] = signs[i]
    _, _, _, status = advance(problem, switching, True, t0, t0 + span, out, K, work, h0,
                              signs_out, 0.0, atol, h_max, no_times, no_samples, 0, counters,
                              max_steps, violation)
    return status


@njit(cache=True, inline="always")
def _signs_differ(a, b):
    """Whether two sets of tracked factor signs differ."""
    for i in range(a.shape[0]):
        if a[i] != b[i]:
            return True
    return False


@njit(cache=True, _nrt=False)
def _max_abs(v):
    worst = 0.0
    for i in range(v.shape[0]):
        a = abs(v[i])
        if not a <= worst:
            worst = a
    return worst


@njit(cache=True, _nrt=False)
def _scaled_distance(a, b, scale):
    worst = 0.0
    for i in range(a.shape[0]):
        d = abs(a[i] - b[i]) / scale[i]
        if not d <= worst:
            worst = d
    return worst


@njit(cache=True, no_cpython_wrapper=True)
def _jacobian(problem, switching, advance, x, fx, signs, t0, span, atol, h_max, h0, scale,
              fd_step, jac, K, work, counters, violation, max_steps, no_times, no_samples):
    """Finite-difference Jacobian of the map in scaled coordinates; returns a status."""
    n = x.shape[0]
    probe = np.empty(n)
    fprobe = np.empty(n)
    signs_out = np.empty(signs.shape[0])
    for i in range(n):
        for j in range(n):
            probe[j] = x[j]
        probe[i] = x[i] + fd_step * scale[i]
        status = _period_map(problem, switching, advance, probe, signs, t0, span, atol, h_max,
                             h0, fprobe, signs_out, K, work, counters, violation, max_steps,
                             no_times, no_samples)
        if status != 0:
            return status
        for a in range(n):
            jac[a, i] = (fprobe[a] - fx[a]) / (fd_step * scale[a])
    return 0


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def _note_sampled(times, start, end, switches, sampled, noise_out):
    """Keep the start and end of a sampled Newton map (:func:`_shoot`); none unsampled."""
    if times.shape[0] == 0:
        return
    for c in range(start.shape[0]):
        sampled[0, c] = start[c]
        sampled[1, c] = end[c]
    noise_out[2] = 1.0
    noise_out[3] = float(switches)


@njit(cache=True, no_cpython_wrapper=True)
def _shoot(problem, switching, advance, k, period, x0, signs, t0, atol, h_max, h0, scale,
           invariant_kind, g0, accept, fd_step, counters, violation, max_steps, x_star,
           image, jac_out, noise_out, given, refresh, times, samples, sampled):
    """Newton-Broyden on the k-period map from x0.

    Returns (outcome, spectral radius, simulated time [s], status).
    ``x_star`` receives the solution, ``image`` the map of x0, ``jac_out``
    the map's Jacobian at the solution (scaled coordinates). Newton stops at
    steps below ``accept``; if it stalls above that after a fresh Jacobian,
    with a residual below ``100 accept``, the stalled residual is taken as
    the noise of the numerical map (``noise_out[0]``, else 0) and the
    iterate as the solution. ``given``: Newton starts from the Jacobian in
    ``jac_out`` (a warm start's) instead of taking one by finite differences
    at x0; ``noise_out[1]`` is set to 1 when a Jacobian was taken by finite
    differences at all. A spectral radius above ``refresh`` (0.97 from a
    fresh Jacobian; lower for a handed-on one, which may be stale) is
    taken again from a fresh Jacobian at the solution.

    With sample ``times`` (over one map from t0; none: an empty array), every
    Newton map (not the finite-difference ones) is sampled into ``samples``,
    and the last one's start and end go to ``sampled[0]`` and ``sampled[1]``
    (``noise_out[2]`` set to 1, ``noise_out[3]`` its valve switches): at
    convergence it starts within one Newton step (``accept``) of the
    solution, so a warm run records its orbit from there instead of
    integrating one more period from the solution.
    """
    n = x0.shape[0]
    span = k * period
    noise_out[2] = 0.0
    noise_out[3] = 0.0
    K = np.empty((7, n))
    work = np.empty((4, n))
    signs_out = np.empty(signs.shape[0])
    no_times = np.empty(0)
    no_samples = np.empty((0, n))
    fx = np.empty(n)
    jac = np.empty((n, n))
    simulated = 0.0
    switches = counters[SWITCHES]
    status = _period_map(problem, switching, advance, x0, signs, t0, span, atol, h_max, h0, image,
                         signs_out, K, work, counters, violation, max_steps, times, samples)
    simulated += span
    if status != 0:
        return _SHOT_FAILED, np.inf, simulated, status
    if _signs_differ(signs_out, signs):
        return _SHOT_FAILED, np.inf, simulated, 0
    _note_sampled(times, x0, image, counters[SWITCHES] - switches, sampled, noise_out)
    noise_out[0] = 0.0
    noise_out[1] = 0.0
    if given:
        for a in range(n):
            for b in range(n):
                jac[a, b] = jac_out[a, b]
    else:
        status = _jacobian(problem, switching, advance, x0, image, signs, t0, span, atol, h_max,
                           h0, scale, fd_step, jac, K, work, counters, violation, max_steps,
                           no_times, no_samples)
        simulated += n * span
        noise_out[1] = 1.0
        if status != 0:
            return _SHOT_FAILED, np.inf, simulated, status
    # Newton-Broyden iterations in scaled coordinates u = x / scale on the
    # residual R(u) = F(u) - u, with the invariants as extra equations.
    x = x0.copy()
    residual = np.empty(n)
    new_residual = np.empty(n)
    for a in range(n):
        residual[a] = (image[a] - x0[a]) / scale[a]
    rows = np.empty((MAX_INVARIANTS, n))
    invariant_rhs = np.empty(MAX_INVARIANTS)
    system = np.empty((n + MAX_INVARIANTS, n))
    rhs = np.empty(n + MAX_INVARIANTS)
    du = np.empty(n)
    jac_r = jac.copy()
    for a in range(n):
        jac_r[a, a] -= 1.0
    converged = False
    refreshed = False
    previous = _max_abs(residual)
    for _ in range(12):
        m = _invariant_rows(problem, invariant_kind, t0, x, scale, g0, rows, invariant_rhs)
        for a in range(n):
            for b in range(n):
                system[a, b] = -jac_r[a, b]
            rhs[a] = residual[a]
        for r in range(m):
            for b in range(n):
                system[n + r, b] = rows[r, b]
            rhs[n + r] = invariant_rhs[r]
        _least_squares(system, rhs, n + m, n, du)
        step = _max_abs(du)
        if not math.isfinite(step):
            return _SHOT_FAILED, np.inf, simulated, 0
        for a in range(n):
            x_star[a] = x[a] + du[a] * scale[a]
        if step <= accept:
            converged = True
            break
        switches = counters[SWITCHES]
        status = _period_map(problem, switching, advance, x_star, signs, t0, span, atol, h_max, h0,
                             fx, signs_out, K, work, counters, violation, max_steps, times,
                             samples)
        simulated += span
        if status != 0:
            # A Newton iterate outside the physical range is not the run's
            # failure: give up shooting, keep settling.
            return _SHOT_FAILED, np.inf, simulated, 0
        if _signs_differ(signs_out, signs):
            return _SHOT_FAILED, np.inf, simulated, 0
        _note_sampled(times, x_star, fx, counters[SWITCHES] - switches, sampled, noise_out)
        for a in range(n):
            new_residual[a] = (fx[a] - x_star[a]) / scale[a]
        size = _max_abs(new_residual)
        if not size < previous:
            if refreshed and size < 100.0 * accept:
                # Stalled at the noise of the numerical map.
                noise_out[0] = max(size, previous)
                converged = True
                break
            # No progress (the first Jacobian, taken far from the solution,
            # is poor): once, a fresh Jacobian here and go on from this point.
            if refreshed or not (size < 10.0 * previous or size < 1e-2):
                return _SHOT_FAILED, np.inf, simulated, 0
            status = _jacobian(problem, switching, advance, x_star, fx, signs, t0, span, atol,
                               h_max, h0, scale, fd_step, jac, K, work, counters, violation,
                               max_steps, no_times, no_samples)
            simulated += n * span
            noise_out[1] = 1.0
            if status != 0:
                return _SHOT_FAILED, np.inf, simulated, 0
            refreshed = True
            for a in range(n):
                for b in range(n):
                    jac_r[a, b] = jac[a, b]
                jac_r[a, a] -= 1.0
                x[a] = x_star[a]
                residual[a] = new_residual[a]
            previous = size
            continue
        previous = size
        # Broyden's good update of the residual Jacobian.
        denominator = 0.0
        for b in range(n):
            denominator += du[b] * du[b]
        for a in range(n):
            predicted = 0.0
            for b in range(n):
                predicted += jac_r[a, b] * du[b]
            correction = (new_residual[a] - residual[a] - predicted) / denominator
            for b in range(n):
                jac_r[a, b] += correction * du[b]
        for a in range(n):
            x[a] = x_star[a]
            residual[a] = new_residual[a]
    if not converged:
        return _SHOT_FAILED, np.inf, simulated, 0
    for a in range(n):
        for b in range(n):
            jac[a, b] = jac_r[a, b]
        jac[a, a] += 1.0
    m = _invariant_rows(problem, invariant_kind, t0, x_star, scale, g0, rows, invariant_rhs)
    radius = spectral_radius(jac, rows, m)
    if radius > refresh:
        # Near or beyond the stability limit: a fresh Jacobian at the
        # solution (the Broyden one was taken at the start, possibly far
        # from it, and only updated along the steps).
        switches = counters[SWITCHES]
        status = _period_map(problem, switching, advance, x_star, signs, t0, span, atol, h_max, h0,
                             fx, signs_out, K, work, counters, violation, max_steps, times,
                             samples)
        simulated += span
        if status == 0 and not _signs_differ(signs_out, signs):
            _note_sampled(times, x_star, fx, counters[SWITCHES] - switches, sampled, noise_out)
        if status == 0:
            status = _jacobian(problem, switching, advance, x_star, fx, signs, t0, span, atol,
                               h_max, h0, scale, fd_step, jac, K, work, counters, violation,
                               max_steps, no_times, no_samples)
            simulated += n * span
            noise_out[1] = 1.0
        if status != 0:
            return _SHOT_FAILED, np.inf, simulated, 0
        radius = spectral_radius(jac, rows, m)
    for a in range(n):
        for b in range(n):
            jac_out[a, b] = jac[a, b]
    if not radius < 1.0:
        return _SHOT_UNSTABLE, radius, simulated, 0
    return _SHOT_STABLE, radius, simulated, 0


@njit(cache=True, _nrt=False)
def _envelope(boundaries, last, k, window, scale):
    """Largest scaled |x_i - x_{i-k}| for i in (last - window, last]."""
    worst = 0.0
    n = boundaries.shape[1]
    for i in range(last - window + 1, last + 1):
        for c in range(n):
            d = abs(boundaries[i, c] - boundaries[i - k, c]) / scale[c]
            if d > worst:
                worst = d
    return worst


@njit(cache=True, _nrt=False)
def _periods_to_pass(distance, rate, k, window, accept):
    """Periods after which the reference test would pass on a run contracting at ``rate``.

    The test passes when ``(W/k) D rho_W / (1 - rho_W) < tolerance`` with
    ``rho_W = rate^W`` and D the lag-k envelope, here taken as the distance.
    """
    if distance <= accept:
        return 0.0
    if not rate < 1.0:
        return np.inf
    if rate <= 0.0:
        return float(window)
    contraction = rate ** window
    target = accept * (1.0 - contraction) / ((window / k) * max(contraction, 1e-300))
    if distance <= target:
        return float(window)
    return math.log(target / distance) / math.log(rate) + window


@njit(cache=True, no_cpython_wrapper=True)
def _spectrum(problem, window, count, t_start, period, spp, lines, response, forcing):
    """Fourier coefficients of body and input displacement over ``count`` periods."""
    total = count * spp
    times = np.empty(total)
    values = np.empty(total)
    inputs = np.empty(total)
    step = period / spp
    for i in range(total):
        times[i] = t_start + i * step
        # The declared response (the body displacement by default).
        values[i] = response_value(problem, times[i], window[i])
        inputs[i], _ = excitation_input(problem[7], times[i], problem[8], problem[9],
                                        problem[10])
    for q in range(lines.shape[0]):
        response[q] = fourier_coefficient(values, times, lines[q])
        if problem[23]:
            # The hook gives the response's time integral: d/dt is i 2 pi f.
            response[q] *= 2j * math.pi * lines[q]
        forcing[q] = fourier_coefficient(inputs, times, lines[q])


@njit(cache=True, no_cpython_wrapper=True)
def _extrapolate(boundaries, last, q, scale, out):
    """Reduced rank extrapolation of the boundary states to the fixed point.

    With ``u_i = x_{i+1} - x_i`` over the last q + 1 differences, the weights
    ``gamma`` (summing to 1) minimise ``|sum gamma_i u_i|`` (scaled), and
    ``out = sum gamma_i x_{i+1}``: exact for a linear map whose transient
    lives in q modes (Sidi, Ford, Smith 1986). Returns the scaled residual
    ``|sum gamma_i u_i|``, the size of the last difference and its ratio to
    the one before (the run's contraction per period).
    """
    n = boundaries.shape[1]
    first = last - q - 1
    u = np.empty((q + 1, n))
    for i in range(q + 1):
        for c in range(n):
            u[i, c] = (boundaries[first + i + 1, c] - boundaries[first + i, c]) / scale[c]
    matrix = np.empty((n, q))
    rhs = np.empty(n)
    for c in range(n):
        rhs[c] = -u[q, c]
        for i in range(q):
            matrix[c, i] = u[i, c] - u[q, c]
    gamma = np.empty(q + 1)
    _least_squares(matrix, rhs, n, q, gamma)
    total = 0.0
    for i in range(q):
        total += gamma[i]
    gamma[q] = 1.0 - total
    residual = 0.0
    for c in range(n):
        acc = 0.0
        value = 0.0
        for i in range(q + 1):
            acc += gamma[i] * u[i, c]
            value += gamma[i] * boundaries[first + i + 1, c]
        out[c] = value
        residual = max(residual, abs(acc))
    last = _max_abs(u[q])
    previous = _max_abs(u[q - 1])
    return residual, last, last / previous if previous > 0.0 else np.inf


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def _record_result(result_ints, result_floats, final_state, state, multiple, method,
                   evaluations, simulated, switches_per_period, radius):
    """Write one run's outcome (the kernel's result arrays, one row each)."""
    for c in range(final_state.shape[0]):
        final_state[c] = state[c]
    result_ints[PERIOD_MULTIPLE] = multiple
    result_ints[METHOD] = method
    result_ints[EVALUATIONS] = evaluations
    result_floats[SIMULATED_TIME] = simulated
    result_floats[SWITCHES_PER_PERIOD] = switches_per_period
    result_floats[SPECTRAL_RADIUS] = radius


@njit(cache=True, no_cpython_wrapper=True)
def _orbit(problem, switching, advance, x_star, signs, k, t_start, period, spp, atol, h_max,
           h, scale, accept, closure, window, counters, violation, max_steps, end_state):
    """Integrate k periods from the shooting solution, sampled into ``window``.

    Returns (multiple, switches, status): the smallest divisor d of k after
    which the run closes on ``x_star`` (0 if it does not close), the valve
    switches over those d periods, and the status of the run.
    """
    n = x_star.shape[0]
    K = np.empty((7, n))
    work = np.empty((4, n))
    trial_signs = signs.copy()
    for c in range(n):
        end_state[c] = x_star[c]
    step_time = period / spp
    times = np.empty(k * spp)
    for i in range(k * spp):
        times[i] = t_start + i * step_time
    before = counters[SWITCHES]
    _, _, _, status = advance(problem, switching, True, t_start, t_start + k * period,
                              end_state, K, work, h, trial_signs, 0.0, atol, h_max, times,
                              window[:k * spp], 0, counters, max_steps, violation)
    if status != 0:
        return 0, 0, status
    switches = counters[SWITCHES] - before
    if _scaled_distance(end_state, x_star, scale) > closure:
        return 0, switches, 0
    if _signs_differ(trial_signs, signs):
        return 0, switches, 0
    for d in range(1, k):
        if k % d != 0:
            continue
        worst = 0.0
        for c in range(n):
            worst = max(worst, abs(window[d * spp, c] - x_star[c]) / scale[c])
        if worst <= 10.0 * accept:
            for c in range(n):
                end_state[c] = window[d * spp, c]
            return d, switches * d // k, 0
    return k, switches, 0


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def _record_period(ring, slot, spp, y, ring_low, ring_high, stored, reference_scale,
                   error_scale, integrator_tol, scale, atol):
    """Range of each state over the period just stored; oscillation scale and error weights.

    The scale is half the peak-to-peak range over the stored periods (the
    reference's rule, floored at 1e-6 of its state scales); each local error
    is then kept below ``integrator_tol`` times it, clipped to
    ``[1e-3, 1] * error_scale``.
    """
    n = y.shape[0]
    for c in range(n):
        low = y[c]
        high = y[c]
        for m in range(spp):
            v = ring[slot * spp + m, c]
            low = min(low, v)
            high = max(high, v)
        ring_low[slot, c] = low
        ring_high[slot, c] = high
    for c in range(n):
        low = ring_low[0, c]
        high = ring_high[0, c]
        for q in range(1, stored):
            low = min(low, ring_low[q, c])
            high = max(high, ring_high[q, c])
        scale[c] = max(0.5 * (high - low), 1e-6 * reference_scale[c])
        atol[c] = integrator_tol * min(error_scale[c], max(scale[c], 1e-3 * error_scale[c]))


@njit(cache=True, no_cpython_wrapper=True)
def _prediction_mismatch(jac, error, maps, y, x_star, scale):
    """Largest scaled |(y - x*) - J^maps e0|: how far the run strays from the linear map."""
    n = y.shape[0]
    predicted = error.copy()
    propagated = np.empty(n)
    for _ in range(maps):
        for c in range(n):
            acc = 0.0
            for b in range(n):
                acc += jac[c, b] * predicted[b]
            propagated[c] = acc
        for c in range(n):
            predicted[c] = propagated[c]
    mismatch = 0.0
    for c in range(n):
        mismatch = max(mismatch, abs((y[c] - x_star[c]) / scale[c] - predicted[c]))
    return mismatch


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def _shooting_candidate(boundaries, j, attempts, next_try, max_multiple, min_window,
                        min_periods, cost, period, settle_guess, scale, level, lost):
    """The period multiple worth a Newton shot at boundary j, 0 if none.

    ``lost`` is the number of input periods already spent on shots that
    found no stable orbit. A shot at lag k >= 2 costs at least (n + 1) k
    periods (the map and its finite-difference Jacobian); it is tried only
    while ``lost`` plus that cost stays within the j periods the run has
    integrated itself, so failed shots at most double the cost of settling.
    """
    n = boundaries.shape[1]
    for k in range(1, max_multiple + 1):
        if attempts[k] >= 3 or j < next_try[k]:
            continue
        if k >= 2 and lost + (n + 1) * k > j:
            continue
        if (k == 1 and attempts[1] == 0 and j == min_periods
                and cost * period < 0.5 * settle_guess):
            return 1
        window_k = max(min_window, 2 * k)
        if j - 2 * window_k - k < 0:
            continue
        now = _envelope(boundaries, j, k, window_k, scale)
        before = _envelope(boundaries, j - window_k, k, window_k, scale)
        if before > 0.0 and now < 0.9 * before:
            rate = (now / before) ** (1.0 / window_k)
            if _periods_to_pass(now, rate, k, window_k, level) > cost * k:
                return k
        elif k == 1 and attempts[1] == 0:
            # Lag 1 does not contract: is the forced orbit unstable?
            return 1
    return 0


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def _hopeless(boundaries, j, max_multiple, exit_window, judge_window, scale, level, period,
              max_time):
    """Whether no lag contracts fast enough to pass the reference test before max_time.

    Lag k's envelope is compared over two windows of ``max(exit_window, 2 k)``
    periods (each holds every phase of a response of period k or a divisor
    of it twice); it counts as contracting when it shrinks faster than 0.9
    per ``max(judge_window, 2 k)`` periods, and then only if, at the rate
    measured, the reference test would pass before max_time.
    """
    for k in range(1, max_multiple + 1):
        window_k = max(exit_window, 2 * k)
        if j - 2 * window_k - k < 0:
            return False
    for k in range(1, max_multiple + 1):
        window_k = max(exit_window, 2 * k)
        judge_k = max(judge_window, 2 * k)
        now = _envelope(boundaries, j, k, window_k, scale)
        before = _envelope(boundaries, j - window_k, k, window_k, scale)
        if now <= level:
            return False
        if before > 0.0 and now < EXIT_CONTRACTION ** (window_k / judge_k) * before:
            rate = (now / before) ** (1.0 / window_k)
            if (j + _periods_to_pass(now, rate, k, judge_k, level)) * period <= max_time:
                return False
    return True


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def _explicit_rate(problem, switching, explicit, y, signs, trial_state, trial_signs, period, K,
                   work, h, atol, h_max, no_times, no_samples, counters, max_steps, violation):
    """Dormand-Prince's evaluations per period on the first eighth of one from (0, y).

    A trial (thrown away: the state, signs and switch count are left as they were).
    """
    for c in range(y.shape[0]):
        trial_state[c] = y[c]
    for q in range(signs.shape[0]):
        trial_signs[q] = signs[q]
    switches_before = counters[SWITCHES]
    evaluations_before = counters[_EVALUATIONS_COUNTER]
    _, _, _, _ = explicit(problem, switching, True, 0.0, PROBE_FRACTION * period, trial_state, K,
                          work, h, trial_signs, 0.0, atol, h_max, no_times, no_samples, 0,
                          counters, max_steps, violation)
    counters[SWITCHES] = switches_before
    return (counters[_EVALUATIONS_COUNTER] - evaluations_before) / PROBE_FRACTION


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def _write_seed(seed, state, jacobian, age, scale, jac, seed_in, stiff, period):
    """Hand a period-1 orbit (and its Jacobian if ``jacobian``) on to the next run."""
    n = state.shape[0]
    before = seed_in[SEED_VALID] != 0.0
    seed[SEED_STREAK] = (seed_in[SEED_STREAK] if before else 0.0) + 1.0
    seed[SEED_STIFF] = 1.0 if stiff else 0.0
    seed[SEED_PERIOD] = period
    seed[SEED_BEFORE] = 1.0 if before else 0.0
    seed[SEED_BEFORE_PERIOD] = seed_in[SEED_PERIOD]
    seed[SEED_EARLIER] = seed_in[SEED_BEFORE] if before else 0.0
    seed[SEED_EARLIER_PERIOD] = seed_in[SEED_BEFORE_PERIOD]
    for c in range(n):
        seed[SEED_BEFORE_STATE + c] = seed_in[SEED_STATE + c]
        seed[SEED_EARLIER_STATE + c] = seed_in[SEED_BEFORE_STATE + c]
    seed[SEED_VALID] = 1.0
    seed[SEED_JACOBIAN] = 1.0 if jacobian else 0.0
    seed[SEED_AGE] = age
    for c in range(n):
        seed[SEED_STATE + c] = state[c]
        seed[SEED_SCALE + c] = scale[c]
        if jacobian:
            for b in range(n):
                seed[SEED_MATRIX + c * n + b] = jac[c, b]


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def _secant_predictor(seed_in, period, x, quadratic):
    """Add the step along the chain to this run's frequency to ``x`` (the seed's orbit).

    The secant step from the seed's orbit and the one before it; none when
    the seed has no orbit before it or the step would be more than twice
    theirs. With ``quadratic`` and a third orbit before (a step of at most
    twice the one before too), the parabola through the three in frequency
    instead (Lagrange): the Newton shots of the paper workload start about
    five times closer to their orbit (median scaled distance 1.2e-3 against
    5.6e-3). Returns whether a step was added.
    """
    if seed_in[SEED_BEFORE] == 0.0:
        return False
    f = 1.0 / period
    f1 = 1.0 / seed_in[SEED_PERIOD]
    f0 = 1.0 / seed_in[SEED_BEFORE_PERIOD]
    w = (f - f1) / (f1 - f0) if f1 != f0 else 0.0
    if not 0.0 < w <= 2.0:
        return False
    if quadratic and seed_in[SEED_EARLIER] != 0.0:
        fm = 1.0 / seed_in[SEED_EARLIER_PERIOD]
        v = (f0 - fm) / (f1 - f0) if f1 != f0 else 0.0
        if 0.5 <= v <= 2.0 and fm != f1:
            # x(f) = sum of l_i(f) x_i over the nodes f1, f0, fm; x holds x(f1).
            l1 = (f - f0) * (f - fm) / ((f1 - f0) * (f1 - fm))
            l0 = (f - f1) * (f - fm) / ((f0 - f1) * (f0 - fm))
            lm = (f - f1) * (f - f0) / ((fm - f1) * (fm - f0))
            for c in range(x.shape[0]):
                x[c] = (l1 * seed_in[SEED_STATE + c] + l0 * seed_in[SEED_BEFORE_STATE + c]
                        + lm * seed_in[SEED_EARLIER_STATE + c])
            return True
    for c in range(x.shape[0]):
        x[c] += w * (seed_in[SEED_STATE + c] - seed_in[SEED_BEFORE_STATE + c])
    return True


@njit(cache=True, no_cpython_wrapper=True)
def _onto_invariants(problem, kind, x, scale, g0):
    """Move a period-boundary state (t = 0) onto the conserved quantities' values g0.

    The smallest correction in scaled coordinates, iterated (the invariants'
    normalised gradients of :func:`_invariant_rows`; distinct circuits' and
    chambers' masses involve distinct pressures, so their rows are nearly
    orthogonal and are applied together).
    """
    n = x.shape[0]
    rows = np.empty((MAX_INVARIANTS, n))
    rhs = np.empty(MAX_INVARIANTS)
    for _ in range(PROJECTION_ITERATIONS):
        m = _invariant_rows(problem, kind, 0.0, x, scale, g0, rows, rhs)
        for r in range(m):
            for c in range(n):
                x[c] += rhs[r] * rows[r, c] * scale[c]


@njit(cache=True, no_cpython_wrapper=True)
def _accept_extrapolated(problem, switching, advance, x_star, signs, t_start, period, spp, atol,
                         h_max, h, scale, level, rate, window, counters, violation, max_steps,
                         end_state, lines, response, forcing, result_ints, result_floats,
                         final_state, method, simulated, seed_out, jac, seed_in, stiff):
    """Accept an extrapolated fixed point and record the run, or not; returns (got, status).

    One period is integrated from ``x_star`` (sampled into ``window``); it is
    accepted when it closes on itself within ``level * (1 - rate)``: with
    ``rate`` the run's own contraction per period, x* is then within the
    level of the fixed point. Accepted (``got`` 1), the run's spectrum,
    result (``method``, ``simulated`` [s] including that period) and its
    seed (no Jacobian) are written; a warm and a cold run accept alike, in
    their own scale, tolerances and method.
    """
    one = np.int64(1)  # not a literal: the callers' specialisation of _orbit and _spectrum
    got, switches, status = _orbit(problem, switching, advance, x_star, signs, one, t_start,
                                   period, spp, atol, h_max, h, scale, level,
                                   level * (1.0 - rate), window, counters, violation,
                                   max_steps, end_state)
    if status != 0 or got == 0:
        return got, status
    _spectrum(problem, window, one, t_start, period, spp, lines, response, forcing)
    _record_result(result_ints, result_floats, final_state, end_state, one, np.int64(method),
                   counters[_EVALUATIONS_COUNTER], simulated, float(switches), 0.0)
    _write_seed(seed_out, x_star, False, 0.0, scale, jac, seed_in, stiff, period)
    return got, 0


_F1 = types.float64[::1]
#: Signature of :func:`steady_state_case` (it is called through a pointer).
STEADY_STATE_SIGNATURE = types.void(
    PROBLEM_TYPE, types.boolean, ADVANCE_TYPE, ADVANCE_TYPE, _F1, types.float64, _F1,
    types.int64, _F1, _F1, types.int64, _F1, types.complex128[::1], types.complex128[::1],
    _F1, _F1, types.int64[::1], _F1, _F1, _F1)
STEADY_STATE_TYPE = types.FunctionType(STEADY_STATE_SIGNATURE)


@njit(cache=True, no_cpython_wrapper=True)
def steady_state_case(problem, switching, explicit, stiff, y0, period, lines, spp, error_scale,
                      reference_scale, invariant_kind, settings, response, forcing,
                      final_state, result_floats, result_ints, violation, seed_in, seed_out):
    """Periodic steady state of one run (see the module docstring).

    Parameters
    ----------
    problem : tuple
        From :func:`~airsusp.engine.batch_integrator.make_problem`.
    switching : bool
        Whether the valve law switches.
    explicit, stiff : first-class functions
        :func:`~airsusp.engine.batch_integrator.advance` (Dormand-Prince) and
        :func:`~airsusp.engine.batch_radau.advance_radau` (Radau IIA), called
        through pointers (``ADVANCE_TYPE``). Dormand-Prince is tried on the
        first eighth of period 1; when its cost per period exceeds
        ``stiff_trial`` evaluations per cycle of the highest line (per period
        for a sine), Radau IIA integrates period 1, and the
        one that needed fewer right-hand-side evaluations per unit time
        integrates the rest of the run.
    y0 : ndarray
        Initial state (static equilibrium) [SI].
    period : float
        Input period T [s].
    lines : ndarray
        Line frequencies [Hz].
    spp : int
        Samples per input period for the DFT [-].
    error_scale : ndarray
        A-priori characteristic amplitude of each state [SI]. The integrator
        keeps each local error below ``integrator tolerance`` times the
        state's measured oscillation scale, clipped to
        ``[1e-3, 1] * error_scale``.
    reference_scale : ndarray
        The reference engine's state scales (floor of the oscillation scale) [SI].
    invariant_kind : int
        Which quantities the period map conserves.
    settings : ndarray
        Options (indices in this module).
    response, forcing : ndarray of complex
        Output: Fourier coefficients of body and input displacement [m].
    final_state : ndarray
        Output: state at the end [SI].
    result_floats, result_ints : ndarray
        Output: simulated time [s], switches per period [-], spectral radius
        [-]; period multiple, status, method, evaluations.
    violation : ndarray
        Output: time [s] and state of a physical-range violation.
    seed_in : ndarray, shape (SEED_SIZE,)
        The previous run of the chain's orbit (``SEED_*`` layout; not valid:
        a cold start). With a valid seed, the run first tries a warm start:
        one period from the seed's state, then Newton shooting on the
        1-period map from there with the seed's Jacobian (taken afresh
        every ``SEED_MAX_AGE`` runs), accepted for a stable orbit that the
        run is seen to approach and that closes on itself; anything else
        (no convergence, an unstable orbit, another period multiple) falls
        back to the cold start from ``y0``, whose result is then the
        cold one to the last bit.
    seed_out : ndarray, shape (SEED_SIZE,)
        Output: this run's seed for the next run of its chain.
    """
    n = y0.shape[0]
    seed_out[SEED_VALID] = 0.0
    seed_out[SEED_UNSTABLE] = 0.0
    ONE = np.int64(1)  # not a literal: one specialisation of _orbit and _spectrum
    tolerance = settings[TOLERANCE]
    max_multiple = int(settings[MAX_MULTIPLE])
    min_periods = int(settings[MIN_PERIODS])
    max_time = settings[MAX_TIME]
    integrator_tol = settings[INTEGRATOR_TOLERANCE]
    shooting = settings[SHOOTING] != 0.0
    early_exit = settings[EARLY_EXIT] != 0.0
    settle_guess = settings[SETTLE_GUESS]
    fd_step = settings[FD_STEP]
    max_steps = int(settings[MAX_STEPS])
    stiff_trial = settings[STIFF_TRIAL]
    # Differences below the integration noise cannot be resolved: the noise
    # of the period map is about (steps per period) x (local tolerance)
    # where the orifice law is not smooth (measured, docs/performance.md).
    accept = max(tolerance, settings[NOISE_FACTOR] * integrator_tol)
    min_window = max(1, int(math.ceil(settings[SETTLE_WINDOW] / period)))
    # The test for "never" measures contractions over two windows of a
    # quarter of the settle window (EXIT_WINDOW) and judges them at the rate
    # per half of it: only one fast enough to pass the reference test before
    # max_time counts.
    exit_window = max(1, int(math.ceil(EXIT_WINDOW * settings[SETTLE_WINDOW] / period)))
    judge_window = max(1, int(math.ceil(0.5 * settings[SETTLE_WINDOW] / period)))
    max_periods = int(min(settings[MAX_PERIODS],
                          max(math.ceil(max_time / period),
                              4 * max(max_multiple, min_window) + 1)))
    highest = 0.0
    for q in range(lines.shape[0]):
        highest = max(highest, lines[q])
    h_max = 0.125 / highest
    # A period holding many cycles of the highest line (a multisine) takes
    # as many times more steps, and the noise of its period map grows with
    # them, about as their square root (measured: boundary differences of
    # 3-8e-5 for 300 cycles at the single-sine tolerance, against the level
    # of 1e-5): the local tolerance shrinks by that root, the level stays.
    cycles = max(1.0, highest * period)
    local_tol = integrator_tol / math.sqrt(cycles)
    atol = np.empty(n)
    for c in range(n):
        atol[c] = local_tol * error_scale[c]
    for q in range(RESULT_INTS):
        result_ints[q] = 0
    for q in range(RESULT_FLOATS):
        result_floats[q] = 0.0
    y = y0.copy()
    K = np.empty((7, n))
    work = np.empty((4, n))
    signs = np.ones(factor_count(problem))
    counters = np.zeros(COUNTERS, np.int64)
    g0 = np.empty(MAX_INVARIANTS)
    invariant_count = _invariant_values(problem, invariant_kind, 0.0, y0, g0)
    no_times = np.empty(0)
    no_samples = np.empty((0, n))
    advance = explicit
    uses_stiff = False
    explicit_rate = 0.0
    trial_state = np.empty(n)
    trial_signs = np.ones(signs.shape[0])
    if switching:
        probe = y0.copy()
        probe_signs = np.ones(signs.shape[0])
        _, _, _, status = advance(problem, False, True, 0.0, PROBE_TIME, probe, K, work[:4],
                                  PROBE_TIME, probe_signs, 0.0, atol, h_max, no_times,
                                  no_samples, 0, counters, max_steps, violation)
        if status != 0:
            result_ints[STATUS] = status
            return
        initial_signs(problem, 0.0, y, probe, signs)
    boundaries = np.empty((max_periods + 1, n))
    modes = np.zeros(max_periods + 1, np.int64)
    for c in range(n):
        boundaries[0, c] = y[c]
    modes[0] = mode_of(signs) if switching else 0
    ring = np.empty((max_multiple * spp, n))
    ring_low = np.empty((max_multiple, n))
    ring_high = np.empty((max_multiple, n))
    ring_switches = np.zeros(max_multiple, np.int64)
    window = np.empty((max_multiple * spp, n))
    times = np.empty(spp)
    scale = np.empty(n)
    x_star = np.empty(n)
    image = np.empty(n)
    end_state = np.empty(n)
    step_time = period / spp
    h = min(h_max, period / 64.0)
    simulated = 0.0
    attempts = np.zeros(max_multiple + 1, np.int64)
    next_try = np.zeros(max_multiple + 1, np.int64)
    forced_unavailable = False
    pending = False
    pending_k = np.int64(0)  # not a literal: one specialisation of _orbit
    pending_j = 0
    pending_distance = 0.0
    pending_deadline = 0
    pending_radius = 0.0
    pending_x = np.empty(n)
    pending_scale = np.empty(n)
    pending_signs = np.ones(signs.shape[0])
    pending_jac = np.empty((n, n))
    pending_atol = np.empty(n)
    pending_h = 0.0
    next_extrapolation = 0
    shot_jac = np.empty((n, n))
    shot_noise = np.zeros(4)
    sampled = np.empty((2, n))
    # The unstable forced orbit, when this run finds one (handed on).
    unstable = False
    unstable_x = np.empty(n)
    unstable_scale = np.empty(n)
    unstable_jac = np.empty((n, n))
    lost = 0.0
    noise_floor = 0.0
    level = accept
    pending_error = np.empty(n)
    radius = 0.0
    multiple = 0
    method = NOT_PERIODIC_AT_MAX_TIME
    done = 0
    # 0. Warm start from the chain's previous orbit: Newton shooting where
    # this run would shoot or the seed brings a Jacobian; else extrapolation
    # of the boundary states of the run from there.
    warm = (shooting and seed_in[SEED_VALID] != 0.0
            and (not switching or seed_in[SEED_STREAK] >= SEED_STREAK_SWITCHING)
            and max(period, seed_in[SEED_PERIOD]) <= SEED_MAX_STEP * min(
                period, seed_in[SEED_PERIOD]))
    warm_shot = warm and (seed_in[SEED_JACOBIAN] != 0.0
                          or (n + 5) * period < 0.5 * settle_guess)
    wy = np.empty(n)
    wscale = np.empty(n)
    watol = atol.copy()
    wsigns = np.ones(signs.shape[0])
    if warm:
        for c in range(n):
            wy[c] = seed_in[SEED_STATE + c]
        if switching:
            wprobe = wy.copy()
            wprobe_signs = np.ones(signs.shape[0])
            _, _, _, status = explicit(problem, False, True, 0.0, PROBE_TIME, wprobe, K,
                                       work[:4], PROBE_TIME, wprobe_signs, 0.0, watol, h_max,
                                       no_times, no_samples, 0, counters, max_steps, violation)
            if status == 0:
                initial_signs(problem, 0.0, wy, wprobe, wsigns)
            else:
                warm = False
    if warm:
        # Extrapolation (low frequencies): the method the neighbour ended with
        # (the cold rule chose it there). Shooting: the cold rule, Dormand-
        # Prince's rate on an eighth of the period against stiff_trial (an
        # inherited Radau IIA would stay on up the sweep, where it costs more).
        wh = h
        wstiff = seed_in[SEED_STIFF] != 0.0
        if warm_shot:
            wstiff = _explicit_rate(problem, switching, explicit, wy, wsigns, trial_state,
                                    trial_signs, period, K, work[:4], wh, watol, h_max,
                                    no_times, no_samples, counters, max_steps,
                                    violation) > stiff_trial * cycles
            # The secant predictor along the chain from the two orbits before
            # (Newton restores the conserved air mass; the extrapolation
            # below could not, so it starts from the seed's state itself).
            _secant_predictor(seed_in, period, wy, True)
        wadvance = stiff if wstiff else explicit
    if warm and not warm_shot:
        # Reduced rank extrapolation from the third boundary on, over as many
        # modes as the boundaries allow (the cold run's q from the sixth):
        # the run starts close, so its transient lives in its slowest modes;
        # accepted by the cold rule (one period from x* closes on itself
        # within level * (1 - rate)). The start: the secant predictor from
        # the two orbits before, moved back onto the conserved air mass
        # (the run keeps the air mass it starts with).
        if _secant_predictor(seed_in, period, wy, False):
            for c in range(n):
                wscale[c] = seed_in[SEED_SCALE + c]
            _onto_invariants(problem, invariant_kind, wy, wscale, g0)
        full = n - invariant_count
        warm_boundaries = np.empty((full + 4, n))
        for c in range(n):
            warm_boundaries[0, c] = wy[c]
        for jw in range(1, full + 4):
            slot = (jw - 1) % max_multiple
            for m in range(spp):
                times[m] = (jw - 1) * period + m * step_time
            _, wh, _, status = wadvance(problem, switching, jw == 1, (jw - 1) * period,
                                        jw * period, wy, K, work[:4], wh, wsigns, 0.0, watol,
                                        h_max, times, ring[slot * spp:(slot + 1) * spp], 0,
                                        counters, max_steps, violation)
            simulated += period
            if status != 0:
                break
            for c in range(n):
                warm_boundaries[jw, c] = wy[c]
            _record_period(ring, slot, spp, wy, ring_low, ring_high, min(jw, max_multiple),
                           reference_scale, error_scale, local_tol, wscale, watol)
            if jw < 2:
                continue
            residual, last_step, rate = _extrapolate(warm_boundaries, jw, min(full, jw - 1),
                                                     wscale, x_star)
            if residual <= accept and last_step <= EXTRAPOLATE_STEP and rate < 1.0:
                simulated += period
                got, status = _accept_extrapolated(
                    problem, switching, wadvance, x_star, wsigns, jw * period, period, spp,
                    watol, h_max, wh, wscale, accept, rate, window, counters, violation,
                    max_steps, end_state, lines, response, forcing, result_ints, result_floats,
                    final_state, WARM_EXTRAPOLATED, simulated, seed_out, shot_jac, seed_in,
                    wstiff)
                if status != 0:
                    break
                if got > 0:
                    return
    if warm and warm_shot:
        # Newton from the seed's state, in the seed's scale (its orbit's: the
        # neighbour's oscillation amplitudes); this run's own orbit then
        # gives the scale handed on.
        status = 0
        for c in range(n):
            wscale[c] = seed_in[SEED_SCALE + c]
            watol[c] = local_tol * min(error_scale[c], max(wscale[c], 1e-3 * error_scale[c]))
        if status == 0:
            max_age = SEED_MAX_AGE if switching else SEED_MAX_AGE_FIXED
            given = seed_in[SEED_JACOBIAN] != 0.0 and seed_in[SEED_AGE] < max_age
            if given:
                for a in range(n):
                    for b in range(n):
                        shot_jac[a, b] = seed_in[SEED_MATRIX + a * n + b]
            refresh = 0.97
            if given and switching:
                refresh -= SEED_DRIFT * (seed_in[SEED_AGE] + 1.0)
            for m in range(spp):
                times[m] = m * step_time
            outcome, rho, spent, status = _shoot(problem, switching, wadvance, ONE, period, wy,
                                                 wsigns, 0.0, watol, h_max, wh, wscale,
                                                 invariant_kind, g0, accept, fd_step, counters,
                                                 violation, max_steps, x_star, image, shot_jac,
                                                 shot_noise, given, refresh, times,
                                                 window[:spp], sampled)
            simulated += spent
            wlevel = max(accept, 3.0 * shot_noise[0])
            if status == 0 and outcome == _SHOT_STABLE:
                # Is the run heading there? Its next period (the shot's first
                # map) must follow the linearised map, as in step 4.
                for c in range(n):
                    pending_error[c] = (wy[c] - x_star[c]) / wscale[c]
                wdistance = max(_scaled_distance(wy, x_star, wscale), wlevel)
                mismatch = _prediction_mismatch(shot_jac, pending_error, ONE, image, x_star,
                                                wscale)
                # A cold run would confirm this orbit before max_time (else it
                # reports not periodic, step 4): from the static equilibrium's
                # distance, with margin 2; anything closer to the limit goes cold.
                needed = _periods_to_pass(_scaled_distance(y0, x_star, wscale), rho, ONE,
                                          max(min_window, 2), wlevel)
                if (mismatch <= 0.2 * wdistance + 10.0 * wlevel
                        and 2.0 * (min_periods + needed) * period <= max_time):
                    # The orbit: the last Newton map's samples when that map
                    # closes on itself as _orbit would require (it starts
                    # within one Newton step, below the level, of x*); else
                    # one period integrated from x*.
                    if (shot_noise[2] != 0.0
                            and _scaled_distance(sampled[1], sampled[0], wscale)
                            <= 10.0 * wlevel):
                        got = 1
                        switches = int(shot_noise[3])
                        orbit_start = 0.0
                        for c in range(n):
                            end_state[c] = sampled[1, c]
                    else:
                        got, switches, status = _orbit(problem, switching, wadvance, x_star,
                                                       wsigns, ONE, 2.0 * period, period, spp,
                                                       watol, h_max, wh, wscale, wlevel,
                                                       10.0 * wlevel, window, counters,
                                                       violation, max_steps, end_state)
                        simulated += period
                        orbit_start = 2.0 * period
                    if status == 0 and got == 1:
                        _spectrum(problem, window, ONE, orbit_start, period, spp, lines,
                                  response, forcing)
                        _record_result(result_ints, result_floats, final_state, end_state,
                                       ONE, np.int64(WARM_SHOT),
                                       counters[_EVALUATIONS_COUNTER], simulated,
                                       float(switches), rho)
                        age = 0.0 if shot_noise[1] != 0.0 else seed_in[SEED_AGE] + 1.0
                        # The orbit's own scale (the cold rule, over its period)
                        # and the Jacobian in it, for the next run.
                        for c in range(n):
                            low = x_star[c]
                            high = x_star[c]
                            for m in range(spp):
                                low = min(low, window[m, c])
                                high = max(high, window[m, c])
                            image[c] = max(0.5 * (high - low), 1e-6 * reference_scale[c])
                        for a in range(n):
                            for b in range(n):
                                shot_jac[a, b] *= (wscale[a] / image[a]) * (image[b] / wscale[b])
                        _write_seed(seed_out, x_star, True, age, image, shot_jac, seed_in,
                                    wstiff, period)
                        return
    if warm:
        # Nothing found warm: the cold start, as if the seed had not been there.
        for c in range(n):
            violation[c] = 0.0
        violation[n] = 0.0
    for j in range(1, max_periods + 1):
        t0 = (j - 1) * period
        slot = (j - 1) % max_multiple
        for m in range(spp):
            times[m] = t0 + m * step_time
        switches_before = counters[SWITCHES]
        samples = ring[slot * spp:(slot + 1) * spp]
        if j == 1:
            # Measure and choose: Dormand-Prince on the first eighth of the
            # period (a trial, thrown away); if its rate exceeds stiff_trial
            # evaluations per period, Radau IIA integrates period 1, and the
            # cheaper of the two per unit time integrates the rest.
            explicit_rate = _explicit_rate(problem, switching, explicit, y, signs, trial_state,
                                           trial_signs, period, K, work[:4], h, atol, h_max,
                                           no_times, no_samples, counters, max_steps,
                                           violation)
            if explicit_rate > stiff_trial * cycles:
                advance = stiff
                uses_stiff = True
        before = counters[_EVALUATIONS_COUNTER]
        _, h, _, status = advance(problem, switching, j <= 3, t0, j * period, y, K, work[:4], h,
                                  signs, 0.0, atol, h_max, times, samples, 0, counters,
                                  max_steps, violation)
        if j == 1 and explicit_rate > stiff_trial * cycles:
            if counters[_EVALUATIONS_COUNTER] - before >= explicit_rate:
                advance = explicit
                uses_stiff = False
        simulated += period
        if status != 0:
            result_ints[STATUS] = status
            result_floats[SIMULATED_TIME] = simulated
            return
        for c in range(n):
            boundaries[j, c] = y[c]
        modes[j] = mode_of(signs) if switching else 0
        ring_switches[slot] = counters[SWITCHES] - switches_before
        done = j
        _record_period(ring, slot, spp, y, ring_low, ring_high, min(j, max_multiple),
                       reference_scale, error_scale, local_tol, scale, atol)
        if j < min_periods:
            continue
        # Is the run closing in on a candidate orbit?
        if pending and (j - pending_j) % pending_k == 0:
            distance = _scaled_distance(y, pending_x, pending_scale)
            # The linearised map's prediction of the run's deviation after
            # m = (j - pending_j) / k maps is J^m e0.
            mismatch = _prediction_mismatch(pending_jac, pending_error,
                                            (j - pending_j) // pending_k, y, pending_x,
                                            pending_scale)
            follows = mismatch <= 0.2 * pending_distance + 10.0 * level
            if ((follows and j - pending_j >= pending_k)
                    or distance <= 0.5 * pending_distance or distance <= 10.0 * level):
                got, switches, status = _orbit(problem, switching, advance, pending_x,
                                               pending_signs, pending_k,
                                               pending_j * period, period, spp, pending_atol,
                                               h_max, pending_h, pending_scale, level,
                                               10.0 * level, window, counters,
                                               violation, max_steps, end_state)
                simulated += pending_k * period
                if status != 0:
                    result_ints[STATUS] = status
                    result_floats[SIMULATED_TIME] = simulated
                    return
                if got > 0:
                    _spectrum(problem, window, got, pending_j * period, period, spp, lines,
                              response, forcing)
                    _record_result(result_ints, result_floats, final_state, end_state, got,
                                   np.int64(SHOT), counters[_EVALUATIONS_COUNTER], simulated,
                                   switches / got, pending_radius)
                    if got == 1:
                        _write_seed(seed_out, pending_x, True, 0.0, pending_scale, pending_jac,
                                    seed_in, uses_stiff, period)
                    return
                pending = False
            elif not follows or j >= pending_deadline:
                pending = False
                if pending_k == 1:
                    forced_unavailable = True
        # 1. Settled (the reference's test on the boundary states)?
        k = detect_period_multiple(boundaries, j + 1, scale, level, max_multiple, min_window)
        if k > 0:
            same = True
            for i in range(k):
                if modes[j - i] != modes[j - i - k]:
                    same = False
            if same:
                multiple = k
                method = SETTLED
                break
        # 1b. Settling, accelerated: extrapolate the boundary states to the
        # fixed point and check that the run from there closes on itself.
        extrapolate_modes = n - invariant_count
        if (shooting and not pending and j >= next_extrapolation
                and j - extrapolate_modes - 1 >= 0):
            residual, last_step, rate = _extrapolate(boundaries, j, extrapolate_modes, scale,
                                                     x_star)
            if residual <= level and last_step <= EXTRAPOLATE_STEP and rate < 1.0:
                simulated += period
                got, status = _accept_extrapolated(
                    problem, switching, advance, x_star, signs, j * period, period, spp, atol,
                    h_max, h, scale, level, rate, window, counters, violation, max_steps,
                    end_state, lines, response, forcing, result_ints, result_floats,
                    final_state, EXTRAPOLATED, simulated, seed_out, shot_jac, seed_in,
                    uses_stiff)
                if status != 0:
                    result_ints[STATUS] = status
                    result_floats[SIMULATED_TIME] = simulated
                    return
                if got > 0:
                    return
                next_extrapolation = j + 2
        # 2. Shooting, where it is cheaper than settling.
        if shooting and not pending:
            cost = n + 5
            candidate = _shooting_candidate(boundaries, j, attempts, next_try, max_multiple,
                                            min_window, min_periods, cost, period,
                                            settle_guess, scale, level, lost)
            if candidate > 0:
                k = candidate
                # The first k = 1 shot after a neighbour with an unstable forced
                # orbit: from that orbit, with its Jacobian (the verdict is taken
                # from a fresh one at the solution all the same); kept only when
                # it finds that orbit unstable here too.
                seeded = (k == 1 and attempts[1] == 0 and seed_in[SEED_UNSTABLE] != 0.0
                          and max(period, seed_in[SEED_PERIOD]) <= SEED_MAX_STEP * min(
                              period, seed_in[SEED_PERIOD]))
                attempts[k] += 1
                next_try[k] = j + max(min_window, 2 * k)
                if seeded:
                    for a in range(n):
                        end_state[a] = seed_in[SEED_STATE + a]
                        for b in range(n):
                            shot_jac[a, b] = (seed_in[SEED_MATRIX + a * n + b]
                                              * (seed_in[SEED_SCALE + a] / scale[a])
                                              * (scale[b] / seed_in[SEED_SCALE + b]))
                    outcome, rho, spent, status = _shoot(problem, switching, advance, ONE,
                                                         period, end_state, signs, j * period,
                                                         atol, h_max, h, scale, invariant_kind,
                                                         g0, level, fd_step, counters,
                                                         violation, max_steps, x_star, image,
                                                         shot_jac, shot_noise, True, 0.97,
                                                         no_times, no_samples, sampled)
                    if status != 0 or outcome != _SHOT_UNSTABLE:
                        # Only the neighbour's orbit found unstable here stands
                        # for the run's own shot: a stable orbit reached from
                        # there may be another one than the run's (the direct law
                        # at 6.23 Hz after 5 Hz: a stable period-1 orbit beside
                        # the 5T response). Anything else: the run's own shot,
                        # as if this one had not been (its periods not counted
                        # as lost).
                        for c in range(n + 1):
                            violation[c] = 0.0
                        simulated += spent
                        seeded = False
                if not seeded:
                    outcome, rho, spent, status = _shoot(problem, switching, advance, k,
                                                         period, y, signs, j * period, atol,
                                                         h_max, h, scale, invariant_kind, g0,
                                                         level, fd_step, counters, violation,
                                                         max_steps, x_star, image, shot_jac,
                                                         shot_noise, False, 0.97, no_times,
                                                         no_samples, sampled)
                noise_floor = max(noise_floor, shot_noise[0])
                if outcome == _SHOT_FAILED or (outcome == _SHOT_UNSTABLE and k >= 2):
                    # An unstable forced (k = 1) orbit is a finding (it
                    # allows the early exit); anything else found nothing.
                    lost += spent / period
                level = max(accept, 3.0 * noise_floor)
                simulated += spent
                if status != 0:
                    result_ints[STATUS] = status
                    result_floats[SIMULATED_TIME] = simulated
                    return
                if outcome == _SHOT_UNSTABLE and k == 1:
                    forced_unavailable = True
                    radius = rho
                    unstable = True
                    for a in range(n):
                        unstable_x[a] = x_star[a]
                        unstable_scale[a] = scale[a]
                        for b in range(n):
                            unstable_jac[a, b] = shot_jac[a, b]
                if outcome == _SHOT_STABLE:
                    distance = _scaled_distance(y, x_star, scale)
                    window_k = max(min_window, 2 * k)
                    rate = rho ** (1.0 / k)
                    needed = _periods_to_pass(distance, rate, k, window_k, level)
                    if (j + needed) * period > max_time:
                        # Stable, but the reference test could not confirm it
                        # before max_time: not periodic, as the reference says.
                        radius = rho
                        method = NOT_PERIODIC_EARLY
                        break
                    pending = True
                    pending_k = k
                    pending_j = j
                    pending_radius = rho
                    pending_distance = max(distance, level)
                    pending_h = h
                    for q in range(signs.shape[0]):
                        pending_signs[q] = signs[q]
                    for c in range(n):
                        pending_x[c] = x_star[c]
                        pending_scale[c] = scale[c]
                        pending_error[c] = (y[c] - x_star[c]) / scale[c]
                        pending_atol[c] = atol[c]
                        for b in range(n):
                            pending_jac[c, b] = shot_jac[c, b]
                    if rho > 0.0:
                        verify = math.log(0.1) / math.log(max(rho, 1e-3))
                    else:
                        verify = 1.0
                    pending_deadline = j + k * (int(1.5 * verify) + 2)
                    if distance <= level:
                        pending_deadline = j
        # 3. Never periodic within max_time?
        if early_exit and forced_unavailable and not pending and _hopeless(
                boundaries, j, max_multiple, exit_window, judge_window, scale, level, period,
                max_time):
            method = NOT_PERIODIC_EARLY
            break
    used = multiple if multiple > 0 else 1
    first = done - used + 1
    total_switches = 0
    for q in range(used):
        slot = (first + q - 1) % max_multiple
        total_switches += ring_switches[slot]
        for m in range(spp):
            for c in range(n):
                window[q * spp + m, c] = ring[slot * spp + m, c]
    _spectrum(problem, window, used, (done - used) * period, period, spp, lines, response,
              forcing)
    _record_result(result_ints, result_floats, final_state, y, multiple, method,
                   counters[_EVALUATIONS_COUNTER], simulated, total_switches / used, radius)
    if multiple == 1:
        _write_seed(seed_out, y, False, 0.0, scale, shot_jac, seed_in, uses_stiff, period)
    elif unstable:
        seed_out[SEED_UNSTABLE] = 1.0
        seed_out[SEED_PERIOD] = period
        for a in range(n):
            seed_out[SEED_STATE + a] = unstable_x[a]
            seed_out[SEED_SCALE + a] = unstable_scale[a]
            for b in range(n):
                seed_out[SEED_MATRIX + a * n + b] = unstable_jac[a, b]
