"""The linearised half car: the half car's linearisation hook (docs/halfcar.md section 4).

Small amplitudes about static equilibrium, pitch plane, 4 mechanical degrees
of freedom ``q = (z, theta, z_uf, z_ur)``: body bounce at the CG (up
positive), body pitch (nose up positive: the body at ``x`` from the CG,
forward positive, moves ``z + x theta``), front and rear wheel. Air-spring
deflections (extension positive) and road inputs ``r = (z_rf, z_rr)``::

    x_f = z + a theta - z_uf,   x_r = z - b theta - z_ur           (x = T q)
    M q'' = T^T F + W^T (K_t (r - W q) + C_t (r' - W q'))          (W picks z_uf, z_ur)
    F_i   = A_i p_s,i - (k_i + K_A,i) x_i - c_i x_i'                (force on the body, up)

with ``M = diag(M, J, m_uf, m_ur)``. The air springs, reservoirs, valves
and the interconnect orifice form a linear pneumatic network (docs/model.md
section 9, analysis/linear.py's derivation): capacitances
``C = V / (n R T_e)`` [kg/Pa] at the four chambers (front spring, front
reservoir, rear spring, rear reservoir), conductances ``G`` [kg/(s Pa)] on
the three orifices (front valve, rear valve, interconnect), the air-mass
balance of each chamber::

    C p' = -L p - D x'        L: weighted graph Laplacian of the conductances
                              D: rho_e V'_i at axle i's spring chamber
                                 (rho_e V' = C_s Pi, Pi = n P_e V' / V_sp,e)

The pressures are states, so the frequency-dependent air stiffness is exact
at every frequency and the eigenvalues of the 12-state system are the modes
(a complex pair per oscillatory mode, real values for the pneumatic
relaxations, a zero for each closed air circuit: its air mass is
conserved). An infinite conductance merges its two chambers into one (their
pressures are then equal); a zero one separates them.

With ``interconnect_diameter = 0`` the pneumatic network is two separate
quarter-car circuits and the half car's air stiffness matrix
(:func:`air_stiffness_matrix`) is diagonal, each entry the quarter car's
complex stiffness (:func:`airsusp.analysis.linear.air_spring_complex_stiffness`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from airsusp.errors import ParameterError
from airsusp.models.linearisation import (
    linearise_air_spring,
    orifice_small_signal_conductance,
    validate_frequencies,
)
from airsusp.models.state_space import AXLE_INPUTS, LinearSystem, input_weights
from airsusp.params import Parameters
from airsusp.vehicle_params import AXLES, HalfCarParameters

__all__ = [
    "AXLE_INPUTS",
    "COORDINATES",
    "OUTPUT_NAMES",
    "STATE_NAMES",
    "air_stiffness_matrix",
    "axle_input_weights",
    "halfcar_conductances",
    "halfcar_linear_system",
    "orifice_parameters",
    "pneumatic_network",
]

#: Mechanical coordinates, in order.
COORDINATES = ("body_displacement", "pitch", "front_wheel_displacement",
               "rear_wheel_displacement")
_COORDINATE_UNITS = ("m", "rad", "m", "m")
_VELOCITIES = ("body_velocity", "pitch_rate", "front_wheel_velocity", "rear_wheel_velocity")
_VELOCITY_UNITS = ("m/s", "rad/s", "m/s", "m/s")
#: Chambers of the pneumatic network, in order (before merging).
CHAMBERS = ("front_spring_pressure", "front_reservoir_pressure", "rear_spring_pressure",
            "rear_reservoir_pressure")
#: Orifices: (name, chamber, chamber).
ORIFICES = (("front_valve", 0, 1), ("rear_valve", 2, 3), ("interconnect", 0, 2))
ORIFICE_NAMES = tuple(name for name, _, _ in ORIFICES)
#: The output giving each orifice's pressure difference (downstream chamber to upstream).
ORIFICE_DIFFERENCES = {"front_valve": "front_valve_pressure_difference",
                       "rear_valve": "rear_valve_pressure_difference",
                       "interconnect": "interconnect_pressure_difference"}
#: States of the linear system with no orifice wide open.
STATE_NAMES = COORDINATES + _VELOCITIES + CHAMBERS
#: Outputs of the linear system, with their units.
OUTPUTS = (
    ("body_displacement", "m"), ("pitch", "rad"),
    ("front_travel", "m"), ("rear_travel", "m"),
    ("front_tyre_load", "N"), ("rear_tyre_load", "N"),
    ("body_acceleration", "m/s^2"), ("pitch_acceleration", "rad/s^2"),
    ("seat_acceleration", "m/s^2"),
    ("front_spring_pressure", "Pa"), ("rear_spring_pressure", "Pa"),
    ("front_valve_pressure_difference", "Pa"), ("rear_valve_pressure_difference", "Pa"),
    ("interconnect_pressure_difference", "Pa"),
    ("front_body_displacement", "m"), ("rear_body_displacement", "m"),
)
OUTPUT_NAMES = tuple(name for name, _ in OUTPUTS)


def _valve_conductance(params: Parameters, diameter: float) -> float:
    return orifice_small_signal_conductance(params, diameter)


def _interconnect_parameters(car: HalfCarParameters) -> Parameters:
    return car.front.replace(discharge_coefficient=car.interconnect_discharge_coefficient,
                             orifice_eps=car.interconnect_orifice_eps)


def _checked_conductance(name: str, value: float) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, value, "a number >= 0 [kg/(s Pa)] (inf: wide open)"
                             ) from None
    if math.isnan(number) or number < 0:
        raise ParameterError(name, value, ">= 0 [kg/(s Pa)] (inf: wide open)")
    return number


def halfcar_conductances(car: HalfCarParameters,
                         conductance: float | Mapping[str, float] | None = None,
                         interconnect_conductance: float | None = None
                         ) -> dict[str, float]:
    """Linear conductances of the three orifices [kg/(s Pa)].

    Parameters
    ----------
    car : HalfCarParameters
        The half car.
    conductance : float or mapping, optional
        Both axle valves' conductance G [kg/(s Pa)] (``inf``: wide open), or
        a mapping by orifice name (``front_valve``, ``rear_valve``,
        ``interconnect``; a name left out keeps its default); default each
        valve's small-signal slope
        (:func:`airsusp.analysis.linear.orifice_small_signal_conductance` at
        its ``valve_diameter``).
    interconnect_conductance : float, optional
        The interconnect's G [kg/(s Pa)]; default the small-signal slope of
        an orifice of ``interconnect_diameter`` (0 when it is 0), with the
        axles' mean ``discharge_coefficient`` and ``orifice_eps``.

    Returns
    -------
    dict of str to float
        ``front_valve``, ``rear_valve``, ``interconnect`` [kg/(s Pa)].
    """
    given: dict[str, float] = {}
    if isinstance(conductance, Mapping):
        for name, value in conductance.items():
            if name not in ORIFICE_NAMES:
                raise ParameterError("conductance", name, "orifice names " +
                                     ", ".join(ORIFICE_NAMES))
            given[name] = _checked_conductance(f"conductance[{name}]", value)
    elif conductance is not None:
        value = _checked_conductance("conductance", conductance)
        given = {"front_valve": value, "rear_valve": value}
    if interconnect_conductance is not None:
        given["interconnect"] = _checked_conductance("interconnect_conductance",
                                                     interconnect_conductance)
    values = {}
    for axle in AXLES:
        params = getattr(car, axle)
        name = f"{axle}_valve"
        values[name] = given[name] if name in given else _valve_conductance(
            params, params.valve_diameter)
    if "interconnect" in given:
        values["interconnect"] = given["interconnect"]
    else:
        values["interconnect"] = (0.0 if car.interconnect_diameter == 0 else
                                  _valve_conductance(_interconnect_parameters(car),
                                                     car.interconnect_diameter))
    return values


def _axle_air(params: Parameters) -> tuple[float, float, float, float, float]:
    """(A_e [m^2], rho_e V' [kg/m], K_A [N/m], C_s, C_r [kg/Pa]) of one axle."""
    spring = linearise_air_spring(params)
    on = params.air_spring == "on"
    return (spring.effective_area if on else 0.0,
            spring.spring_capacitance * spring.pressure_gain if on else 0.0,
            spring.area_stiffness if on else 0.0,
            spring.spring_capacitance, spring.reservoir_capacitance)


def pneumatic_network(car: HalfCarParameters, conductances: dict[str, float]
                      ) -> tuple[tuple[str, ...], np.ndarray, np.ndarray, np.ndarray,
                                 np.ndarray, np.ndarray]:
    """The linear pneumatic network, wide-open orifices merged (module docstring).

    Parameters
    ----------
    car : HalfCarParameters
        The half car.
    conductances : dict of str to float
        ``front_valve``, ``rear_valve``, ``interconnect`` [kg/(s Pa)], >= 0 or inf.

    Returns
    -------
    names : tuple of str
        One name per pressure state (merged chambers joined by ``+``).
    capacitance : ndarray, shape (g,)
        C of each node [kg/Pa].
    laplacian : ndarray, shape (g, g)
        L [kg/(s Pa)] (finite conductances between distinct nodes).
    coupling : ndarray, shape (g, 2)
        D: rho_e V' of axle i at its spring's node [kg/m].
    force : ndarray, shape (2, g)
        E: A_e of axle i at its spring's node [m^2].
    area_stiffness : ndarray, shape (2,)
        K_A of each axle [N/m] (gauge law; 0 for the paper's law).
    """
    air = [_axle_air(getattr(car, axle)) for axle in AXLES]
    chamber_capacitance = [air[0][3], air[0][4], air[1][3], air[1][4]]
    group = list(range(len(CHAMBERS)))

    def root(i: int) -> int:
        while group[i] != i:
            i = group[i]
        return i

    for name, i, j in ORIFICES:
        if math.isinf(conductances[name]):
            group[root(j)] = root(i)
    roots = sorted({root(i) for i in range(len(CHAMBERS))})
    node = {i: roots.index(root(i)) for i in range(len(CHAMBERS))}
    count = len(roots)
    names = tuple("+".join(CHAMBERS[i] for i in range(len(CHAMBERS)) if node[i] == g)
                  for g in range(count))
    capacitance = np.zeros(count)
    for i, value in enumerate(chamber_capacitance):
        capacitance[node[i]] += value
    laplacian = np.zeros((count, count))
    for name, i, j in ORIFICES:
        value = conductances[name]
        if math.isinf(value) or value == 0 or node[i] == node[j]:
            continue
        a, b = node[i], node[j]
        laplacian[a, a] += value
        laplacian[b, b] += value
        laplacian[a, b] -= value
        laplacian[b, a] -= value
    coupling = np.zeros((count, 2))
    force = np.zeros((2, count))
    for axle, spring_chamber in ((0, 0), (1, 2)):
        coupling[node[spring_chamber], axle] = air[axle][1]
        force[axle, node[spring_chamber]] = air[axle][0]
    area_stiffness = np.array([air[0][2], air[1][2]])
    return names, capacitance, laplacian, coupling, force, area_stiffness


def air_stiffness_matrix(car: HalfCarParameters, frequency: float | Sequence[float] | np.ndarray,
                         conductance: float | None = None,
                         interconnect_conductance: float | None = None) -> np.ndarray:
    """Complex stiffness matrix of the two air springs and their network [N/m].

    ``K(w) = E (i w C + L)^-1 i w D + diag(K_A)``: the air-spring forces
    ``F = -K x`` against the deflections ``x = (x_f, x_r)``. Diagonal with
    no interconnection, each entry the quarter car's
    :func:`~airsusp.analysis.linear.air_spring_complex_stiffness`.

    Parameters
    ----------
    car : HalfCarParameters
        The half car.
    frequency : float or array of float
        Frequencies f [Hz], > 0.
    conductance, interconnect_conductance : float, optional
        As in :func:`halfcar_conductances` [kg/(s Pa)].

    Returns
    -------
    ndarray of complex, shape (len(f), 2, 2)
        K(f) [N/m].
    """
    frequencies = validate_frequencies(frequency)
    conductances = halfcar_conductances(car, conductance, interconnect_conductance)
    _, capacitance, laplacian, coupling, force, area_stiffness = pneumatic_network(
        car, conductances)
    result = np.empty((frequencies.size, 2, 2), dtype=complex)
    for index, f in enumerate(frequencies):
        omega = 2.0 * np.pi * f
        pressures = np.linalg.solve(1j * omega * np.diag(capacitance) + laplacian,
                                    1j * omega * coupling)
        result[index] = force @ pressures + np.diag(area_stiffness)
    return result


def _mechanics(car: HalfCarParameters) -> dict[str, np.ndarray]:
    front, rear = car.front, car.rear
    a, b = car.front_distance, car.rear_distance
    return {
        "inertia": np.array([car.mass, car.pitch_inertia, front.unsprung_mass,
                             rear.unsprung_mass]),
        "travel": np.array([[1.0, a, -1.0, 0.0], [1.0, -b, 0.0, -1.0]]),
        "wheels": np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]),
        "spring": np.array([front.spring_stiffness, rear.spring_stiffness]),
        "damper": np.array([front.damping, rear.damping]),
        "tyre_spring": np.array([front.tyre_stiffness, rear.tyre_stiffness]),
        "tyre_damper": np.array([front.tyre_damping, rear.tyre_damping]),
    }


def halfcar_linear_system(car: HalfCarParameters,
                          conductance: float | Mapping[str, float] | None = None,
                          interconnect_conductance: float | None = None) -> LinearSystem:
    """The half car linearised about static equilibrium, as a state space.

    States ``(q, q', p)``: the four coordinates, their velocities and the
    network's pressure deviations (one per node: four, fewer when an orifice
    is wide open); inputs the front and rear road displacements (module
    docstring for the equations).

    Parameters
    ----------
    car : HalfCarParameters
        The half car.
    conductance : float or mapping, optional
        Both axle valves' linear conductance G [kg/(s Pa)] (``inf``: wide
        open) or one per orifice name (:func:`halfcar_conductances`);
        default each valve's small-signal slope.
    interconnect_conductance : float, optional
        The interconnect's G [kg/(s Pa)]; default the small-signal slope of
        its orifice (0 without one).

    Returns
    -------
    LinearSystem
        A, B, C, D matrices, names, units, the coordinates' inertias and
        mode labels (``bounce``, ``pitch``, ``front wheel hop``, ``rear wheel hop``).
    """
    if not isinstance(car, HalfCarParameters):
        raise ParameterError("params", type(car).__name__, "a HalfCarParameters")
    conductances = halfcar_conductances(car, conductance, interconnect_conductance)
    names, capacitance, laplacian, coupling, force, area_stiffness = pneumatic_network(
        car, conductances)
    m = _mechanics(car)
    travel, wheels = m["travel"], m["wheels"]
    count = len(names)
    n = 8 + count
    inverse_inertia = 1.0 / m["inertia"]
    stiffness = (travel.T @ np.diag(m["spring"] + area_stiffness) @ travel
                 + wheels.T @ np.diag(m["tyre_spring"]) @ wheels)
    damping = (travel.T @ np.diag(m["damper"]) @ travel
               + wheels.T @ np.diag(m["tyre_damper"]) @ wheels)
    a = np.zeros((n, n))
    a[0:4, 4:8] = np.eye(4)
    a[4:8, 0:4] = -inverse_inertia[:, None] * stiffness
    a[4:8, 4:8] = -inverse_inertia[:, None] * damping
    a[4:8, 8:] = inverse_inertia[:, None] * (travel.T @ force)
    a[8:, 4:8] = -(coupling @ travel) / capacitance[:, None]
    a[8:, 8:] = -laplacian / capacitance[:, None]
    b_displacement = np.zeros((n, 2))
    b_velocity = np.zeros((n, 2))
    b_displacement[4:8] = inverse_inertia[:, None] * (wheels.T @ np.diag(m["tyre_spring"]))
    b_velocity[4:8] = inverse_inertia[:, None] * (wheels.T @ np.diag(m["tyre_damper"]))

    c = np.zeros((len(OUTPUTS), n))
    d_displacement = np.zeros((len(OUTPUTS), 2))
    d_velocity = np.zeros((len(OUTPUTS), 2))
    c[0, 0] = 1.0
    c[1, 1] = 1.0
    c[2:4, 0:4] = travel
    for axle in range(2):
        row = 4 + axle
        c[row, 2 + axle] = -m["tyre_spring"][axle]
        c[row, 6 + axle] = -m["tyre_damper"][axle]
        d_displacement[row, axle] = m["tyre_spring"][axle]
        d_velocity[row, axle] = m["tyre_damper"][axle]
    seat = np.zeros(4)
    seat[0], seat[1] = 1.0, car.seat_position
    for row, weights in ((6, np.array([1.0, 0, 0, 0])), (7, np.array([0, 1.0, 0, 0])),
                         (8, seat)):
        c[row] = weights @ a[4:8]
        d_displacement[row] = weights @ b_displacement[4:8]
        d_velocity[row] = weights @ b_velocity[4:8]
    node = {chamber: next(g for g, name in enumerate(names) if chamber in name.split("+"))
            for chamber in CHAMBERS}
    c[9, 8 + node["front_spring_pressure"]] = 1.0
    c[10, 8 + node["rear_spring_pressure"]] = 1.0
    for row, (upstream, downstream) in (
            (11, ("front_reservoir_pressure", "front_spring_pressure")),
            (12, ("rear_reservoir_pressure", "rear_spring_pressure")),
            (13, ("rear_spring_pressure", "front_spring_pressure"))):
        c[row, 8 + node[upstream]] += 1.0
        c[row, 8 + node[downstream]] -= 1.0
    c[14, 0], c[14, 1] = 1.0, car.front_distance
    c[15, 0], c[15, 1] = 1.0, -car.rear_distance
    return LinearSystem(
        state_names=COORDINATES + _VELOCITIES + names,
        state_units=_COORDINATE_UNITS + _VELOCITY_UNITS + ("Pa",) * count,
        a=a, b_displacement=b_displacement, b_velocity=b_velocity,
        input_names=("front_road", "rear_road"),
        output_names=OUTPUT_NAMES, output_units=tuple(unit for _, unit in OUTPUTS),
        c=c, d_displacement=d_displacement, d_velocity=d_velocity,
        coordinates=COORDINATES, coordinate_inertias=tuple(float(v) for v in m["inertia"]),
        coordinate_labels=("bounce", "pitch", "front wheel hop", "rear wheel hop"),
        conductances=conductances, input_offsets=(0.0, car.wheelbase),
        comfort_outputs=(("seat_acceleration", "Wk"), ("pitch_acceleration", "We")))


def axle_input_weights(car: HalfCarParameters, frequency: np.ndarray, axle_input: str = "heave",
                       speed: float | None = None) -> np.ndarray:
    """Road input phasors (front, rear) per unit front input [-].

    Parameters
    ----------
    car : HalfCarParameters
        The half car (its wheelbase, for ``road``).
    frequency : ndarray
        Frequencies f [Hz].
    axle_input : str
        ``heave`` (both axles in phase, a four-poster rig), ``pitch`` (in
        anti-phase) or ``road`` (the rear sees the front's road delayed by
        wheelbase / speed: ``exp(-i w L / v)``).
    speed : float, optional
        Forward speed v [m/s], > 0 (``road`` only).

    Returns
    -------
    ndarray of complex, shape (len(f), 2)
        ``(1, rear / front)`` at each frequency.
    """
    return input_weights((0.0, car.wheelbase), frequency, axle_input, speed)


def orifice_parameters(car: HalfCarParameters) -> dict[str, tuple[Parameters, float]]:
    """Each orifice's quarter-car set (C_d, eps, pressure ...) and diameter [m], by name.

    The interconnect's set is the front axle's with the interconnect's
    discharge coefficient and ``orifice_eps``.
    """
    return {"front_valve": (car.front, car.front.valve_diameter),
            "rear_valve": (car.rear, car.rear.valve_diameter),
            "interconnect": (_interconnect_parameters(car), car.interconnect_diameter)}
