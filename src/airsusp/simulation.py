"""Public time-domain entry point :func:`simulate`."""

from __future__ import annotations

import numpy as np

from airsusp.control import get_controller
from airsusp.engine.cases import Case
from airsusp.geometry import finite_number
from airsusp.models import get_model
from airsusp.params import Parameters
from airsusp.result import SimulationResult
from airsusp.sizes import check_samples

__all__ = ["simulate"]


def simulate(params: Parameters, excitation, duration: float, controller: str = "fixed",
             model: str = "quarter1", sample_rate: float = 1000.0, rtol: float = 1e-9,
             method: str = "DOP853", initial_state: np.ndarray | None = None
             ) -> SimulationResult:
    """Time history of the quarter-vehicle model under an excitation.

    Parameters
    ----------
    params : Parameters
        Model parameters.
    excitation : Sine, Multisine or Sampled
        Base (quarter1) or road (quarter2) input.
    duration : float
        Simulated time [s].
    controller : str
        Valve law name.
    model : str
        ``quarter1`` or ``quarter2``.
    sample_rate : float
        Output samples per second [Hz].
    rtol : float
        Relative tolerance of the integrator [-].
    method : str
        scipy solve_ivp method.
    initial_state : ndarray, optional
        Start state (default: static equilibrium, Eq. (21)). With a lagging valve
        (``valve_time_constant > 0``, a switching law) either the model's
        states (the valve starts at its first command) or those followed by
        the valve diameter [m], e.g. ``result.valve_diameter[-1]`` of a
        previous run.

    Returns
    -------
    SimulationResult
        Time, named states, inputs, valve diameter, switch times, parameters.
    """
    from airsusp.engine.reference import simulate_reference  # scipy.integrate: 0.3 s to import

    check_samples(finite_number("duration", duration), finite_number("sample_rate", sample_rate))

    case = Case(params, excitation, get_controller(controller), get_model(model))
    return simulate_reference(case, duration, sample_rate, rtol, method, initial_state)
