"""The contract Floquet analysis and continuation work on: a periodically forced system.

A *periodic system* (:class:`PeriodicSystem`) is anything whose stroboscopic
map can be evaluated for many (state, parameter value) pairs in one call:
``x -> F^k(x; lambda)``, the state after ``k`` input periods from the state
``x`` at ``t = 0`` (docs/nonlinear-dynamics.md section 1). Both the airsusp
models (:class:`CaseSystem`, on the compiled time-domain engine with its
event-located valve switches) and a textbook oscillator (the Duffing
oscillator of the tests) implement it, so :mod:`airsusp.analysis.floquet`
and :mod:`airsusp.analysis.continuation` run the same code on both.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from airsusp.engine.cases import Case
from airsusp.errors import ParameterError, PhysicalRangeError
from airsusp.excitation import Sine, excitation_input
from airsusp.physics.gas import air_mass

__all__ = ["CONTINUATION_PARAMETERS", "CaseSystem", "MapEvaluation", "PeriodicSystem",
           "check_memoryless"]

#: Parameters of a sine case besides the fields of :class:`~airsusp.params.Parameters`.
CONTINUATION_PARAMETERS = ("frequency", "amplitude")


@dataclass(frozen=True)
class MapEvaluation:
    """The k-period map evaluated at N (state, parameter value) pairs.

    Attributes
    ----------
    end : ndarray, shape (N, n)
        State after ``periods`` input periods [SI]; NaN where a run failed.
    boundaries : ndarray, shape (N, periods + 1, n)
        State at every input-period boundary, the start and the end included [SI].
    response : ndarray of complex, shape (N,)
        Fundamental of the response over the ``periods`` relative to the
        input's (``|response|`` is the transfer function H) [-].
    switches : ndarray, shape (N,)
        Valve switches (or other events) per input period [-]; 0 for a smooth system.
    failed : ndarray of bool, shape (N,)
        Runs that left the physical range (their rows are NaN).
    message : str
        The first failure's message ("" if none).
    """

    end: np.ndarray
    boundaries: np.ndarray
    response: np.ndarray
    switches: np.ndarray
    failed: np.ndarray
    message: str = ""


@runtime_checkable
class PeriodicSystem(Protocol):
    """A periodically forced system, as Floquet analysis and continuation need it.

    Checklist for an implementation:

    1. ``state_names``: tuple of the n state names.
    2. ``parameter``: name of the parameter the system is continued in, and
       ``value``: its value for this system [unit of the parameter].
    3. ``period(value)``: the input period T at a parameter value [s].
    4. ``scales(value)``: positive typical magnitude of each state component
       (finite-difference steps and norms are relative to it) [SI].
    5. ``evaluate(states, values, periods)``: the map ``x -> F^k(x; lambda)`` for
       every row of ``states`` (N, n) with the parameter values ``values``
       (N,), as a :class:`MapEvaluation`. All rows at once: this is the cost
       that matters, and a compiled engine runs them in parallel.
    6. ``conserved(states, values)``: (N, m) residuals ``g(x; lambda) -
       g0(lambda)`` of the m quantities the map conserves (m = 0 allowed), zero
       on the level the orbits of interest live on.
    """

    state_names: tuple[str, ...]
    parameter: str
    value: float

    def period(self, value: float) -> float: ...

    def scales(self, value: float) -> np.ndarray: ...

    def evaluate(self, states: np.ndarray, values: np.ndarray, periods: int
                 ) -> MapEvaluation: ...

    def conserved(self, states: np.ndarray, values: np.ndarray) -> np.ndarray: ...


def check_memoryless(case: Case) -> None:
    """Refuse a valve law whose period map is not a function of the state alone.

    An on/off valve with a delay or a minimum dwell carries commands in
    flight or a dwell timer across a period boundary, and a hysteresis band
    makes the valve's mode depend on the past: the state at ``t = 0`` does
    not determine the next period, so the map has no Jacobian in the state.

    Parameters
    ----------
    case : Case
        The case [-].
    """
    law = case.controller
    if not law.switching:
        return
    p = case.params
    for name in ("valve_delay", "valve_min_dwell", "valve_hysteresis"):
        value = getattr(p, name)
        if value > 0.0 and (name == "valve_hysteresis" or not law.continuous):
            raise ParameterError(
                name, value, f"0 for Floquet multipliers and continuation: with {name} > 0 "
                f"the {law.name} valve has memory, its period map is not a function of "
                "the state alone")


class CaseSystem:
    """An airsusp sine case as a :class:`PeriodicSystem`, on the time-domain engines.

    The map is integrated by :func:`~airsusp.engine.timedomain.simulate_many`
    (valve switches event-located, so the map is piecewise smooth and its
    finite differences are those of the hybrid system itself) from given
    states at ``t = 0``; every row of one parameter value (all have one
    duration) goes to the engine in one call. The conserved quantities are
    those of the batch engine's shooting (docs/model.md section 2): the total
    air mass (spring + reservoir), each chamber's when the valve never
    opens, both pressures without an air spring, each relative to the static
    equilibrium's (Eq. (21)) at that parameter value.

    Parameters
    ----------
    case : Case
        A sine case (model, law, parameters) [-].
    parameter : str
        ``frequency`` [Hz], ``amplitude`` [m] or a field of
        :class:`~airsusp.params.Parameters` (e.g. ``valve_diameter`` [m]).
    engine : str
        ``batch`` (compiled, default) or ``reference`` (scipy).
    rtol : float
        Relative tolerance of the integrator [-] (default 1e-12: the
        finite-difference Jacobians need a map accurate to well below
        their step).
    samples_per_period : int
        Samples per input period for H [-].
    """

    def __init__(self, case: Case, parameter: str = "frequency", engine: str = "batch",
                 rtol: float = 1e-12, samples_per_period: int = 64) -> None:
        if not isinstance(case.excitation, Sine):
            raise ParameterError("excitation", type(case.excitation).__name__,
                                 "a Sine (the period map needs one input period)")
        check_memoryless(case)
        names = tuple(f.name for f in dataclasses.fields(case.params)
                      if isinstance(getattr(case.params, f.name), float))
        if parameter not in CONTINUATION_PARAMETERS + names:
            raise ParameterError("parameter", parameter,
                                 "frequency, amplitude or a numeric parameter: "
                                 + ", ".join(names))
        self.case = case
        self.parameter = parameter
        self.engine = engine
        self.rtol = float(rtol)
        self.samples_per_period = int(samples_per_period)
        self.value = float(self._current(case))
        from airsusp.engine.batch_time import state_names

        self.state_names = state_names(case)
        self._cases: dict[float, Case] = {}
        # Per parameter value: the state scales and the conserved quantities
        # at the static equilibrium (asked for at every Newton iteration).
        self._scales: dict[float, np.ndarray] = {}
        self._levels: dict[float, np.ndarray] = {}

    def with_rtol(self, rtol: float) -> CaseSystem:
        """The same system on another integrator tolerance (e.g. a cheaper one to settle).

        Parameters
        ----------
        rtol : float
            Relative tolerance [-].

        Returns
        -------
        CaseSystem
        """
        return CaseSystem(self.case, self.parameter, self.engine, rtol, self.samples_per_period)

    def _current(self, case: Case) -> float:
        if self.parameter == "frequency":
            return case.excitation.frequency
        if self.parameter == "amplitude":
            return case.excitation.amplitude
        return getattr(case.params, self.parameter)

    def case_at(self, value: float) -> Case:
        """The case with the parameter set to ``value`` (ParameterError if out of range).

        Parameters
        ----------
        value : float
            Parameter value [unit of the parameter].

        Returns
        -------
        Case
        """
        value = float(value)
        if value in self._cases:
            return self._cases[value]
        case = self.case
        sine = case.excitation
        if self.parameter == "frequency":
            if not (math.isfinite(value) and value > 0):
                raise ParameterError("frequency", value, "> 0 [Hz]")
            new = dataclasses.replace(case, excitation=Sine(value, sine.amplitude, sine.phase))
        elif self.parameter == "amplitude":
            if not (math.isfinite(value) and value > 0):
                raise ParameterError("amplitude", value, "> 0 [m]")
            new = dataclasses.replace(case, excitation=Sine(sine.frequency, value, sine.phase))
        else:
            new = dataclasses.replace(case, params=case.params.replace(**{self.parameter: value}))
        check_memoryless(new)
        if len(self._cases) > 256:
            self._cases.clear()
            self._scales.clear()
            self._levels.clear()
        self._cases[value] = new
        return new

    def period(self, value: float) -> float:
        """Input period at a parameter value [s].

        Parameters
        ----------
        value : float
            Parameter value [unit of the parameter].

        Returns
        -------
        float
        """
        return float(self.case_at(value).excitation.period)

    def scales(self, value: float) -> np.ndarray:
        """Typical magnitude of each state (the engines' tolerance scales) [SI].

        Parameters
        ----------
        value : float
            Parameter value [unit of the parameter].

        Returns
        -------
        ndarray
        """
        from airsusp.engine.reference import state_scales

        value = float(value)
        if value not in self._scales:
            self._scales[value] = np.asarray(state_scales(self.case_at(value)), dtype=float)
        return self._scales[value].copy()

    def equilibrium(self, value: float) -> np.ndarray:
        """Static equilibrium (Eq. (21)) at a parameter value, the valve at its first opening [SI].

        Parameters
        ----------
        value : float
            Parameter value [unit of the parameter].

        Returns
        -------
        ndarray
        """
        from airsusp.engine.batch_time import start_state

        return start_state(self.case_at(value), None)[0]

    def evaluate(self, states: np.ndarray, values: np.ndarray, periods: int) -> MapEvaluation:
        """The k-period map of every row; rows of one value in one engine call.

        Parameters
        ----------
        states : ndarray, shape (N, n)
            States at t = 0 [SI].
        values : ndarray, shape (N,)
            Parameter values [unit of the parameter].
        periods : int
            k, input periods [-].

        Returns
        -------
        MapEvaluation
        """
        from airsusp.engine.periodicity import fourier_coefficient
        from airsusp.engine.timedomain import simulate_many

        states = np.atleast_2d(np.asarray(states, dtype=float))
        values = np.broadcast_to(np.asarray(values, dtype=float), (states.shape[0],))
        count, n = states.shape
        m = self.samples_per_period
        end = np.full((count, n), np.nan)
        boundaries = np.full((count, periods + 1, n), np.nan)
        response = np.full(count, np.nan, dtype=complex)
        switches = np.full(count, np.nan)
        failed = np.zeros(count, dtype=bool)
        message = ""
        for value in np.unique(values):
            rows = np.flatnonzero(values == value)
            case = self.case_at(float(value))
            period = case.excitation.period
            frequency = case.excitation.frequency
            runs = simulate_many([case] * rows.size, periods * period, m / period,
                                 engine=self.engine, rtol=self.rtol,
                                 initial_states=[states[i] for i in rows],
                                 block_size=rows.size,
                                 # the maps' accuracy (Liouville to 1e-8, the
                                 # monodromy checks) was validated on these steps
                                 step_to_kinks=False)
            # (the engine runs a block on no more threads than it has runs)
            results = list(zip(runs, rows, strict=True))
            for (_, result), i in results:
                if isinstance(result, PhysicalRangeError):
                    failed[i] = True
                    message = message or str(result)
                    continue
                history = np.column_stack([result.states[name]
                                           for name in case.model.state_names])
                if n > history.shape[1]:  # a lagging valve's diameter
                    history = np.column_stack([history, result.valve_diameter])
                boundaries[i] = history[::m][:periods + 1]
                end[i] = history[-1]
                times = result.time[:-1]
                body = history[:-1, case.model.response_index]
                c_out = fourier_coefficient(np.ascontiguousarray(body), times, frequency)
                c_in = fourier_coefficient(np.ascontiguousarray(result.input_displacement[:-1]),
                                           times, frequency)
                response[i] = c_out / c_in
                switches[i] = result.switch_times.size / periods
        return MapEvaluation(end, boundaries, response, switches, failed, message)

    def conserved(self, states: np.ndarray, values: np.ndarray) -> np.ndarray:
        """Conserved quantities minus the static equilibrium's, per row [kg or Pa].

        Parameters
        ----------
        states : ndarray, shape (N, n)
            States at t = 0 [SI].
        values : ndarray, shape (N,)
            Parameter values [unit of the parameter].

        Returns
        -------
        ndarray, shape (N, m)
        """
        states = np.atleast_2d(np.asarray(states, dtype=float))
        values = np.broadcast_to(np.asarray(values, dtype=float), (states.shape[0],))
        out = []
        for x, value in zip(states, values, strict=True):
            value = float(value)
            case = self.case_at(value)
            if value not in self._levels:
                self._levels[value] = _invariants(case, self.equilibrium(value))
            out.append(_invariants(case, x) - self._levels[value])
        return np.array(out)


def _invariants(case: Case, x: np.ndarray) -> np.ndarray:
    """The quantities the period map of a case conserves, at (t = 0, x).

    The batch engine's rule (docs/model.md section 2): without an air spring
    both pressures; with a valve that never opens each chamber's air mass;
    else the total air mass of the circuit (spring + reservoir).
    """
    p = case.params
    spec = case.model
    index = spec.pressure_index
    if p.air_spring == "none":
        return np.array([x[index], x[index + 1]])
    if tuple(spec.invariants) != ("air_mass",):
        raise ParameterError("model", spec.name,
                             "a model whose declared invariant is the air mass "
                             f"(this one declares {', '.join(spec.invariants)})")
    displacement, _ = excitation_input(int(case.excitation.kind), 0.0,
                                       *(np.asarray(a, dtype=float)
                                         for a in case.excitation.arrays()))
    height = p.design_height + spec.spring_deflection(np.ascontiguousarray(x), displacement)
    volume = p.geometry.evaluate(height)[0]
    spring = air_mass(x[index], volume, p.pressure, p.polytropic_index, p.gas_constant,
                      p.temperature)
    reservoir = air_mass(x[index + 1], p.reservoir_volume, p.pressure, p.polytropic_index,
                         p.gas_constant, p.temperature)
    closed = (p.valve_d_max if case.controller.switching else p.valve_diameter) == 0.0
    if closed:
        return np.array([spring, reservoir])
    return np.array([spring + reservoir])
