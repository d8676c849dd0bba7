"""Quantities a run does not store, evaluated at its samples: body acceleration, orifice flow.

One compiled pass over the stored samples of a
:class:`~airsusp.result.SimulationResult` evaluates the model's right-hand
side (the body acceleration z'', exact, no numerical differentiation) and
the orifice mass flow the model used (docs/model.md section 4, Eqs. (22),
(23) corrected, regularised as in the model). A 60 s run at 1 kHz takes
about 30 ms; the per-sample Python loop it replaces took 0.6 s, more than a
compiled road run itself.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from airsusp.engine.specialise import for_model
from airsusp.geometry import geometry_from_mapping
from airsusp.models import get_model
from airsusp.models import layout as L
from airsusp.models.compiled import model_response, model_rhs
from airsusp.models.layout import pack_geometry, pack_parameters
from airsusp.params import Parameters
from airsusp.physics.orifice import orifice_mass_flow

__all__ = ["AxleSamples", "run_parameters", "sample_axles", "sample_outputs"]


@njit(cache=True, nogil=True)  # nogil: reductions may run in threads beside the engine
def _sample_kernel(model_code, states, p, heights, volumes, areas, extrapolate, diameters,
                   displacement, velocity, velocity_index, pressure_index, acceleration,
                   mass_flow):
    """Fill ``acceleration`` (z'' [m/s^2]) and ``mass_flow`` (into the spring [kg/s])."""
    dy = np.empty(states.shape[1])
    air_spring = p[L.AIR_SPRING_ON] != 0.0
    valve = np.empty(1)
    inputs = np.empty(2)
    for i in range(states.shape[0]):
        y = states[i]
        valve[0] = diameters[i]
        inputs[0] = displacement[i]
        inputs[1] = velocity[i]
        # The model's own right-hand side, selected by its declared code.
        model_rhs(model_code, y, dy, p, heights, volumes, areas, extrapolate, valve, inputs)
        acceleration[i] = dy[velocity_index]
        if air_spring:
            mass_flow[i] = orifice_mass_flow(y[pressure_index], y[pressure_index + 1],
                                             diameters[i], p[L.DISCHARGE_COEFFICIENT],
                                             p[L.GAS_CONSTANT], p[L.TEMPERATURE],
                                             p[L.ORIFICE_EPS])
        else:
            mass_flow[i] = 0.0


@njit(cache=True, nogil=True)
def _axle_kernel(model_code, states, p, heights, volumes, areas, extrapolate, diameters,
                 inputs, channel_pressures, responses, rates, rates_out, values, mass_flow):
    """Fill the state rates, the declared responses ``values`` and each valve's flow."""
    dy = np.empty(states.shape[1])
    for i in range(states.shape[0]):
        y = states[i]
        u = inputs[i]
        model_rhs(model_code, y, dy, p, heights, volumes, areas, extrapolate, diameters[i], u)
        rates_out[i] = dy
        for j in range(responses.size):
            # A rate response's hook gives its integral, linear in the state:
            # the hook at y' is the response itself (an acceleration).
            values[i, j] = model_response(model_code, responses[j], dy if rates[j] else y,
                                          u, p)
        for c in range(channel_pressures.size):
            block = c * L.PACKED_SIZE
            k = channel_pressures[c]
            if p[block + L.AIR_SPRING_ON] != 0.0:
                mass_flow[i, c] = orifice_mass_flow(
                    y[k], y[k + 1], diameters[i, c], p[block + L.DISCHARGE_COEFFICIENT],
                    p[block + L.GAS_CONSTANT], p[block + L.TEMPERATURE],
                    p[block + L.ORIFICE_EPS])
            else:
                mass_flow[i, c] = 0.0


class AxleSamples:
    """What :func:`sample_axles` evaluates at the samples of a multi-channel run.

    Attributes
    ----------
    rates : ndarray
        ``(samples, states)`` time derivative of the state (the model's
        right-hand side) [m/s], [m/s^2], [Pa/s].
    responses : dict of str to ndarray
        Each declared response named in the call, by name, at every sample
        (a rate response, an acceleration, as itself) [its unit].
    mass_flow : ndarray
        ``(samples, channels)`` each valve's orifice mass flow into its
        spring [kg/s] (zero without an air spring).
    """

    def __init__(self, rates: np.ndarray, responses: dict[str, np.ndarray],
                 mass_flow: np.ndarray) -> None:
        self.rates = rates
        self.responses = responses
        self.mass_flow = mass_flow


def sample_axles(result, names: tuple[str, ...]) -> AxleSamples:
    """State rates, declared responses and each valve's flow at every sample of a run.

    For a model of any number of valve channels and input tracks (the
    model's declaration: ``channels``, ``road_tracks``, ``responses``; the
    run's other tracks and valves are its extras ``input_displacement_k``,
    ``valve_diameter_c``).

    Parameters
    ----------
    result : SimulationResult
        A run.
    names : tuple of str
        Declared responses (``ModelSpec.responses``) to evaluate.

    Returns
    -------
    AxleSamples
    """
    spec = get_model(result.model)
    params = run_parameters(result)
    states = np.ascontiguousarray(np.column_stack(
        [np.asarray(result.states[name], dtype=float) for name in spec.state_names]))
    count = states.shape[0]

    def extra(base: str, k: int) -> np.ndarray:
        values = getattr(result, base) if k == 0 else result.extras[f"{base}_{k}"]
        return np.asarray(values, dtype=float)

    inputs = np.ascontiguousarray(np.column_stack(
        [extra(base, k) for k in range(spec.road_tracks)
         for base in ("input_displacement", "input_velocity")]))
    diameters = np.ascontiguousarray(np.column_stack(
        [extra("valve_diameter", c) for c in range(spec.channel_count)]))
    numbers = np.array([spec.response_number(name) for name in names], dtype=np.int64)
    rates = np.array([spec.responses[k].rate for k in numbers], dtype=np.bool_)
    pressures = np.array([channel[2] for channel in spec.channels], dtype=np.int64)
    rates_out = np.empty((count, spec.state_count))
    values = np.empty((count, numbers.size))
    mass_flow = np.empty((count, spec.channel_count))
    p, heights, volumes, areas, extrapolate = spec.pack(params)
    kernel = for_model(_axle_kernel, spec)  # the model's own copy
    kernel(spec.code, states, p, heights, volumes, areas, extrapolate, diameters,
           inputs, pressures, numbers, rates, rates_out, values, mass_flow)
    return AxleSamples(rates_out, {name: values[:, j] for j, name in enumerate(names)},
                       mass_flow)


def run_parameters(result) -> Parameters:
    """The parameter set a run was made with (from ``result.parameters``).

    Parameters
    ----------
    result : SimulationResult
        A run of :func:`airsusp.simulate` or the engines.

    Returns
    -------
    Parameters
    """
    data = dict(result.parameters)
    kind = get_model(result.model).parameters_type
    if kind is Parameters:
        geometry = geometry_from_mapping(data.pop("geometry"))
        return Parameters(**data, geometry=geometry)
    # A multi-axle set: its nested tables are the axles' quarter-car sets
    # (their derived mass left to the set's own validation).
    for name, table in list(data.items()):
        if isinstance(table, dict) and "geometry" in table:
            axle = dict(table)
            axle_geometry = geometry_from_mapping(axle.pop("geometry"))
            data[name] = Parameters(**axle, geometry=axle_geometry)
    return kind(**data)


def sample_outputs(result) -> tuple[np.ndarray, np.ndarray]:
    """Body acceleration and orifice mass flow at every sample of a run.

    Parameters
    ----------
    result : SimulationResult
        A run (states, inputs and the valve diameter in force at each sample).

    Returns
    -------
    acceleration : ndarray
        Sprung-mass acceleration z'' [m/s^2].
    mass_flow : ndarray
        Orifice mass flow into the air spring [kg/s] (negative: out of it);
        zero without an air spring.
    """
    spec = get_model(result.model)
    params = run_parameters(result)
    states = np.ascontiguousarray(np.column_stack(
        [np.asarray(result.states[name], dtype=float) for name in spec.state_names]))
    count = states.shape[0]
    acceleration = np.empty(count)
    mass_flow = np.empty(count)
    kernel = for_model(_sample_kernel, spec)  # the model's own copy
    kernel(spec.code, states, pack_parameters(params), *pack_geometry(params),
           np.ascontiguousarray(result.valve_diameter, dtype=float),
           np.ascontiguousarray(result.input_displacement, dtype=float),
           np.ascontiguousarray(result.input_velocity, dtype=float),
           spec.body_velocity_index, spec.pressure_index, acceleration, mass_flow)
    return acceleration, mass_flow
