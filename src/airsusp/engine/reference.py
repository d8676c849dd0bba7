"""Reference solver on :func:`scipy.integrate.solve_ivp`.

Trustworthy rather than fast: a high-order error-controlled method at tight
tolerances. A switching valve law is a hybrid system: between switches the
valve opening is constant; each switch instant is located as a root of the
switching function by event location, and the integration restarts there
with the new opening (never a switch smeared over a step).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from airsusp.actuation import ValveActuator
from airsusp.control import (
    CHATTER_COUNT,
    CHATTER_GAP,
    commanded_diameter,
    hysteresis_bands,
    switching_factors,
    tracked_factors,
)
from airsusp.engine.cases import Case, SteadyOptions, SteadyState
from airsusp.engine.periodicity import detect_period_multiple, fourier_coefficient
from airsusp.errors import STATUS_CHATTER, STATUS_NONFINITE, ParameterError, PhysicalRangeError
from airsusp.excitation import HARMONIC, excitation_input
from airsusp.geometry import finite_number
from airsusp.result import SimulationResult
from airsusp.sizes import check_samples

__all__ = [
    "input_scales",
    "max_step_for",
    "simulate_reference",
    "scales_from_terms",
    "state_scale_terms",
    "state_scales",
    "steady_state_reference",
]


def input_scales(excitation) -> tuple[float, float]:
    """Typical input displacement [m] and velocity [m/s] of an excitation.

    Harmonic: the sum of the line amplitudes and of amplitude x 2 pi f.
    Sampled: the largest |displacement| and |velocity| of the table.
    """
    first, second, third = (np.asarray(a, dtype=float) for a in excitation.arrays())
    if int(excitation.kind) == HARMONIC:
        return float(np.sum(np.abs(first))), float(np.sum(np.abs(first) * 2 * np.pi * second))
    return float(np.max(np.abs(second))), float(np.max(np.abs(third)))


def state_scales(case: Case) -> np.ndarray:
    """Typical magnitude of each state component [SI], for tolerances.

    Displacements scale with the input displacement, velocities with the
    input velocity, pressures with the pressure change that displacement
    causes in the closed spring, ``n P_e (dV/dh) / V_e`` times it; each is
    floored so that a vanishing input still gives positive tolerances. Both
    engines use these scales (absolute tolerances are rtol times them).
    """
    return scales_from_terms(state_scale_terms(case), *input_scales(case.excitation))


def state_scale_terms(case: Case) -> tuple:
    """What :func:`state_scales` takes from a case besides its input.

    The same for every frequency of a sweep: the batch engine computes it
    once per parameter set.

    Parameters
    ----------
    case : Case
        The run whose state scales are wanted (its input is not read).

    Returns
    -------
    tuple
        Per channel ``(n P_e |dV/dh| / V_e [Pa/m], floor [Pa])``; per model
        state its kind (0 displacement, 1 velocity, 2 pressure); the scales
        of the lagging valves' diameters [m].
    """
    pressures = tuple((params.polytropic_index * params.pressure * abs(
        params.equilibrium_volume_slope) / params.equilibrium_volume, 1e-9 * params.pressure)
        for params in case.channel_parameters)
    kinds = tuple(2 if name.endswith("pressure") else 1 if name.endswith("velocity") else 0
                  for name in case.model.state_names)
    return pressures, kinds, (case.valve_diameter_scale,) * case.lag_states


def scales_from_terms(terms: tuple, displacement: float, velocity: float) -> np.ndarray:
    """:func:`state_scales` from :func:`state_scale_terms` and :func:`input_scales`.

    Parameters
    ----------
    terms : tuple
        From :func:`state_scale_terms`.
    displacement : float
        Typical input displacement [m].
    velocity : float
        Typical input velocity [m/s].

    Returns
    -------
    ndarray
        Typical magnitude of each state component [SI].
    """
    pressures, kinds, extra = terms
    displacement = max(displacement, 1e-9)
    velocity = max(velocity, 1e-9)
    pressure = max(max(factor * displacement, floor) for factor, floor in pressures)
    by_kind = (displacement, velocity, pressure)
    scales = [by_kind[kind] for kind in kinds]
    # The lagging valves' diameters (extra states).
    scales.extend(extra)
    return np.array(scales)


def max_step_for(excitation) -> float:
    """Largest step the reference solver may take [s].

    A quarter of the shortest period of a harmonic input, or 16 median
    sample spacings of a sampled one: otherwise the first step from rest can jump
    over a bump that the solver never sees.
    """
    first, second, _ = (np.asarray(a, dtype=float) for a in excitation.arrays())
    if int(excitation.kind) == HARMONIC:
        return 0.25 / float(np.max(second))
    return 16.0 * float(np.median(np.diff(first)))


@dataclass
class _Integrator:
    """Piecewise integration of one case with event-located valve switches.

    The integrated state is the model's, plus the actual valve diameter [m]
    when the valve lags (``valve_time_constant > 0``):
    ``tau d' = d_cmd - d`` (docs/valve-laws.md). The mode the valve is in
    comes from a :class:`~airsusp.actuation.ValveActuator` fed with the
    commands of the law (one per located zero of a switching factor).
    """

    case: Case
    rtol: float
    method: str

    def __post_init__(self) -> None:
        case = self.case
        self.packed, *geometry = case.model.pack(case.params)
        self.geometry = tuple(geometry)
        self.kind = int(case.excitation.kind)
        self.input_arrays = tuple(np.ascontiguousarray(a, dtype=np.float64)
                                  for a in case.excitation.arrays())
        self.tracks = case.track_table()
        self.law = case.controller.code
        scales = state_scales(case)
        self.atol = self.rtol * scales
        self.velocity_index = case.model.body_velocity_index
        self.velocity_scale = float(scales[self.velocity_index])
        self.max_step = max_step_for(case.excitation)
        self.model_size = len(case.model.state_names)
        self.channels = case.model.channels
        self.channel_params = case.channel_parameters
        self.lags = case.lag_states
        self.lag = self.lags > 0
        self.time_constants = [p.valve_time_constant if self.lag else 0.0
                               for p in self.channel_params]
        self.bands = [hysteresis_bands(self.law, p.valve_hysteresis)
                      for p in self.channel_params]
        self.actuators = [ValveActuator(*case.valve_timing) for _ in self.channels]
        self.last_commands = [0] * len(self.channels)
        self.switch_times: list[float] = []
        self.switch_modes: list[int] = []
        self.violation: tuple[int, float, np.ndarray] | None = None
        self.signs = [1.0] * (2 * len(self.channels))
        self.rapid = 0
        self.last_event = -np.inf

    @property
    def state_names(self) -> tuple[str, ...]:
        return self.case.state_names()

    @property
    def actuator(self) -> ValveActuator:
        """Channel 0's valve actuator (the only one of a one-channel model)."""
        return self.actuators[0]

    def inputs(self, t: float) -> np.ndarray:
        """(displacement [m], velocity [m/s]) of every input track at t, interleaved."""
        values = np.empty(self.tracks.size)
        values[0], values[1] = excitation_input(self.kind, t, *self.input_arrays)
        for k in range(1, self.tracks.size // 2):
            displacement, velocity = excitation_input(self.kind, t - self.tracks[2 * k],
                                                      *self.input_arrays)
            values[2 * k] = self.tracks[2 * k + 1] * displacement
            values[2 * k + 1] = self.tracks[2 * k + 1] * velocity
        return values

    def evaluate(self, y: np.ndarray, derivative: np.ndarray, diameters, inputs) -> int:
        """The model's right-hand side into ``derivative``; returns its status."""
        return self.case.model.rhs(y, derivative, self.packed, *self.geometry,
                                   np.asarray(diameters, dtype=float), inputs)

    def _lower_velocity(self, c: int, y: np.ndarray, inputs: np.ndarray) -> float:
        lower = self.channels[c][1]
        return float(y[lower]) if lower >= 0 else float(inputs[2 * (-1 - lower) + 1])

    def raw_factors(self, t: float, y: np.ndarray) -> list[float]:
        """The two factors of each channel's switching function at (t, y), no hysteresis."""
        inputs = self.inputs(t)
        derivative = None
        if self.case.controller.uses_acceleration:
            # z'' does not depend on the valve opening (the force is a function
            # of the state), so any diameter gives it.
            derivative = np.empty_like(y)
            self.evaluate(y, derivative, np.zeros(len(self.channels)), inputs)
        values = []
        for c, (body, _, _) in enumerate(self.channels):
            acceleration = derivative[body] if derivative is not None else 0.0
            values.extend(switching_factors(self.law, y[body],
                                            self._lower_velocity(c, y, inputs), acceleration,
                                            self.channel_params[c].hybrid_weight))
        return values

    def factor_values(self, t: float, y: np.ndarray) -> list[float]:
        """The tracked factors (shifted by the hysteresis band) at (t, y)."""
        raw = self.raw_factors(t, y)
        values = []
        for c in range(len(self.channels)):
            values.extend(tracked_factors(raw[2 * c], raw[2 * c + 1], self.signs[2 * c],
                                          self.signs[2 * c + 1], *self.bands[c]))
        return values

    def commanded(self, t: float, y: np.ndarray, mode: int) -> list[float]:
        """Diameter the law commands each channel in ``mode`` (a bit mask) at (t, y) [m]."""
        raw = (self.raw_factors(t, y) if self.case.controller.continuous
               else [1.0] * len(self.signs))
        return [commanded_diameter(self.law, (mode >> c) & 1, raw[2 * c], raw[2 * c + 1],
                                   p.valve_diameter, p.valve_d_min, p.valve_d_max)
                for c, p in enumerate(self.channel_params)]

    def diameters(self, t: float, y: np.ndarray, mode: int) -> list[float]:
        """Diameter of each valve at (t, y) [m]: the lag state, or the command."""
        commands = self.commanded(t, y, mode)
        return [float(y[self.model_size + c]) if self.time_constants[c] > 0.0 else command
                for c, command in enumerate(commands)]

    def initial_state(self) -> np.ndarray:
        """Static equilibrium (Eq. (21)), with lagging valves at their first command."""
        y = self.case.model.initial_state(self.case.params)
        return np.append(y, np.zeros(self.lags))

    def start(self, t: float, y: np.ndarray, keep_valve: bool = False) -> int:
        """Set the factor signs and the valve at the start of a run; return its mode.

        A factor that is exactly zero at the start (a body at rest) takes the
        sign it has an instant later, found by a short probe integration.
        A lagging valve starts at the diameter first commanded (written to
        y), unless ``keep_valve`` (a start state that gives it).
        """
        switching = self.case.controller.switching
        self.signs = [1.0] * (2 * len(self.channels))
        if switching:
            values = self.raw_factors(t, y)
            if min(abs(v) for v in values) <= 1e-12:
                if self.lag and not keep_valve:
                    y[self.model_size:] = self.commanded(t, y, 0)
                from scipy.integrate import solve_ivp

                probe = solve_ivp(self._rhs_function(0), (t, t + 1e-6), y,
                                  method=self.method, rtol=self.rtol, atol=self.atol)
                probed = self.raw_factors(t + 1e-6, probe.y[:, -1])
                values = tuple(v if abs(v) > 1e-12 else p for v, p in zip(values, probed,
                                                                         strict=True))
            self.signs = [1.0 if v >= 0 else -1.0 for v in values]
        mode = self.command_mode() if switching else 0
        for c, actuator in enumerate(self.actuators):
            actuator.reset((mode >> c) & 1)
        self.last_commands = [(mode >> c) & 1 for c in range(len(self.channels))]
        if self.lag and not keep_valve:
            y[self.model_size:] = self.commanded(t, y, mode)
        return mode

    def command_mode(self) -> int:
        """Mode the law commands, a bit mask: bit c when channel c's function is > 0."""
        mode = 0
        for c in range(len(self.channels)):
            if self.signs[2 * c] * self.signs[2 * c + 1] > 0:
                mode |= 1 << c
        return mode

    def mode(self) -> int:
        """Mode the valves are in (the commands, after delay and dwell), a bit mask."""
        return sum(actuator.actuated << c for c, actuator in enumerate(self.actuators))

    def next_event(self) -> float:
        """Earliest time a valve may change without a new command [s]."""
        return min(actuator.next_event() for actuator in self.actuators)

    def fire(self, t: float) -> bool:
        """Deliver every valve's commands due by t; whether a valve changed."""
        return any([actuator.fire(t) for actuator in self.actuators])

    def command(self, t: float, mode: int, crossed: int) -> bool:
        """The law commands ``mode`` at a zero of factor ``crossed``; whether a valve changed.

        The crossing factor's channel is commanded, and every other channel
        whose bit differs from its last command (a simultaneous zero).
        """
        changed = False
        for c, actuator in enumerate(self.actuators):
            bit = (mode >> c) & 1
            if c == crossed // 2 or bit != self.last_commands[c]:
                self.last_commands[c] = bit
                changed = actuator.command(t, bit) or changed
        return changed

    def _rhs_function(self, mode: int):
        packed, geometry = self.packed, self.geometry
        lag, taus, size = self.lag, self.time_constants, self.model_size
        rhs = self.case.model.rhs
        continuous = self.case.controller.continuous
        fixed_command = None if continuous else np.array(
            self.commanded(0.0, np.zeros(size + self.lags), mode))

        def fun(time, state):
            inputs = self.inputs(time)
            derivative = np.empty_like(state)
            command = fixed_command if fixed_command is not None else np.array(
                self.commanded(time, state, mode))
            valves = command
            if lag:
                valves = np.array([state[size + c] if tau > 0.0 else command[c]
                                   for c, tau in enumerate(taus)])
            status = rhs(state, derivative, packed, *geometry, valves, inputs)
            if lag:
                for c, tau in enumerate(taus):
                    derivative[size + c] = ((command[c] - state[size + c]) / tau if tau > 0.0
                                            else 0.0)
            if status:
                # A trial stage outside the physical range: NaN makes the
                # solver reject the step and retry a smaller one; if the
                # accepted solution itself leaves the range, the solver
                # fails and the violation recorded here is reported.
                if self.violation is None or np.all(np.isfinite(state)):
                    self.violation = (status, time, state.copy())
                derivative[:] = np.nan
            else:
                self.last_evaluated = (time, state)  # the latest state inside the range
            return derivative

        return fun

    def _events(self, t_start: float) -> list:
        """Terminal events at the zeros of each (tracked) switching factor.

        At the segment's start the factor that has just crossed is reported
        with its new sign, so the restart does not find the same root again;
        a factor that is exactly zero keeps its sign (a body at rest, or a
        lower end that does not move, is no crossing: scipy would count
        0 -> 0 as one at every step).
        """
        events = []
        for index in range(len(self.signs)):
            def event(time, state, index=index):
                if time == t_start:
                    return self.signs[index] * 1e-300
                value = self.factor_values(time, state)[index]
                return value if value != 0.0 else self.signs[index] * 1e-300
            event.terminal = True
            event.direction = 0.0
            events.append(event)
        return events

    def _actuated(self, t: float, changed: bool) -> None:
        if changed:
            self.switch_times.append(t)
            self.switch_modes.append(self.mode())

    def run(self, t0: float, t1: float, y0: np.ndarray, mode: int, sample_times: np.ndarray
            ) -> tuple[np.ndarray, int, np.ndarray]:
        """Integrate from t0 to t1 (the last sample time); return end state, mode, samples.

        ``mode`` is accepted for symmetry; the factor signs set by :meth:`start`
        (and flipped at every located zero) and the actuator define it.
        Segments end at each located zero and at each due actuation (a
        delayed command, or the end of a dwell).
        """
        # scipy.integrate costs ~0.2 s to import: only runs on this engine pay it.
        from scipy.integrate import solve_ivp

        samples = np.empty((sample_times.size, y0.size))
        filled = 0
        t, y = t0, np.array(y0, dtype=float)
        switching = self.case.controller.switching
        names = self.state_names
        while True:
            if switching and self.next_event() <= t:
                # Due now (e.g. exactly at the previous call's end time).
                self._actuated(t, self.fire(t))
            mode = self.mode() if switching else 0
            t_stop = min(t1, self.next_event()) if switching else t1
            if t_stop <= t:
                break
            events = self._events(t) if switching else None
            self.violation = None
            self.last_evaluated = None
            count = int(np.searchsorted(sample_times, t_stop, side="right")) - filled
            segment_times = sample_times[filled:filled + count]
            # The state at t_stop is needed exactly: it is the next start.
            t_eval = (segment_times if count and segment_times[-1] == t_stop
                      else np.append(segment_times, t_stop))
            solution = solve_ivp(self._rhs_function(mode), (t, t_stop), y,
                                 method=self.method, rtol=self.rtol, atol=self.atol,
                                 t_eval=t_eval, events=events, max_step=self.max_step)
            if not solution.success:
                if self.violation is not None:
                    status, when, state = self.violation
                    raise PhysicalRangeError.from_status(
                        status, when, dict(zip(names, state, strict=True)))
                # The state where the solver gave up (its last evaluation
                # inside the range), not the segment's start.
                when, state = getattr(self, "last_evaluated", None) or (t, y)
                raise PhysicalRangeError(f"integrator failed: {solution.message}",
                                         float(when), dict(zip(names, state, strict=True)))
            got = np.asarray(solution.t).size
            rows = np.asarray(solution.y).reshape(y.size, got).T
            kept = min(got, count)
            samples[filled:filled + kept] = rows[:kept]
            filled += kept
            fired = [i for i in range(len(self.signs)) if events and solution.t_events[i].size]
            if solution.status == 1 and fired:
                index = min(fired, key=lambda i: solution.t_events[i][0])
                t = float(solution.t_events[index][0])
                y = solution.y_events[index][0].copy()
                vanishing = [other for other in range(len(self.signs)) if other != index
                             and self._other_vanishes_too(t, y, other, mode)]
                self.signs[index] = -self.signs[index]
                for other in vanishing:
                    self.signs[other] = -self.signs[other]
                self._check_finite(t, y)
                self._check_chatter(t, y)
                self._actuated(t, self.command(t, self.command_mode(), index))
                if t < t1 and filled < sample_times.size:
                    continue
                break
            t, y = t_stop, rows[-1].copy()
            if t_stop < t1 or (switching and self.next_event() <= t1):
                self._actuated(t, self.fire(t))
            if t_stop < t1:
                continue
            break
        # Samples at (or after) a final switch instant take the switch state.
        samples[filled:] = y
        y = samples[-1].copy()
        self._check_finite(t1, y)
        return y, (self.mode() if switching else 0), samples

    def _other_vanishes_too(self, t: float, y: np.ndarray, other: int, mode: int) -> bool:
        """Whether factor ``other`` is zero at this located event as well.

        Both factors vanishing at one instant (e.g. f1 = f2 / 2) are one
        event: scipy reports only the first of two roots an ulp apart. The
        other factor then sits within its rate times the event time's
        resolution (about 4 ulp of t) of zero. A factor that stays at zero
        (rate 0, e.g. a base at rest) is no crossing (the module's rule).
        """
        value = self.factor_values(t, y)[other]
        step = 1e-7
        ahead = y + step * self._rhs_function(mode)(t, y)
        rate = abs(self.factor_values(t + step, ahead)[other] - value) / step
        if rate == 0.0:
            return False
        resolution = 32.0 * np.finfo(float).eps * (1.0 + abs(t))
        return abs(value) <= max(1e-12 * self.velocity_scale, resolution * rate)

    def _check_chatter(self, t: float, y: np.ndarray) -> None:
        """Raise ChatteringError after CHATTER_COUNT switches each within CHATTER_GAP."""
        self.rapid = self.rapid + 1 if t - self.last_event <= CHATTER_GAP else 0
        self.last_event = t
        if self.rapid >= CHATTER_COUNT:
            raise PhysicalRangeError.from_status(
                STATUS_CHATTER, t, dict(zip(self.state_names, y, strict=True)))

    def _check_finite(self, t: float, y: np.ndarray) -> None:
        """Raise PhysicalRangeError if an accepted state is non-finite or unphysical."""
        names = self.state_names
        if not np.all(np.isfinite(y)):
            raise PhysicalRangeError.from_status(STATUS_NONFINITE, t,
                                                 dict(zip(names, y, strict=True)))
        status = self.evaluate(y, np.empty_like(y), self.diameters(t, y, 0), self.inputs(t))
        if status:
            raise PhysicalRangeError.from_status(status, t, dict(zip(names, y, strict=True)))

    def result(self, times: np.ndarray, states: np.ndarray, initial_mode: int
               ) -> SimulationResult:
        """The samples as a :class:`~airsusp.result.SimulationResult`.

        The valve diameter at each sample is the lag state, or the command of
        the mode the valve is in (it changes at every recorded actuation).
        """
        from airsusp.engine.batch_time import channel_extras

        case = self.case
        inputs = np.array([self.inputs(t) for t in times]).reshape(times.size, -1)
        switches = np.asarray(self.switch_times, dtype=float)
        recorded = np.asarray([initial_mode, *self.switch_modes], dtype=np.int64)
        modes = recorded[np.searchsorted(switches, times, side="right")]
        if not case.controller.switching:
            modes[:] = 0
        commanded = np.array([self.commanded(t, y, int(m))
                              for t, y, m in zip(times, states, modes, strict=True)]
                             ).reshape(times.size, -1)
        extras = {}
        if self.lag:
            diameters = states[:, self.model_size:self.model_size + self.lags].copy()
            extras["commanded_valve_diameter"] = commanded[:, 0].copy()
        else:
            diameters = commanded
        extras.update(channel_extras(case, inputs, diameters, commanded, self.lag))
        named = {name: states[:, i].copy() for i, name in enumerate(case.model.state_names)}
        return SimulationResult(np.asarray(times, dtype=float), named, inputs[:, 0].copy(),
                                inputs[:, 1].copy(), diameters[:, 0].copy(), switches,
                                case.model.parameters_mapping(case.params), case.model.name,
                                case.controller.name, extras=extras)


def _run_to(integrator: _Integrator, t0: float, t1: float, y0: np.ndarray, mode: int,
            sample_times: np.ndarray) -> tuple[np.ndarray, int, np.ndarray]:
    """Like ``integrator.run`` but with t1 always among the samples (exact end state)."""
    times = np.append(sample_times, t1)
    y, mode, samples = integrator.run(t0, t1, y0, mode, times)
    return y, mode, samples[:-1]


def simulate_reference(case: Case, duration: float, sample_rate: float = 1000.0,
                       rtol: float = 1e-9, method: str = "DOP853",
                       initial_state: np.ndarray | None = None) -> SimulationResult:
    """Time history of one case with the reference solver.

    Parameters
    ----------
    case : Case
        Parameters, excitation, valve law and model.
    duration : float
        Simulated time [s], > 0.
    sample_rate : float
        Output samples per second [Hz], > 0.
    rtol : float
        Relative tolerance [-]; absolute tolerances are rtol times each
        state's typical scale (0.01 m, 0.1 m/s, P_sp,e).
    method : str
        solve_ivp method.
    initial_state : ndarray, optional
        Start state; default static equilibrium (Eq. (21)). With a lagging valve
        (``valve_time_constant > 0``, a switching law) either the model's
        states (the valve starts at its first command) or those followed by
        the valve diameter [m], e.g. ``result.valve_diameter[-1]`` of a
        previous run.

    Returns
    -------
    SimulationResult
    """
    duration = finite_number("duration", duration)
    sample_rate = finite_number("sample_rate", sample_rate)
    if duration <= 0:
        raise ParameterError("duration", duration, "> 0 [s]")
    if sample_rate <= 0:
        raise ParameterError("sample_rate", sample_rate, "> 0 [Hz]")
    integrator = _Integrator(case, rtol, method)
    y0 = (integrator.initial_state() if initial_state is None
          else np.asarray(initial_state, dtype=float).copy())
    # A model-size start state takes the lagging valve at its first command.
    given_valve = initial_state is not None and y0.size == len(integrator.state_names)
    if integrator.lag and y0.shape == (integrator.model_size,):
        y0 = np.append(y0, np.zeros(integrator.lags))
    if y0.shape != (len(integrator.state_names),):
        raise ParameterError("initial_state", f"shape {y0.shape}",
                             f"{len(integrator.state_names)} values: "
                             + ", ".join(integrator.state_names))
    check_samples(duration, sample_rate)
    count = int(np.floor(duration * sample_rate + 1e-9)) + 1
    times = np.arange(count) / sample_rate
    mode = integrator.start(0.0, y0, keep_valve=given_valve)
    y_end, _, samples = _run_to(integrator, 0.0, float(times[-1]), y0, mode, times[:-1])
    states = np.vstack([samples, y_end])
    return integrator.result(times, states, mode)


def steady_state_reference(case: Case, options: SteadyOptions | None = None) -> SteadyState:
    """Periodic steady state of one case, resolved at the excitation's lines.

    Integrates whole input periods, samples the state at every boundary and
    stops when :func:`~airsusp.engine.periodicity.detect_period_multiple`
    finds a converged period ``k T``; the DFT then runs over those k periods.
    A response that never repeats within ``options.max_time`` is reported
    with ``period_multiple = None`` and its DFT over the last input period.
    """
    options = options or SteadyOptions()
    excitation = case.excitation
    period = float(excitation.period)
    per_period = options.samples_for(excitation)
    integrator = _Integrator(case, options.rtol, options.method)
    y = integrator.initial_state()
    mode = integrator.start(0.0, y)
    min_window = max(1, int(np.ceil(options.settle_window / period)))
    max_periods = int(min(options.max_periods,
                          max(np.ceil(options.max_time / period),
                              4 * max(options.max_multiple, min_window) + 1)))
    boundaries = np.empty((max_periods + 1, y.size))
    boundaries[0] = y
    window: deque[np.ndarray] = deque(maxlen=options.max_multiple)
    modes = [mode]
    offsets = np.arange(per_period) * (period / per_period)
    multiple = 0
    done = 0
    for j in range(1, max_periods + 1):
        t0 = (j - 1) * period
        switches_before = len(integrator.switch_times)
        y, mode, samples = _run_to(integrator, t0, j * period, y, mode, t0 + offsets)
        window.append((samples, len(integrator.switch_times) - switches_before))
        boundaries[j] = y
        modes.append(mode)
        done = j
        if j >= options.min_periods:
            scale = _oscillation_scale(case, np.vstack([s for s, _ in window]))
            multiple = detect_period_multiple(boundaries, j + 1, scale, options.tolerance,
                                              options.max_multiple, min_window)
            if multiple and all(modes[-1 - i] == modes[-1 - i - multiple]
                                for i in range(multiple)):
                break
            multiple = 0
    used = multiple if multiple else 1
    chunks = list(window)[-used:]
    states = np.vstack([s for s, _ in chunks])
    t_start = (done - used) * period
    times = t_start + np.arange(states.shape[0]) * (period / per_period)
    inputs = np.array([excitation_input(integrator.kind, t, *integrator.input_arrays)[0]
                       for t in times])
    lines = np.asarray(excitation.lines, dtype=float)
    number = case.output_number
    hook = case.model.response
    values = np.array([hook(number, state, integrator.inputs(t), integrator.packed)
                       for t, state in zip(times, states, strict=True)])
    response = np.array([fourier_coefficient(values, times, f) for f in lines])
    if case.model.responses[number].rate:
        # The hook gives the response's time integral: d/dt is i 2 pi f.
        response = response * (2j * np.pi * lines)
    forcing = np.array([fourier_coefficient(inputs, times, f) for f in lines])
    switches = sum(n for _, n in chunks) / used
    return SteadyState(lines, response, forcing, multiple if multiple else None,
                       done * period, y, switches)


def _oscillation_scale(case: Case, samples: np.ndarray) -> np.ndarray:
    """Half the peak-to-peak range of each state over the window, floored."""
    half_range = 0.5 * (samples.max(axis=0) - samples.min(axis=0))
    floor = 1e-6 * state_scales(case)
    return np.maximum(half_range, floor)
