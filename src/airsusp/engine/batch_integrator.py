"""Compiled integration of one run: Dormand-Prince 5(4), dense output, located switches.

The building block of the batch engine (:mod:`airsusp.engine.batch`). It
knows no physics: every derivative is the model's own compiled right-hand
side from the registry (:data:`airsusp.models.MODELS`), fed by
:func:`~airsusp.excitation.excitation_input`, with the valve opening from
:func:`~airsusp.control.commanded_diameter` - the very functions the scipy
reference path calls.

A run is described by a *problem* tuple (see :func:`make_problem`) and
advanced by :func:`advance` between two times. The hybrid semantics of the
on/off valve laws are those of the reference engine
(:mod:`airsusp.engine.reference`): the switching function is the product of
two factors (:func:`~airsusp.control.switching_factors`); the engine tracks
the sign of each factor, the valve mode is 1 when their product is positive,
and every zero of either factor flips the mode. A zero is located inside the
step as the root of the factor evaluated on the step's interpolant (dense
output of order four); the step is cut there, the state taken from the
interpolant, and the integration restarts with the new valve opening.

Step control (Hairer, Norsett, Wanner 1993, sections II.4 and IV.2): the
error of the embedded fourth-order solution in the RMS norm scaled by
``atol_i + rtol max(|y_i|, |y_new_i|)`` is kept below one by a PI
controller (exponents 0.17 and 0.04, safety 0.9, factors in [0.2, 10]).
A stage that leaves the physical range (the right-hand side returns a
status) rejects the step, which is retried five times shorter; only if the
step shrinks to the rounding level is the run stopped with that status.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types

from airsusp.control import (
    ADD,
    CHATTER_COUNT,
    CHATTER_GAP,
    FIXED,
    SKYHOOK_CONTINUOUS,
    commanded_diameter,
    hysteresis_bands,
    switching_factors,
    tracked_factors,
)
from airsusp.engine import tableau
from airsusp.errors import STATUS_CHATTER, STATUS_MAX_STEPS, STATUS_NONFINITE
from airsusp.excitation import excitation_input
from airsusp.models import MODELS
from airsusp.models import layout as L
from airsusp.models.compiled import (
    model_channel_table,
    model_response,
    model_rhs,
    model_state_count,
    model_track_count,
)

__all__ = [
    "ADVANCE_SIGNATURE",
    "ADVANCE_TYPE",
    "MODEL_FUNCTIONS",
    "PROBLEM_TYPE",
    "advance",
    "attempt_step",
    "count_rapid_switch",
    "simultaneous",
    "derivative",
    "derivative_inline",
    "factor_count",
    "factor_values",
    "flip_signs",
    "input_values",
    "initial_signs",
    "make_problem",
    "mode_of",
    "PROBE_TIME",
    "pi_step",
    "raw_factors",
    "register_switch",
    "rejected_step",
    "trial_step",
    "record_violation",
    "valve_diameter",
]

#: Model code -> rhs the compiled kernel calls (:mod:`airsusp.models.compiled`
#: selects it by the code).
MODEL_FUNCTIONS = {spec.code: spec.rhs for spec in MODELS.values()}

_F1 = types.float64[::1]
_F2 = types.float64[:, ::1]
_I1 = types.int64[::1]
#: numba type of the problem tuple (:func:`make_problem`).
PROBLEM_TYPE = types.Tuple((types.int64, types.int64, _F1, _F1, _F1, _F1, types.boolean,
                            types.int64, _F1, _F1, _F1, types.int64, types.int64, _I1, _F1,
                            _F1, _F1, _F1, _F1, _F1, _F1, types.int64, types.int64,
                            types.boolean))
#: Signature of :func:`advance`, for passing it as a first-class function:
#: callers then call it through a pointer instead of linking (and
#: re-optimising, and generating machine code for) their own copy of it.
ADVANCE_SIGNATURE = types.Tuple((types.float64, types.float64, types.int64, types.int64))(
    PROBLEM_TYPE, types.boolean, types.boolean, types.float64, types.float64, _F1, _F2, _F2,
    types.float64, _F1, types.float64, _F1, types.float64, _F1, _F2, types.int64,
    types.int64[::1], types.int64, _F1)
ADVANCE_TYPE = types.FunctionType(ADVANCE_SIGNATURE)

_C = tableau.C
_A = tableau.A
_B = tableau.B
_E = tableau.E
_P = tableau.P

_SAFETY = 0.9
_ALPHA = 0.2 - 0.75 * 0.04  # PI controller, Hairer et al. (1993) IV.2
_BETA = 0.04
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0
_REJECT_FACTOR = 0.2

#: Probe time after the start, for factors that are zero at the start [s].
PROBE_TIME = 1e-6

#: Valve mode 0 as an int64, not a literal: a literal argument makes numba compile
#: a second specialisation of the callee (``derivative``, the valve law) for it.
MODE_ZERO = np.int64(0)

# Indices of the int64 counters array.
STEPS = 0
REJECTED = 1
SWITCHES = 2
EVALUATIONS = 3
COUNTERS = 4


# Fields of the problem tuple after the run's data (see make_problem).
_CHANNELS = 13   # (body velocity index, lower-end velocity index) per valve channel
_TRACKS = 14     # (delay [s], gain [-]) per input track (track 0: the input itself)
_DIAMETERS = 15  # scratch: each channel's orifice diameter [m]
_INPUTS = 16     # scratch: (displacement, velocity) of each track
_FACTORS = 17    # scratch: the 2 factors of each channel, at a step's end
_WORK = 18       # scratch: the factors, in the root finder
_THETAS = 19     # scratch: located zero of each factor (fraction of the step)
_COMMANDS = 20   # scratch: each channel's commanded diameter [m]
_LAG_BASE = 21   # index of channel 0's lagging diameter (the model's state count)
_OUTPUT = 22     # response the transfer function is taken of
_RATE = 23       # whether that response's hook gives its time integral


@njit(cache=True)
def make_problem(model, law, p, heights, volumes, areas, extrapolate, kind, first, second,
                 third, velocity_index, pressure_index, tracks, output, rate):
    """Bundle one run's data as the tuple the compiled functions take.

    Parameters
    ----------
    model : int
        Model code (:class:`~airsusp.models.ModelSpec` ``code``).
    law : int
        Valve-law code (:class:`~airsusp.control.ValveLaw` ``code``).
    p : ndarray
        Packed parameters (:func:`~airsusp.models.layout.pack_parameters`).
    heights, volumes, areas : ndarray
        Geometry knot tables [m], [m^3], [m^2].
    extrapolate : bool
        Whether the geometry extends beyond its table.
    kind : int
        Excitation kind (:data:`~airsusp.excitation.HARMONIC` ...).
    first, second, third : ndarray
        Excitation arrays (:meth:`Sine.arrays` ...).
    velocity_index : int
        Index of the sprung-mass velocity in the state.
    pressure_index : int
        Index of the air-spring pressure (the reservoir pressure follows it).
    tracks : ndarray
        (delay [s], gain [-]) of each input track the model takes, flat:
        track k sees ``gain * input(t - delay)`` (track 0 is the input).
    output : int
        The declared response the transfer function is taken of
        (:attr:`~airsusp.models.ModelSpec.responses`).
    rate : bool
        Whether that response's hook gives its time integral.

    Returns
    -------
    tuple
        The problem tuple.
    """
    channels = model_channel_table(model)
    count = channels.shape[0]
    track_count = model_track_count(model)
    return (model, law, p, heights, volumes, areas, extrapolate, kind, first, second, third,
            velocity_index, pressure_index, channels,
            np.ascontiguousarray(tracks[:2 * track_count]), np.zeros(count // 2),
            np.zeros(2 * track_count), np.zeros(count), np.zeros(count), np.zeros(count),
            np.zeros(count // 2), model_state_count(model), output, rate)


@njit(cache=True, inline="always")
def factor_count(problem):
    """Number of switching factors: two per valve channel [-]."""
    return problem[_CHANNELS].shape[0]


@njit(cache=True, inline="always")
def input_values(problem, t):
    """(displacement [m], velocity [m/s]) of every input track at t, interleaved.

    Track 0 is the excitation; track k >= 1 is ``gain_k * z0(t - delay_k)``
    (the rear wheel on the front's road, a pitch rig in anti-phase). The
    problem's scratch array, overwritten by the next call.
    """
    inputs = problem[_INPUTS]
    displacement, velocity = excitation_input(problem[7], t, problem[8], problem[9],
                                              problem[10])
    inputs[0] = displacement
    inputs[1] = velocity
    tracks = problem[_TRACKS]
    for k in range(1, inputs.shape[0] // 2):
        displacement, velocity = excitation_input(problem[7], t - tracks[2 * k], problem[8],
                                                  problem[9], problem[10])
        inputs[2 * k] = tracks[2 * k + 1] * displacement
        inputs[2 * k + 1] = tracks[2 * k + 1] * velocity
    return inputs


@njit(cache=True, inline="always")
def _lower_velocity(problem, c, y, inputs):
    """Velocity of channel c's air-spring lower end: a state or a track's input [m/s]."""
    index = problem[_CHANNELS][2 * c + 1]
    if index >= 0:
        return y[index]
    return inputs[2 * (-1 - index) + 1]


@njit(cache=True, inline="always")
def _command(problem, c, mode, y, inputs):
    """Orifice diameter the valve law commands channel c in ``mode`` at state y [m].

    ``mode`` is a bit mask: bit c is channel c's mode (1 when its switching
    function is > 0). Channel c's valve parameters are its quarter-car block.
    """
    p = problem[2]
    law = problem[1]
    o = c * L.PACKED_SIZE
    f1 = 1.0
    f2 = 1.0
    if law >= SKYHOOK_CONTINUOUS:
        # Continuous laws open in proportion to the factors' ratio.
        f1, f2 = switching_factors(law, y[problem[_CHANNELS][2 * c]],
                                   _lower_velocity(problem, c, y, inputs), 0.0,
                                   p[o + L.HYBRID_WEIGHT])
    return commanded_diameter(law, (mode >> c) & 1, f1, f2, p[o + L.VALVE_DIAMETER],
                              p[o + L.VALVE_D_MIN], p[o + L.VALVE_D_MAX])


@njit(cache=True, _nrt=False)
def valve_diameter(problem, mode, t, y):
    """Orifice diameter the law commands channel 0 in ``mode`` at (t, y) [m]."""
    return _command(problem, 0, mode, y, input_values(problem, t))


@njit(cache=True, _nrt=False)
def derivative(problem, t, y, dy, mode):
    """Write dy/dt at (t, y) with the valves in ``mode``; return the model status.

    With lagging valves (``valve_time_constant`` tau > 0, a switching law)
    the state ends with each channel's actual diameter d [m],
    ``tau d' = d_cmd - d`` (docs/valve-laws.md), and the orifice sees d.
    (:func:`derivative_inline`, as a function of its own.)
    """
    return derivative_inline(problem, t, y, dy, mode)


# Inlined into the stage loop of _step (6 of the 7 evaluations of a step):
# a call of a compiled function copies its arguments, and the problem tuple
# flattens to about 125 words (1 KB) - measured: those copies were 11 % of a
# 60 s road run and 7 % of the paper workload. Same code, so same bits.
@njit(cache=True, inline="always")
def derivative_inline(problem, t, y, dy, mode):
    """:func:`derivative`, inlined into its caller (the hot loops)."""
    model = problem[0]
    p = problem[2]
    inputs = input_values(problem, t)
    diameters = problem[_DIAMETERS]
    commands = problem[_COMMANDS]
    base = problem[_LAG_BASE]
    lag_states = y.shape[0] > base
    switching = problem[1] != FIXED
    for c in range(diameters.shape[0]):
        command = _command(problem, c, mode, y, inputs)
        commands[c] = command
        tau = p[c * L.PACKED_SIZE + L.VALVE_TIME_CONSTANT]
        diameters[c] = y[base + c] if lag_states and tau > 0.0 and switching else command
    status = model_rhs(model, y, dy, p, problem[3], problem[4], problem[5], problem[6],
                       diameters, inputs)
    if lag_states:
        for c in range(diameters.shape[0]):
            tau = p[c * L.PACKED_SIZE + L.VALVE_TIME_CONSTANT]
            dy[base + c] = ((commands[c] - y[base + c]) / tau if tau > 0.0 and switching
                            else 0.0)
    return status


@njit(cache=True, _nrt=False)
def response_value(problem, t, y):
    """The problem's response (the transfer function's output) at (t, y)."""
    return model_response(problem[0], problem[_OUTPUT], y, input_values(problem, t),
                          problem[2])


@njit(cache=True, _nrt=False)
def raw_factors(problem, t, y, out):
    """The two factors of each channel's switching function at (t, y) into ``out``.

    No hysteresis; channel c's are ``out[2c], out[2c + 1]``. Called at every
    accepted step and root-finder iteration: no reference counts here (they
    were 14 % of a switching law's road run); only the ADD law, which needs
    a scratch row, goes through a function that allocates.
    """
    if problem[1] == ADD:
        _add_factors(problem, t, y, out)
        return
    channels = problem[_CHANNELS]
    inputs = input_values(problem, t)
    for c in range(channels.shape[0] // 2):
        _channel_factors(problem, c, y, inputs, 0.0, out)


@njit(cache=True, _nrt=True)
def _add_factors(problem, t, y, out):
    """The ADD law's factors: they take z'' from a derivative into a scratch row."""
    channels = problem[_CHANNELS]
    # z'' does not depend on the valve opening: any mode gives it.
    scratch = np.empty(y.shape[0])
    derivative(problem, t, y, scratch, MODE_ZERO)
    inputs = input_values(problem, t)
    for c in range(channels.shape[0] // 2):
        _channel_factors(problem, c, y, inputs, scratch[channels[2 * c]], out)


@njit(cache=True, inline="always")
def _channel_factors(problem, c, y, inputs, acceleration, out):
    """Channel c's two switching factors into ``out[2c], out[2c + 1]``."""
    f1, f2 = switching_factors(problem[1], y[problem[_CHANNELS][2 * c]],
                               _lower_velocity(problem, c, y, inputs), acceleration,
                               problem[2][c * L.PACKED_SIZE + L.HYBRID_WEIGHT])
    out[2 * c] = f1
    out[2 * c + 1] = f2


@njit(cache=True, _nrt=False)
def factor_values(problem, t, y, signs, out):
    """The tracked factors (shifted by the hysteresis band) at (t, y) into ``out``."""
    raw_factors(problem, t, y, out)
    p = problem[2]
    for c in range(out.shape[0] // 2):
        b1, b2 = hysteresis_bands(problem[1], p[c * L.PACKED_SIZE + L.VALVE_HYSTERESIS])
        out[2 * c], out[2 * c + 1] = tracked_factors(out[2 * c], out[2 * c + 1], signs[2 * c],
                                                     signs[2 * c + 1], b1, b2)


@njit(cache=True, inline="always")
def record_violation(violation, t, state):
    """Store the time [s] and the state of a physical-range violation."""
    violation[0] = t
    for i in range(state.shape[0]):
        violation[1 + i] = state[i]


@njit(cache=True, _nrt=False)
def dense_coefficients(K, h, D):
    """Shampine's fourth-order interpolant of the last step as powers of theta.

    ``y(t + theta h) = y + sum_m D[m] theta^(m+1)`` with
    ``D[m] = h sum_i P[i, m] K_i`` (:mod:`airsusp.engine.tableau`).
    """
    n = K.shape[1]
    for m in range(4):
        for i in range(n):
            acc = 0.0
            for s in range(7):
                acc += _P[s, m] * K[s, i]
            D[m, i] = h * acc


@njit(cache=True, _nrt=False)
def polynomial_point(y, D, theta, out):
    """A step's interpolant ``y + sum_m D[m] theta^(m+1)`` at theta into ``out``."""
    for i in range(y.shape[0]):
        out[i] = y[i] + theta * (D[0, i] + theta * (D[1, i] + theta * (D[2, i]
                                                                       + theta * D[3, i])))


@njit(cache=True, _nrt=False)
def fill_samples(y, D, t, h, until, end_state, t_end, sample_times, samples, next_sample):
    """Fill the samples at times <= ``until`` from the step's interpolant.

    A sample at or after ``t_end`` (the end of the integration) takes
    ``end_state`` exactly. Returns the first sample not yet filled.
    """
    while next_sample < sample_times.shape[0] and sample_times[next_sample] <= until:
        if sample_times[next_sample] >= t_end:
            for i in range(y.shape[0]):
                samples[next_sample, i] = end_state[i]
        else:
            polynomial_point(y, D, (sample_times[next_sample] - t) / h, samples[next_sample])
        next_sample += 1
    return next_sample


# Inlined into attempt_step, its one caller: one copy of the problem tuple
# (about 1 KB, see derivative_inline) less per step.
@njit(cache=True, inline="always")
def _step(problem, t, h, y, K, y_new, stage, mode):
    """One Dormand-Prince step from (t, y) with K[0] = f(t, y); fills K[1:], y_new.

    Returns the first non-zero status of a stage (0 if all are physical).
    """
    n = y.shape[0]
    for s in range(1, 7):
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += _A[s, j] * K[j, i]
            stage[i] = y[i] + h * acc
        if s == 6:
            for i in range(n):
                y_new[i] = stage[i]
        status = derivative_inline(problem, t + _C[s] * h, stage, K[s], mode)
        if status != 0:
            return status
    return 0


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def _error_norm(y, y_new, K, h, rtol, atol):
    """RMS of the embedded error estimate scaled by atol + rtol max(|y|, |y_new|)."""
    n = y.shape[0]
    total = 0.0
    for i in range(n):
        err = h * (_E[0] * K[0, i] + _E[2] * K[2, i] + _E[3] * K[3, i] + _E[4] * K[4, i]
                   + _E[5] * K[5, i] + _E[6] * K[6, i])
        scale = atol[i] + rtol * max(abs(y[i]), abs(y_new[i]))
        total += (err / scale) ** 2
    return math.sqrt(total / n)


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def locate_zero(problem, y, D, h, t, index, signs, value_end, work):
    """theta in (0, 1] of the zero of factor ``index`` on the step's interpolant.

    The interpolant is :func:`polynomial_point` with coefficients ``D``. The
    factor has the tracked ``sign`` at the step's start and ``value_end``
    (of the other sign, or zero) at its end. Illinois variant of regula falsi
    (Dowell and Jarratt 1971), to the rounding level of t.
    """
    lo, hi = 0.0, 1.0
    g_lo = signs[index] * 1e-300
    g_hi = value_end
    if g_hi == 0.0:
        return 1.0
    side = 0
    width_tol = 4.0 * 2.220446049250313e-16 * (abs(t) + abs(h)) / abs(h)
    for _ in range(100):
        if hi - lo <= width_tol:
            break
        theta = hi - g_hi * (hi - lo) / (g_hi - g_lo)
        if not (lo < theta < hi):
            theta = 0.5 * (lo + hi)
        polynomial_point(y, D, theta, work)
        values = problem[_WORK]
        factor_values(problem, t + theta * h, work, signs, values)
        g = values[index]
        if g == 0.0:
            return theta
        if (g > 0.0) == (g_hi > 0.0):
            hi, g_hi = theta, g
            if side == 1:
                g_lo *= 0.5
            side = 1
        else:
            lo, g_lo = theta, g
            if side == -1:
                g_hi *= 0.5
            side = -1
    return hi


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def switch_in_step(problem, switching, y, D, y_new, t, h, t_end, last, signs, work):
    """The earliest zero of a switching factor inside the step from (t, y) to (t + h, y_new).

    Located on the interpolant ``D`` (:func:`polynomial_point`). Returns
    (which factor, -1 if none changed sign; its theta; the next factor's
    theta, 2 if no other crossed; the switch time [s], not after t_end on the
    last step). Every factor's theta (2 if it did not cross) is left in the
    problem's scratch for :func:`flip_signs`.
    """
    theta_switch = 2.0
    theta_second = 2.0
    which = -1
    if not switching:
        return which, theta_switch, theta_second, t
    ends = problem[_FACTORS]
    thetas = problem[_THETAS]
    factor_values(problem, t + h, y_new, signs, ends)
    for index in range(ends.shape[0]):
        g_end = ends[index]
        thetas[index] = 2.0
        if signs[index] * g_end <= 0.0:
            theta = locate_zero(problem, y, D, h, t, index, signs, g_end, work)
            thetas[index] = theta
            if theta < theta_switch:
                theta_second = theta_switch
                theta_switch = theta
                which = index
            elif theta < theta_second:
                theta_second = theta
    t_switch = t + theta_switch * h
    if last:
        t_switch = min(t_switch, t_end)
    return which, theta_switch, theta_second, t_switch


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def begin(problem, fresh, t, y, f0, mode, sample_times, samples, next_sample, counters,
          violation):
    """Start of an integration call: f0 = f(t, y) if ``fresh``, samples due at t.

    Returns (first sample not yet filled, the model's status at (t, y)).
    """
    if fresh:
        status = derivative(problem, t, y, f0, mode)
        counters[EVALUATIONS] += 1
        if status != 0:
            record_violation(violation, t, y)
            return next_sample, status
    while next_sample < sample_times.shape[0] and sample_times[next_sample] <= t:
        for i in range(y.shape[0]):
            samples[next_sample, i] = y[i]
        next_sample += 1
    return next_sample, 0


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def finish(problem, t, y, scratch, counters, violation):
    """The end state checked against the physical range (mode 0, as the reference)."""
    status = derivative(problem, t, y, scratch, MODE_ZERO)
    counters[EVALUATIONS] += 1
    if status != 0:
        record_violation(violation, t, y)
    return status


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def restart_at_switch(problem, t_switch, switch_state, y, f0, signs, which, theta_switch,
                      theta_second, h, mode, counters, last_switch, rapid, violation):
    """Move the run to a located switch and change the valve mode there.

    ``y`` takes ``switch_state``, the tracked signs flip
    (:func:`register_switch`) and ``f0`` becomes f in the new mode. Returns
    (mode, rapid-switch count, status): STATUS_CHATTER at CHATTER_COUNT rapid
    switches, else the model's status at the switch (recorded in
    ``violation`` if not 0).
    """
    for i in range(y.shape[0]):
        y[i] = switch_state[i]
    rapid = register_switch(signs, which, theta_switch, problem[_THETAS], t_switch, h, mode,
                            counters, last_switch, rapid)
    if rapid >= CHATTER_COUNT:
        record_violation(violation, t_switch, y)
        return mode, rapid, STATUS_CHATTER
    mode = mode_of(signs)
    status = derivative(problem, t_switch, y, f0, mode)
    counters[EVALUATIONS] += 1
    if status != 0:
        record_violation(violation, t_switch, y)
    return mode, rapid, status


@njit(cache=True)
def initial_signs(problem, t, y, probe, signs):
    """Set the tracked factor signs at the start of a run (the reference's rule).

    A factor that is exactly zero at (t, y) (a body at rest) takes the sign
    it has an instant later: ``probe`` is the state at ``t + PROBE_TIME``
    integrated with the valve in mode 0.
    """
    values = problem[_FACTORS]
    probed = problem[_WORK]
    raw_factors(problem, t, y, values)
    if np.min(np.abs(values)) <= 1e-12:
        raw_factors(problem, t + PROBE_TIME, probe, probed)
        for i in range(values.shape[0]):
            if abs(values[i]) <= 1e-12:
                values[i] = probed[i]
    for i in range(values.shape[0]):
        signs[i] = 1.0 if values[i] >= 0.0 else -1.0


@njit(cache=True, inline="always")
def count_rapid_switch(t_switch, last_switch, rapid):
    """Consecutive switches closer than CHATTER_GAP so far (the reference's rule).

    Returns the updated count; at CHATTER_COUNT the run stops with
    STATUS_CHATTER (:class:`~airsusp.errors.ChatteringError`).
    """
    return rapid + 1 if t_switch - last_switch <= CHATTER_GAP else 0


@njit(cache=True, inline="always")
def simultaneous(theta_first, theta_second, t, h):
    """Whether two located zeros (fractions of a step h at t) are one instant.

    Two zeros closer than twice the root finder's resolution (4 ulp of t)
    cannot be told apart: the engines treat them as one event.
    """
    return (theta_second <= 1.0
            and (theta_second - theta_first) * abs(h) <= 8.0 * 2.220446049250313e-16 * (
                abs(t) + abs(h)))


@njit(cache=True, inline="always")
def mode_of(signs):
    """Valve mode, a bit mask: bit c is 1 when channel c's switching function is > 0.

    Channel c's switching function is the product of factors 2c and 2c + 1.
    """
    mode = 0
    for c in range(signs.shape[0] // 2):
        if signs[2 * c] * signs[2 * c + 1] > 0.0:
            mode |= 1 << c
    return mode


@njit(cache=True, inline="always")
def flip_signs(signs, which, theta_switch, thetas, t_switch, h):
    """Flip the tracked sign of factor ``which`` at its located zero.

    Every other factor whose zero is the same instant (:func:`simultaneous`;
    ``thetas`` from :func:`switch_in_step`) flips too: one event.
    """
    signs[which] = -signs[which]
    for other in range(signs.shape[0]):
        if other != which and simultaneous(theta_switch, thetas[other], t_switch, h):
            # Both factors vanish at this instant (e.g. f1 = f2 / 2): one event.
            signs[other] = -signs[other]


@njit(cache=True, _nrt=False)
def rejected_step(err, h_try, exponent, safety, min_factor, reject_factor):
    """Step to retry after a rejected step of error ``err`` (> 1, or not finite) [s]."""
    if not math.isfinite(err):
        factor = reject_factor
    else:
        factor = max(min_factor, safety * err ** (-exponent))
    return h_try * min(1.0, factor)


@njit(cache=True, _nrt=False)
def pi_step(err, previous_error, h_try, alpha, beta, safety, min_factor, max_factor):
    """PI step-size proposal after an accepted step (Hairer et al. 1993, IV.2).

    Returns the next step [s] and the error to remember for the next call.
    """
    factor = safety * max(err, 1e-10) ** (-alpha) * previous_error ** beta
    factor = min(max_factor, max(min_factor, factor))
    return h_try * factor, max(err, 1e-4)


@njit(cache=True, _nrt=False)
def trial_step(h, h_max, t, t_end, steps, max_steps, y, violation):
    """The step to try from t [s] towards t_end: (capped h, h_try, last, status).

    The proposal h is capped by h_max; a step that would pass t_end (or
    stop within rounding of it) ends exactly there (``last``); one that
    would leave less than itself halves the remainder instead of leaving a
    sliver. After ``max_steps`` attempts of this call the status is
    STATUS_MAX_STEPS (the state recorded in ``violation``), else 0.
    """
    if steps >= max_steps:
        record_violation(violation, t, y)
        return h, 0.0, False, STATUS_MAX_STEPS
    h = min(h, h_max)
    remaining = t_end - t
    if h >= remaining * (1.0 - 1e-12):
        return h, remaining, True, 0
    if h > 0.5 * remaining:
        return h, 0.5 * remaining, False, 0
    return h, h, False, 0


@njit(cache=True, _nrt=False)
def register_switch(signs, which, theta_switch, thetas, t_switch, h, mode, counters,
                    last_switch, rapid):
    """Flip the tracked signs at a located zero; return the rapid-switch count.

    Factor ``which`` crossed at ``t_switch``; any other too whose zero is
    the same instant (:func:`flip_signs`). A switch is counted when the mode
    changes. At CHATTER_COUNT rapid switches the caller stops the run.
    """
    flip_signs(signs, which, theta_switch, thetas, t_switch, h)
    if mode_of(signs) != mode:
        counters[SWITCHES] += 1
    return count_rapid_switch(t_switch, last_switch, rapid)


#: Outcomes of :func:`attempt_step`.
ACCEPTED = 0
RETRY = 1
FAILED = 2
COLLAPSED = 3


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def attempt_step(problem, t, h, h_max, t_end, steps, max_steps, y, K, y_new, stage, mode, rtol,
                 atol, counters, violation):
    """One Dormand-Prince attempt from (t, y) towards t_end, with its step control.

    Returns (outcome, h, h_try, last, err, status). ``ACCEPTED``: ``y_new``
    holds the step of length h_try (to t_end exactly if ``last``) of error
    norm err, h is the capped proposal; ``RETRY``: rejected, try again with
    h; ``FAILED``: the run stops with ``status`` (recorded in ``violation``);
    ``COLLAPSED``: the error kept the step shrinking to the rounding level
    (the caller names the reason).
    """
    h, h_try, last, status = trial_step(h, h_max, t, t_end, steps, max_steps, y, violation)
    if status != 0:
        return FAILED, h, h_try, last, 0.0, status
    status = _step(problem, t, h_try, y, K, y_new, stage, mode)
    counters[EVALUATIONS] += 6
    if status != 0:
        counters[REJECTED] += 1
        if h_try <= 1e-13 * max(1.0, abs(t)):
            record_violation(violation, t + h_try, stage)
            return FAILED, h_try, h_try, last, 0.0, status
        return RETRY, _REJECT_FACTOR * h_try, h_try, last, 0.0, 0
    err = _error_norm(y, y_new, K, h_try, rtol, atol)
    if not err <= 1.0:
        counters[REJECTED] += 1
        h = rejected_step(err, h_try, _ALPHA, _SAFETY, _MIN_FACTOR, _REJECT_FACTOR)
        if h <= 1e-13 * max(1.0, abs(t)):
            return COLLAPSED, h, h_try, last, err, STATUS_NONFINITE
        return RETRY, h, h_try, last, err, 0
    counters[STEPS] += 1
    return ACCEPTED, h, h_try, last, err, 0


@njit(cache=True, no_cpython_wrapper=True)
def advance(problem, switching, fresh, t, t_end, y, K, work, h, signs, rtol, atol, h_max,
            sample_times, samples, next_sample, counters, max_steps, violation):
    """Integrate one run from t to exactly t_end.

    At t_end the state is checked against the physical range (the model's
    status with the valve in mode 0, as the reference does at every period).

    Parameters
    ----------
    problem : tuple
        From :func:`make_problem`.
    switching : bool
        Whether the valve law switches (locate factor zeros).
    fresh : bool
        Whether ``K[0]`` must first be set to f(t, y) (a new start).
    t, t_end : float
        Start and end time [s].
    y : ndarray
        State at t; overwritten with the state at t_end.
    K : ndarray, shape (7, n)
        Stage derivatives; on entry ``K[0]`` must be f(t, y) in the current
        mode, on exit it is f(t_end, y).
    work : ndarray, shape (4, n)
        Scratch rows.
    h : float
        Proposed step [s].
    signs : ndarray, shape (2,)
        Tracked signs of the switching factors (updated at each zero).
    rtol : float
        Relative tolerance [-].
    atol : ndarray
        Absolute tolerance of each state [SI].
    h_max : float
        Largest step [s].
    sample_times : ndarray
        Increasing output times [s]; those in (t, t_end] starting at
        ``next_sample`` are filled (and one exactly at t if it is next).
    samples : ndarray, shape (len(sample_times), n)
        Output states.
    next_sample : int
        Index of the first sample still to fill.
    counters : ndarray of int64
        Steps, rejected steps, switches, evaluations (accumulated).
    max_steps : int
        Step budget of this call.
    violation : ndarray, shape (n + 1,)
        On an error: the time [s] and the state at which it happened.

    Returns
    -------
    t : float
        t_end, or the time of failure [s].
    h : float
        Proposed next step [s].
    next_sample : int
        First sample not yet filled.
    status : int
        0, or the status code of the failure.
    """
    n = y.shape[0]
    y_new = work[0]
    stage = work[1]
    probe = work[2]
    D = np.empty((4, n))
    mode = mode_of(signs) if switching else 0
    next_sample, status = begin(problem, fresh, t, y, K[0], mode, sample_times, samples,
                                next_sample, counters, violation)
    if status != 0:
        return t, h, next_sample, status
    previous_error = 1e-4
    last_switch = -1e300
    rapid = np.int64(0)  # int64, not a literal 0: one specialisation of restart_at_switch
    n_samples = sample_times.shape[0]
    steps = np.int64(0)  # ... and of trial_step
    while t < t_end:
        outcome, h, h_try, last, err, status = attempt_step(
            problem, t, h, h_max, t_end, steps, max_steps, y, K, y_new, stage, mode, rtol, atol,
            counters, violation)
        steps += 1
        if outcome == FAILED:
            return t, h, next_sample, status
        if outcome == COLLAPSED:
            record_violation(violation, t, y)
            return t, h, next_sample, STATUS_NONFINITE
        if outcome == RETRY:
            continue
        h_next, previous_error = pi_step(err, previous_error, h_try, _ALPHA, _BETA, _SAFETY,
                                         _MIN_FACTOR, _MAX_FACTOR)
        if last and h_next < h:
            h_next = h
        if switching:
            dense_coefficients(K, h_try, D)
        which, theta_switch, theta_second, t_switch = switch_in_step(
            problem, switching, y, D, y_new, t, h_try, t_end, last, signs, probe)
        if which >= 0:
            next_sample = fill_samples(y, D, t, h_try, t_switch, y_new, np.inf, sample_times,
                                       samples, next_sample)
            polynomial_point(y, D, theta_switch, probe)
            mode, rapid, status = restart_at_switch(problem, t_switch, probe, y, K[0], signs,
                                                    which, theta_switch, theta_second, h_try,
                                                    mode, counters, last_switch, rapid,
                                                    violation)
            t = last_switch = t_switch
            if status != 0:
                return t, h_next, next_sample, status
            h = max(h_next, 1e-9)
            continue
        t_new = t_end if last else t + h_try
        if next_sample < n_samples and sample_times[next_sample] <= t_new:
            dense_coefficients(K, h_try, D)
            next_sample = fill_samples(y, D, t, h_try, t_new, y_new, t_end if last else np.inf,
                                       sample_times, samples, next_sample)
        t = t_new
        for i in range(n):
            y[i] = y_new[i]
            K[0, i] = K[6, i]
        h = h_next
    return t, h, next_sample, finish(problem, t, y, work[3], counters, violation)
