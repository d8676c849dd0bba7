"""The half car's describing-function analysis: orifices linearised at a road amplitude.

The linearised half car (:mod:`airsusp.models.halfcar_linear`) takes each
orifice at its small-signal conductance by default.
:func:`halfcar_describing_response` instead makes the three conductances
(front valve, rear valve, interconnect) consistent with the pressure
differences the motion itself drives across them, each at its
describing-function conductance
(:func:`airsusp.analysis.linear.orifice_describing_conductance`), and
:func:`halfcar_describing_modes` gives the bounce and pitch modes with the
conductances each mode's own motion sets.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.optimize import root

from airsusp.analysis.linear import orifice_describing_conductance
from airsusp.analysis.modal import modal_analysis, state_space_response
from airsusp.errors import ParameterError
from airsusp.models.halfcar_linear import (
    ORIFICE_DIFFERENCES,
    ORIFICE_NAMES,
    OUTPUT_NAMES,
    axle_input_weights,
    halfcar_conductances,
    halfcar_linear_system,
    orifice_parameters,
)
from airsusp.models.linearisation import validate_frequencies
from airsusp.vehicle_params import HalfCarParameters

__all__ = ["MODE_INPUTS", "halfcar_describing_modes", "halfcar_describing_response"]


def halfcar_describing_response(car: HalfCarParameters,
                                frequency: float | Sequence[float] | np.ndarray,
                                amplitude: float, axle_input: str = "heave",
                                speed: float | None = None, tolerance: float = 1e-9,
                                iterations: int = 200
                                ) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Frequency response with each orifice at its describing-function conductance.

    At each frequency the three conductances are made consistent with the
    pressure differences the motion itself drives across them, for a front
    road amplitude ``amplitude`` (the quarter car's ``conductance =
    "describing"``, :func:`airsusp.analysis.linear.orifice_describing_conductance`,
    here for three orifices at once)::

        G_k = G_eq,k(|dP_k(G)| amplitude),   k = front valve, rear valve, interconnect

    solved for log |dP_k| by scipy's hybrid Powell method from the
    small-signal solution (a halving fixed-point iteration if it fails). A
    pressure difference below 1e-9 P_sp,e (e.g. the interconnect of a
    symmetric car in heave) keeps the small-signal slope.

    Parameters
    ----------
    car : HalfCarParameters
        The half car.
    frequency : float or array of float
        Frequencies f [Hz], > 0.
    amplitude : float
        Front road displacement amplitude [m], > 0.
    axle_input : str
        ``heave``, ``pitch`` or ``road`` (:func:`axle_input_weights`).
    speed : float, optional
        Forward speed [m/s] for ``road``.
    tolerance : float
        Convergence of log |dP_k| [-].
    iterations : int
        Most fixed-point steps per frequency, if the root finder fails [-].

    Returns
    -------
    responses : dict of str to ndarray of complex
        Every output of :func:`halfcar_linear_system` per unit front input.
    conductances : dict of str to ndarray
        The consistent G of each orifice at each frequency [kg/(s Pa)].
    """
    frequencies = validate_frequencies(frequency)
    if not (np.isfinite(amplitude) and amplitude > 0):
        raise ParameterError("amplitude", amplitude, "> 0 [m]")
    orifices = orifice_parameters(car)
    small = halfcar_conductances(car)
    weights = axle_input_weights(car, frequencies, axle_input, speed)
    responses = {name: np.empty(frequencies.size, dtype=complex) for name in OUTPUT_NAMES}
    conductances = {name: np.empty(frequencies.size) for name in ORIFICE_NAMES}

    active = [name for name in ORIFICE_NAMES if orifices[name][1] > 0]

    def conductances_at(log_differences: np.ndarray) -> dict[str, float]:
        values = {name: 0.0 for name in ORIFICE_NAMES}
        for name, log_difference in zip(active, log_differences, strict=True):
            params, diameter = orifices[name]
            difference = math.exp(min(log_difference, 700.0))
            values[name] = (small[name] if difference < 1e-9 * params.pressure
                            else orifice_describing_conductance(
                                params, min(difference, 1.9 * params.pressure), diameter))
        return values

    for index in range(frequencies.size):
        f = frequencies[index:index + 1]
        u = weights[index:index + 1]

        def solve(values: dict[str, float], f: np.ndarray = f, u: np.ndarray = u
                  ) -> dict[str, np.ndarray]:
            return state_space_response(halfcar_linear_system(car, values), f, u)

        def log_differences(result: dict[str, np.ndarray]) -> np.ndarray:
            return np.log([max(abs(result[ORIFICE_DIFFERENCES[name]][0]) * amplitude, 1e-300)
                           for name in active])

        def mismatch(logs: np.ndarray) -> np.ndarray:
            return log_differences(solve(conductances_at(logs))) - logs

        logs = log_differences(solve(small))
        if active:
            solution = root(mismatch, logs, method="hybr", tol=tolerance)
            if solution.success:
                logs = solution.x
            else:  # plain fixed-point iteration, halving each step
                for _ in range(int(iterations)):
                    step = 0.5 * mismatch(logs)
                    logs = logs + step
                    if np.max(np.abs(step)) < tolerance:
                        break
        values = conductances_at(logs) if active else dict(small)
        result = solve(values)
        for name in OUTPUT_NAMES:
            responses[name][index] = result[name][0]
        for name in ORIFICE_NAMES:
            conductances[name][index] = values[name]
    return responses, conductances


#: The rig input that excites each body mode (its describing-function motion).
MODE_INPUTS = {"bounce": "heave", "pitch": "pitch"}


def halfcar_describing_modes(car: HalfCarParameters, amplitude: float,
                             tolerance: float = 1e-8, iterations: int = 30) -> dict:
    """Bounce and pitch modes with the orifices linearised at a road amplitude.

    For each body mode: the describing-function conductances
    (:func:`halfcar_describing_response`) of the rig input that excites it
    (bounce: heave, pitch: anti-phase), at its own natural frequency, which
    is itself the mode's of those conductances: ``f = f_n(G(f))``, iterated
    from the small-signal mode.

    Parameters
    ----------
    car : HalfCarParameters
        The half car.
    amplitude : float
        Front road displacement amplitude [m], > 0.
    tolerance : float
        Relative convergence of f_n [-].
    iterations : int
        Most iterations [-].

    Returns
    -------
    dict of str to (Mode, dict of str to float)
        ``bounce`` and ``pitch``: the mode and the orifices' conductances
        [kg/(s Pa)] it was found with (a mode missing, e.g. overdamped, is left out).
    """
    def find(modes, label):
        return next((m for m in modes if m.label == label), None)

    result = {}
    start = modal_analysis(halfcar_linear_system(car))
    for label, axle_input in MODE_INPUTS.items():
        mode = find(start, label)
        values = halfcar_conductances(car)
        for _ in range(int(iterations)):
            if mode is None:
                break
            _, found = halfcar_describing_response(car, [mode.frequency], amplitude,
                                                   axle_input)
            values = {name: float(found[name][0]) for name in ORIFICE_NAMES}
            new = find(modal_analysis(halfcar_linear_system(car, values)), label)
            converged = new is not None and abs(new.frequency - mode.frequency) <= (
                tolerance * mode.frequency)
            mode = new
            if converged:
                break
        if mode is not None:
            result[label] = (mode, values)
    return result
