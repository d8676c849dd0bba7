"""Public time-domain entry point :func:`simulate`."""

from __future__ import annotations

import numpy as np

from airsusp.control import get_controller
from airsusp.engine.cases import Case
from airsusp.engine.timedomain import check_time_options, simulate_many
from airsusp.errors import PhysicalRangeError
from airsusp.geometry import finite_number
from airsusp.models import get_model
from airsusp.params import Parameters
from airsusp.result import SimulationResult
from airsusp.sizes import check_samples

__all__ = ["simulate"]


def simulate(params: Parameters, excitation, duration: float, controller: str = "fixed",
             model: str = "quarter1", sample_rate: float = 1000.0, rtol: float | None = None,
             method: str = "DOP853", initial_state: np.ndarray | None = None,
             engine: str = "batch", tracks: tuple[tuple[float, float], ...] = ()
             ) -> SimulationResult:
    """Time history of the quarter-vehicle model under an excitation.

    Parameters
    ----------
    params : Parameters or HalfCarParameters
        Model parameters (the model's ``parameters_type``).
    excitation : Sine, Multisine or Sampled
        Base (quarter1) or road (quarter2) input; a multi-track model's
        track 0 (the half car's front wheel).
    duration : float
        Simulated time [s].
    controller : str
        Valve law name.
    model : str
        A registered model (``quarter1``, ``quarter2``, ``halfcar``).
    sample_rate : float
        Output samples per second [Hz]; at least twice the excitation's
        highest frequency.
    rtol : float, optional
        Relative tolerance of the integrator [-] (absolute tolerances are
        rtol times each state's scale); default 2e-8 on the batch engine,
        1e-9 on the reference engine.
    method : str
        scipy solve_ivp method (reference engine).
    initial_state : ndarray, optional
        Start state (default: static equilibrium, Eq. (21)). With a lagging valve
        (``valve_time_constant > 0``, a switching law) either the model's
        states (the valve starts at its first command) or those followed by
        the valve diameter [m], e.g. ``result.valve_diameter[-1]`` of a
        previous run.
    engine : str
        ``batch`` (compiled Dormand-Prince 5(4), default) or ``reference``
        (scipy ``solve_ivp``); both integrate the same right-hand sides
        (docs/performance.md, their agreement).
    tracks : tuple of (float, float)
        (delay [s], gain [-]) of input tracks 1, 2 ... of a multi-track model
        (a half car's rear wheel: ``((wheelbase / speed, 1.0),)`` on a road);
        missing tracks repeat the excitation.

    Returns
    -------
    SimulationResult
        Time, named states, inputs, valve diameter, switch times, parameters.

    Raises
    ------
    ParameterError
        An option out of range (named, with its allowed range).
    PhysicalRangeError
        The run left the physical range (the time and the state).
    """
    check_samples(finite_number("duration", duration), finite_number("sample_rate", sample_rate))
    # The case first: it names wrong objects (params, excitation) before the
    # options are read from them.
    case = Case(params, excitation, get_controller(controller), get_model(model),
                tracks=tracks)
    check_time_options(excitation, duration, sample_rate, rtol, method, engine)
    ((_, result),) = simulate_many([case], duration, sample_rate, engine=engine, rtol=rtol,
                                   method=method, initial_states=[initial_state])
    if isinstance(result, PhysicalRangeError):
        raise result
    return result
