"""Compiled time history of one run: Dormand-Prince, located switches, valve actuation.

The time-domain counterpart of :func:`airsusp.engine.batch_integrator.advance`
(same building blocks: the Dormand-Prince step, its error norm and PI
controller, the switch location on the step's interpolant, the sampling),
with the on/off valve as an *actuator* between the law and the orifice,
exactly :class:`airsusp.actuation.ValveActuator`'s semantics:

* every located zero of a switching factor is a *command* (the mode the
  law asks for, 1 when the product of the tracked factors is > 0);
* with a delay the command waits in a queue (fixed size
  :data:`QUEUE_SIZE`, delivery time and mode) and reaches the valve at
  ``t + valve_delay``; the last command delivered is the valve's target;
* after an actuation the valve holds at least ``valve_min_dwell``; a target
  that differs when the dwell ends actuates then.

The integration is cut at every due delivery and dwell end (the next event
of the actuator), as at a located switch, so the valve opening is constant
within each step. Every actuation is recorded (the result's
``switch_times``). With no delay and no dwell the actuator is transparent:
every command actuates at once, as in the steady-state engine.

Every derivative is the model's own compiled right-hand side fed by
:func:`~airsusp.excitation.excitation_input`, as in the reference engine.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from airsusp.control import CHATTER_COUNT, FIXED, commanded_diameter, switching_factors
from airsusp.engine.batch_integrator import (
    COLLAPSED,
    EVALUATIONS,
    FAILED,
    PROBE_TIME,
    RETRY,
    attempt_step,
    begin,
    count_rapid_switch,
    dense_coefficients,
    derivative,
    factor_count,
    fill_samples,
    finish,
    flip_signs,
    initial_signs,
    input_values,
    mode_of,
    pi_step,
    polynomial_point,
    record_violation,
    switch_in_step,
)
from airsusp.engine.kinks import RATE_SIZE, kink_step, remember_rates
from airsusp.errors import STATUS_CHATTER, STATUS_NONFINITE
from airsusp.models import layout as L

__all__ = ["QUEUE_SIZE", "STATUS_QUEUE_FULL", "STATUS_SWITCHES_FULL", "run_history"]

#: Commands in flight a delayed valve can hold; a run that issues more
#: within one delay goes to the reference engine.
QUEUE_SIZE = 256
#: Status of a run whose command queue overflowed (handed to the reference engine).
STATUS_QUEUE_FULL = 101
#: Status of a run with more actuations than its switch-time buffer (rerun larger).
STATUS_SWITCHES_FULL = 102

# Actuator state of each valve channel (a float row): timing, modes, last
# actuation, queue ring, last command.
_DELAY = 0
_DWELL = 1
_ACTUATED = 2
_TARGET = 3
_LAST_CHANGE = 4
_HEAD = 5
_COUNT = 6
_COMMANDED = 7
ACTUATOR_SIZE = 8

_SAFETY = 0.9
_ALPHA = 0.2 - 0.75 * 0.04  # PI controller, as batch_integrator's
_BETA = 0.04
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0


@njit(cache=True, _nrt=False)
def _actuate_if_due(actuator, t):
    """Actuate to the target if it differs and the dwell is over; return whether it did."""
    if (actuator[_TARGET] != actuator[_ACTUATED]
            and t >= actuator[_LAST_CHANGE] + actuator[_DWELL]):
        actuator[_ACTUATED] = actuator[_TARGET]
        actuator[_LAST_CHANGE] = t
        return 1
    return 0


@njit(cache=True, _nrt=False)
def _command_channel(actuator, queue, t, mode):
    """The law commands ``mode`` at t: 1 if the valve changed now, 0 if not, -1 queue full."""
    actuator[_COMMANDED] = mode
    if actuator[_DELAY] > 0.0:
        count = int(actuator[_COUNT])
        if count >= queue.shape[0]:
            return -1
        slot = (int(actuator[_HEAD]) + count) % queue.shape[0]
        queue[slot, 0] = t + actuator[_DELAY]
        queue[slot, 1] = mode
        actuator[_COUNT] = count + 1
        return 0
    actuator[_TARGET] = mode
    return _actuate_if_due(actuator, t)


@njit(cache=True, _nrt=False)
def _command(actuators, queues, t, mode, which):
    """The law commands the mode bit mask ``mode`` at a zero of factor ``which``.

    The crossing factor's channel is commanded, and every other channel
    whose bit differs from its last command (a simultaneous zero). Returns
    1 if a valve changed now, 0 if not, -1 if a queue is full.
    """
    changed = 0
    for c in range(actuators.shape[0]):
        bit = (mode >> c) & 1
        if c == which // 2 or bit != actuators[c, _COMMANDED]:
            result = _command_channel(actuators[c], queues[c], t, bit)
            if result < 0:
                return -1
            changed = max(changed, result)
    return changed


@njit(cache=True, _nrt=False)
def _next_event(actuators, queues):
    """Earliest time a valve may change without a new command [s]."""
    when = np.inf
    for c in range(actuators.shape[0]):
        actuator = actuators[c]
        if actuator[_COUNT] > 0:
            when = min(when, queues[c, int(actuator[_HEAD]), 0])
        if actuator[_TARGET] != actuator[_ACTUATED]:
            when = min(when, actuator[_LAST_CHANGE] + actuator[_DWELL])
    return when


@njit(cache=True, _nrt=False)
def _fire_channel(actuator, queue, t):
    """Deliver the commands due by t; return whether the valve changed."""
    while actuator[_COUNT] > 0:
        head = int(actuator[_HEAD])
        if queue[head, 0] > t:
            break
        actuator[_TARGET] = queue[head, 1]
        actuator[_HEAD] = (head + 1) % queue.shape[0]
        actuator[_COUNT] -= 1
    return _actuate_if_due(actuator, t)


@njit(cache=True, _nrt=False)
def _fire(actuators, queues, t):
    """Deliver every channel's commands due by t; return whether a valve changed."""
    changed = 0
    for c in range(actuators.shape[0]):
        changed = max(changed, _fire_channel(actuators[c], queues[c], t))
    return changed


@njit(cache=True, _nrt=False)
def _actuated_mode(actuators):
    """The valves' mode bit mask: bit c is channel c's actuated mode."""
    mode = 0
    for c in range(actuators.shape[0]):
        if actuators[c, _ACTUATED] != 0.0:
            mode |= 1 << c
    return mode


@njit(cache=True, _nrt=False)
def _actuated(problem, t, y, f0, actuator, switch_times, switch_count, counters, violation):
    """Record an actuation at t and set f0 = f(t, y) in the new mode; return the status.

    ``switch_times`` row 0 takes the time, row 1 the new mode bit mask.
    """
    if switch_count[0] >= switch_times.shape[1]:
        record_violation(violation, t, y)
        return STATUS_SWITCHES_FULL
    mode = _actuated_mode(actuator)
    switch_times[0, switch_count[0]] = t
    switch_times[1, switch_count[0]] = mode
    switch_count[0] += 1
    status = derivative(problem, t, y, f0, mode)
    counters[EVALUATIONS] += 1
    if status != 0:
        record_violation(violation, t, y)
    return status


@njit(cache=True, _nrt=False)
def _integrate(problem, switching, t, t_end, y, K, work, h, signs, rtol, atol, h_max,
               sample_times, samples, counters, max_steps, violation, actuator, queue,
               switch_times, switch_count, D, kinks, rates):
    """Integrate from t to t_end through commands and actuations; return the status.

    With ``kinks`` each step is shortened to end at the next predicted kink
    of the flow (:mod:`airsusp.engine.kinks`; ``rates`` its scratch).
    """
    n = y.shape[0]
    y_new = work[0]
    stage = work[1]
    probe = work[2]
    mode = _actuated_mode(actuator) if switching else 0
    next_sample, status = begin(problem, True, t, y, K[0], mode, sample_times, samples, 0,
                                counters, violation)
    if status != 0:
        return status
    previous_error = 1e-4
    last_switch = -1e300
    rapid = 0
    n_samples = sample_times.shape[0]
    steps = 0
    rejected = False
    h_last = 0.0  # last accepted step since a start or a mode change [s]
    while t < t_end:
        if switching and _next_event(actuator, queue) <= t:
            if _fire(actuator, queue, t) == 1:
                mode = _actuated_mode(actuator)
                status = _actuated(problem, t, y, K[0], actuator, switch_times, switch_count,
                                   counters, violation)
                if status != 0:
                    return status
                h_last = 0.0
        t_stop = min(t_end, _next_event(actuator, queue)) if switching else t_end
        if kinks:
            h = kink_step(problem, t, y, K[0], mode, rates, h_last, h, probe)
        outcome, h, h_try, last, err, status = attempt_step(
            problem, t, h, h_max, t_stop, steps, max_steps, y, K, y_new, stage, mode, rtol, atol,
            counters, violation)
        steps += 1
        if outcome == FAILED:
            return status
        if outcome == COLLAPSED:
            return _collapse(problem, t, y, mode, violation)
        if outcome == RETRY:
            rejected = True
            continue
        h_next, previous_error = pi_step(err, previous_error, h_try, _ALPHA, _BETA, _SAFETY,
                                         _MIN_FACTOR, _MAX_FACTOR)
        if rejected:
            # No growth right after a rejection (Hairer et al. 1993, II.4):
            # near the stability limit of a stiff stretch, 22 % fewer
            # rejected steps and 3-4 % fewer evaluations on a 60 s road.
            h_next = min(h_next, h_try)
            rejected = False
        if last and h_next < h:
            h_next = h
        if switching:
            dense_coefficients(K, h_try, D)
        which, theta_switch, theta_second, t_switch = switch_in_step(
            problem, switching, y, D, y_new, t, h_try, t_stop, last, signs, probe)
        if which >= 0:
            next_sample = fill_samples(y, D, t, h_try, t_switch, y_new, np.inf, sample_times,
                                       samples, next_sample)
            polynomial_point(y, D, theta_switch, probe)
            for i in range(n):
                y[i] = probe[i]
            flip_signs(signs, which, theta_switch, problem[19], t_switch, h_try)
            rapid = count_rapid_switch(t_switch, last_switch, rapid)
            t = last_switch = t_switch
            if rapid >= CHATTER_COUNT:
                record_violation(violation, t, y)
                return STATUS_CHATTER
            changed = _command(actuator, queue, t, mode_of(signs), which)
            if changed < 0:
                record_violation(violation, t, y)
                return STATUS_QUEUE_FULL
            if changed == 1:
                mode = _actuated_mode(actuator)
                status = _actuated(problem, t, y, K[0], actuator, switch_times, switch_count,
                                   counters, violation)
            else:
                status = derivative(problem, t, y, K[0], mode)
                counters[EVALUATIONS] += 1
                if status != 0:
                    record_violation(violation, t, y)
            if status != 0:
                return status
            h = max(h_next, 1e-9)
            h_last = 0.0
            continue
        if kinks:
            remember_rates(rates)
            h_last = h_try
        t_new = t_stop if last else t + h_try
        if next_sample < n_samples and sample_times[next_sample] <= t_new:
            dense_coefficients(K, h_try, D)
            next_sample = fill_samples(y, D, t, h_try, t_new, y_new,
                                       t_stop if last else np.inf, sample_times, samples,
                                       next_sample)
        t = t_new
        for i in range(n):
            y[i] = y_new[i]
            K[0, i] = K[6, i]
        h = h_next
    if switching and _next_event(actuator, queue) <= t_end and _fire(actuator, queue, t) == 1:
        status = _actuated(problem, t, y, K[0], actuator, switch_times, switch_count, counters,
                           violation)
        if status != 0:
            return status
    for j in range(next_sample, n_samples):
        for i in range(n):
            samples[j, i] = y[i]
    return finish(problem, t, y, work[3], counters, violation)


@njit(cache=True, _nrt=True)
def _collapse(problem, t, y, mode, violation):
    """A step that shrank to the rounding level: name the reason.

    A collapsing air-spring volume drives the pressure rate to infinity, so
    the steps shrink without end while every stage stays, just, in range.
    The state is therefore extrapolated along its rate over 1 ns ... 10 ms:
    the first extrapolation that leaves the physical range names the
    reason (the volume, area or pressure), at the time and state reached;
    if none does, the run stops with a non-finite state.
    """
    n = y.shape[0]
    rate = np.empty(n)
    ahead = np.empty(n)
    scratch = np.empty(n)
    if derivative(problem, t, y, rate, mode) == 0:
        span = 1e-9
        while span <= 1e-2:
            for i in range(n):
                ahead[i] = y[i] + span * rate[i]
            status = derivative(problem, t + span, ahead, scratch, mode)
            if status != 0 and status != STATUS_NONFINITE:
                record_violation(violation, t, y)
                return status
            span *= 10.0
    record_violation(violation, t, y)
    return STATUS_NONFINITE


@njit(cache=True, _nrt=False)
def sample_outputs(problem, times, samples, initial_mode, switch_times, switching, lagged,
                   inputs, diameters, commanded):
    """Inputs and valve diameters at the samples, as the reference engine reports them.

    The mode at a sample is the initial one flipped at every actuation up to
    and including its time (channel 0's; the other channels' diameters are
    their lag states); the commanded diameter is the law's in that mode at
    the sampled state; the diameter in force is the lag state or the
    command. ``inputs`` takes (displacement, velocity) of every input track.
    """
    lag_index = problem[21]
    k = 0
    for j in range(times.shape[0]):
        t = times[j]
        while k < switch_times.shape[1] and switch_times[0, k] <= t:
            k += 1
        mode = 0
        if switching:
            mode = initial_mode if k == 0 else int(switch_times[1, k - 1])
        values = input_values(problem, t)
        for i in range(min(values.shape[0], inputs.shape[1])):
            inputs[j, i] = values[i]
        y = samples[j]
        for c in range(commanded.shape[1]):
            command = _sampled_command(problem, c, mode, y, values)
            commanded[j, c] = command
            diameters[j, c] = y[lag_index + c] if lagged else command


@njit(cache=True, _nrt=False)
def _sampled_command(problem, c, mode, y, inputs):
    """The law's command to channel c in ``mode``, factors from the state [m]."""
    p = problem[2]
    law = problem[1]
    o = c * L.PACKED_SIZE
    f1 = 1.0
    f2 = 1.0
    if law != FIXED:
        channels = problem[13]
        lower = channels[2 * c + 1]
        lower_velocity = y[lower] if lower >= 0 else inputs[2 * (-1 - lower) + 1]
        f1, f2 = switching_factors(law, y[channels[2 * c]], lower_velocity, 0.0,
                                   p[o + L.HYBRID_WEIGHT])
    return commanded_diameter(law, (mode >> c) & 1, f1, f2, p[o + L.VALVE_DIAMETER],
                              p[o + L.VALVE_D_MIN], p[o + L.VALVE_D_MAX])


@njit(cache=True)
def run_history(problem, switching, y, sample_times, rtol, atol, h_max, max_steps, delay,
                dwell, given_valve, samples, switch_times, switch_count, violation, counters,
                kinks=False):
    """Time history of one run from (0, y) to the last sample time.

    Parameters
    ----------
    problem : tuple
        From :func:`~airsusp.engine.batch_integrator.make_problem`.
    switching : bool
        Whether the valve law switches.
    y : ndarray
        Start state (a lagging valve's diameter last); overwritten with the end state.
    sample_times : ndarray
        Output times from 0, increasing [s].
    rtol : float
        Relative tolerance [-].
    atol : ndarray
        Absolute tolerance of each state [SI].
    h_max : float
        Largest step [s].
    max_steps : int
        Step budget [-].
    delay, dwell : float
        Valve delay and minimum dwell [s].
    given_valve : bool
        Whether ``y`` gives the lagging valve's diameter (else it starts at
        the first command, as in the reference engine).
    samples : ndarray, shape (len(sample_times), n)
        Output states.
    switch_times : ndarray
        Actuation times [s] (capacity).
    switch_count : ndarray of int64, shape (1,)
        Actuations recorded.
    violation : ndarray, shape (n + 1,)
        Time [s] and state of a failure.
    counters : ndarray of int64
        Steps, rejected steps, switches, evaluations.
    kinks : bool
        Whether steps end at the flow's predicted kinks
        (:mod:`airsusp.engine.kinks`).

    Returns
    -------
    (int, int)
        The valve's initial mode and the status (0, a physical-range status,
        :data:`STATUS_QUEUE_FULL` or :data:`STATUS_SWITCHES_FULL`).
    """
    n = y.shape[0]
    lag_index = problem[21]
    lagged = n > lag_index
    K = np.empty((7, n))
    work = np.empty((4, n))
    D = np.empty((4, n))  # the step's interpolant
    signs = np.ones(factor_count(problem))
    channels = signs.shape[0] // 2
    actuator = np.zeros((channels, ACTUATOR_SIZE))
    rates = np.zeros((RATE_SIZE, 2 * channels))
    queue = np.zeros((channels, QUEUE_SIZE, 2))
    for c in range(channels):
        actuator[c, _DELAY] = delay
        actuator[c, _DWELL] = dwell
        actuator[c, _LAST_CHANGE] = -np.inf
    switch_count[0] = 0
    t_end = sample_times[sample_times.shape[0] - 1]
    no_times = np.empty(0)
    no_samples = np.empty((0, n))
    mode = 0
    if switching:
        probe = y.copy()
        if lagged and not given_valve:
            _initial_commands(problem, y, 0, probe)
        probe_actuator = actuator.copy()
        probe_switches = np.empty((2, 0))
        probe_count = np.zeros(1, np.int64)
        status = _integrate(problem, False, 0.0, PROBE_TIME, probe, K, work, PROBE_TIME,
                            signs, rtol, atol, h_max, no_times, no_samples, counters, max_steps,
                            violation, probe_actuator, queue, probe_switches, probe_count, D,
                            False, rates)
        if status != 0:
            return 0, status
        initial_signs(problem, 0.0, y, probe, signs)
        mode = mode_of(signs)
    for c in range(channels):
        actuator[c, _ACTUATED] = (mode >> c) & 1
        actuator[c, _TARGET] = (mode >> c) & 1
        actuator[c, _COMMANDED] = (mode >> c) & 1
    if lagged and not given_valve:
        _initial_commands(problem, y, mode, y)
    h = min(h_max, 1e-3)
    status = _integrate(problem, switching, 0.0, t_end, y, K, work, h, signs, rtol, atol, h_max,
                        sample_times, samples, counters, max_steps, violation, actuator, queue,
                        switch_times, switch_count, D, kinks, rates)
    return mode, status


@njit(cache=True, _nrt=False)
def _initial_commands(problem, y, mode, out):
    """Each channel's lagging diameter at the law's command in ``mode`` at (0, y) [m]."""
    inputs = input_values(problem, 0.0)
    base = problem[21]
    for c in range(problem[15].shape[0]):
        out[base + c] = _sampled_command(problem, c, mode, y, inputs)
