"""Half car (pitch plane): a rigid body on two axles, each with the paper's air spring.

docs/model.md section 12. State (the body at its two axles, the wheels, the
four chambers)::

    z_f, z_f', z_r, z_r', z_uf, z_uf', z_ur, z_ur', P_sp,f, P_r,f, P_sp,r, P_r,r

with ``z_f = z + a theta``, ``z_r = z - b theta`` (bounce z at the CG, pitch
theta positive nose up, a and b the CG-to-axle distances). Forces ``F_f``,
``F_r`` of each axle's suspension on the body
(:func:`~airsusp.models.suspension.suspension_element`, as in the quarter
cars) and the tyres ``F_t,i = k_t,i (z_in,i - z_u,i) + c_t,i (z_in,i' - z_u,i')``::

    M z''       = F_f + F_r
    J theta''   = a F_f - b F_r
    z_f''       = z'' + a theta'',      z_r'' = z'' - b theta''
    m_u,i z_u,i'' = F_t,i - F_i

The front and rear air-spring chambers are joined by an orifice of diameter
``interconnect_diameter`` (none at 0): the package's compressible orifice law
(:func:`~airsusp.physics.orifice.orifice_mass_flow`) carries the mass flow
``m_i`` into the front spring out of the rear one, added to each spring's
pressure rate (Eq. (14) corrected, its flow term). Input track 0 is under the
front tyre, track 1 under the rear one. Coordinates are deviations from
static equilibrium, so gravity drops out.

Why the body at its axles rather than bounce and pitch: each valve law then
reads its own channel's signals directly from the state (z_f' or z_r' and
that axle's wheel velocity), each air-spring deflection is a difference of
two states, and the symmetric half car (a = b, J = M a b) is, state for
state, two quarter cars of mass M / 2.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from airsusp.errors import STATUS_OK
from airsusp.models import layout as L
from airsusp.models.invariants import (
    INVARIANT_CHAMBER_MASSES,
    INVARIANT_PRESSURES,
    circuit_air_masses,
)
from airsusp.models.suspension import suspension_element
from airsusp.physics.dissipation import throttling_power
from airsusp.physics.gas import spring_pressure_rate
from airsusp.physics.geometry import interpolate_geometry
from airsusp.physics.orifice import orifice_mass_flow

__all__ = ["PACKED_SIZE", "RESPONSES", "STATE_NAMES", "STATE_UNITS", "halfcar_channels",
           "halfcar_conduit_power", "halfcar_invariants", "halfcar_lower_velocity",
           "halfcar_pack", "halfcar_response",
           "halfcar_rhs", "halfcar_spring_deflection", "halfcar_supported_masses"]

STATE_NAMES = ("front_body_displacement", "front_body_velocity", "rear_body_displacement",
               "rear_body_velocity", "front_wheel_displacement", "front_wheel_velocity",
               "rear_wheel_displacement", "rear_wheel_velocity", "front_spring_pressure",
               "front_reservoir_pressure", "rear_spring_pressure", "rear_reservoir_pressure")
STATE_UNITS = ("m", "m/s", "m", "m/s", "m", "m/s", "m", "m/s", "Pa", "Pa", "Pa", "Pa")

# The body's block of the packed vector, after the front and rear quarter-car blocks.
_F = L.PACKED_SIZE
_REAR = _F
_BODY = 2 * _F
BODY_MASS = _BODY + 0
PITCH_INERTIA = _BODY + 1
FRONT_DISTANCE = _BODY + 2
REAR_DISTANCE = _BODY + 3
INTERCONNECT_DIAMETER = _BODY + 4
SEAT_POSITION = _BODY + 5
FRONT_KNOTS = _BODY + 6  # knots of the front geometry table (the rear's follow)
REAR_EXTRAPOLATE = _BODY + 7
INTERCONNECT_CD = _BODY + 8
INTERCONNECT_EPS = _BODY + 9
PACKED_SIZE = _BODY + 10

#: (name, unit, description, rate) of each declared response, in hook order.
RESPONSES = (
    ("body_displacement", "m", "bounce: body displacement at the CG z = (b z_f + a z_r) "
     "/ (a + b)", False),
    ("pitch", "rad", "body pitch angle theta = (z_f - z_r) / (a + b), nose up", False),
    ("front_body_displacement", "m", "body displacement at the front axle z_f", False),
    ("rear_body_displacement", "m", "body displacement at the rear axle z_r", False),
    ("front_travel", "m", "front air-spring deflection z_f - z_uf", False),
    ("rear_travel", "m", "rear air-spring deflection z_r - z_ur", False),
    ("front_tyre_load", "N", "dynamic front tyre force k_t (z_in - z_uf) + c_t (z_in' - z_uf')",
     False),
    ("rear_tyre_load", "N", "dynamic rear tyre force k_t (z_in - z_ur) + c_t (z_in' - z_ur')",
     False),
    ("seat_acceleration", "m/s^2", "vertical acceleration of the body at seat_position x_s "
     "from the CG: z'' + x_s theta''", True),
    ("pitch_acceleration", "rad/s^2", "body pitch acceleration theta''", True),
    ("body_acceleration", "m/s^2", "bounce acceleration z'' at the CG", True),
)


def halfcar_pack(params) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool]:
    """The half car's packed vector and geometry tables (its ``ModelSpec.pack``).

    The front and rear quarter-car blocks (:func:`~airsusp.models.layout.pack_parameters`,
    each axle's valve parameters where the engines read a channel's), then
    the body's; the front geometry tables followed by the rear's.

    Parameters
    ----------
    params : HalfCarParameters
        The set.

    Returns
    -------
    (ndarray, ndarray, ndarray, ndarray, bool)
        Packed vector, heights [m], volumes [m^3], areas [m^2], whether the
        front geometry extrapolates.
    """
    vector = np.zeros(PACKED_SIZE)
    vector[:_F] = L.pack_parameters(params.front)
    vector[_REAR:_REAR + _F] = L.pack_parameters(params.rear)
    front = L.pack_geometry(params.front)
    rear = L.pack_geometry(params.rear)
    vector[BODY_MASS] = params.mass
    vector[PITCH_INERTIA] = params.pitch_inertia
    vector[FRONT_DISTANCE] = params.front_distance
    vector[REAR_DISTANCE] = params.rear_distance
    vector[INTERCONNECT_DIAMETER] = params.interconnect_diameter
    vector[SEAT_POSITION] = params.seat_position
    vector[FRONT_KNOTS] = front[0].size
    vector[REAR_EXTRAPOLATE] = 1.0 if rear[3] else 0.0
    vector[INTERCONNECT_CD] = 0.5 * (params.front.discharge_coefficient
                                     + params.rear.discharge_coefficient)
    vector[INTERCONNECT_EPS] = 0.5 * (params.front.orifice_eps + params.rear.orifice_eps)
    return (vector, *(np.ascontiguousarray(np.concatenate([f, r]))
                      for f, r in zip(front[:3], rear[:3], strict=True)), front[3])


def halfcar_supported_masses(params) -> tuple[float, float]:
    """Static mass on each tyre [kg]: ``M b / (a + b) + m_uf`` and ``M a / (a + b) + m_ur``.

    Parameters
    ----------
    params : HalfCarParameters
        The set.

    Returns
    -------
    (float, float)
        Front and rear supported mass [kg].
    """
    a, b = params.front_distance, params.rear_distance
    return (params.mass * b / (a + b) + params.front.unsprung_mass,
            params.mass * a / (a + b) + params.rear.unsprung_mass)


@njit(cache=True)
def _interconnect_flows(front, rear, packed, out):
    """Interconnect mass flow into the front spring at each sample [kg/s] (into ``out``)."""
    for i in range(front.size):
        out[i] = orifice_mass_flow(front[i], rear[i], packed[INTERCONNECT_DIAMETER],
                                   packed[INTERCONNECT_CD], packed[L.GAS_CONSTANT],
                                   packed[L.TEMPERATURE], packed[INTERCONNECT_EPS])


def halfcar_conduit_power(states, params) -> np.ndarray:
    """Power the front-rear interconnect orifice dissipates at each sample [W].

    ``|m_dot_i| R T_e ln(P_u / P_d)`` (docs/model.md section 9's throttling
    power, :func:`airsusp.physics.dissipation.throttling_power`) of the
    interconnect flow between the two springs, the orifice law of the
    model's right-hand side (docs/model.md section 12); zero without an
    interconnect (``interconnect_diameter`` 0). Its ``ModelSpec.conduit_power``.

    Parameters
    ----------
    states : mapping of str to ndarray
        Sampled states by name (``front_spring_pressure``,
        ``rear_spring_pressure`` [Pa]).
    params : HalfCarParameters
        The run's set.

    Returns
    -------
    ndarray
        Dissipated power [W], >= 0, one per sample.
    """
    front = np.ascontiguousarray(states["front_spring_pressure"], dtype=float)
    rear = np.ascontiguousarray(states["rear_spring_pressure"], dtype=float)
    if params.interconnect_diameter == 0.0:
        return np.zeros(front.size)
    packed = halfcar_pack(params)[0]
    flows = np.empty(front.size)
    _interconnect_flows(front, rear, packed, flows)
    return throttling_power(flows, front, rear, params.front.gas_constant,
                            params.front.temperature)


def halfcar_channels(params) -> tuple:
    """The two valve channels' quarter-car sets: (front, rear)."""
    return (params.front, params.rear)


# Inlined into its callers, as the quarter cars' right-hand sides.
@njit(cache=True, inline="always")
def halfcar_rhs(y, dy, p, heights, volumes, areas, extrapolate, diameters, inputs):
    """Right-hand side of the half car; writes ``dy`` and returns a status.

    Parameters
    ----------
    y : ndarray
        State (:data:`STATE_NAMES`) [m], [m/s], [Pa].
    dy : ndarray
        Output: time derivative of the state.
    p : ndarray
        Packed parameters (:func:`halfcar_pack`).
    heights, volumes, areas, extrapolate
        Geometry tables (front then rear) [m], [m^3], [m^2]; whether the
        front's extrapolates.
    diameters : ndarray
        Orifice diameter of the front and rear valve now [m].
    inputs : ndarray
        Displacement [m] and velocity [m/s] under the front tyre, then the rear.

    Returns
    -------
    int
        0, or a physical-range status code.
    """
    knots = int(p[FRONT_KNOTS])
    front = p[:_F]
    rear = p[_REAR:_REAR + _F]
    force_f, d_spring_f, d_reservoir_f, status_f = suspension_element(
        y[0] - y[4], y[1] - y[5], y[8], y[9], diameters[0], front, heights[:knots],
        volumes[:knots], areas[:knots], extrapolate)
    force_r, d_spring_r, d_reservoir_r, status_r = suspension_element(
        y[2] - y[6], y[3] - y[7], y[10], y[11], diameters[1], rear, heights[knots:],
        volumes[knots:], areas[knots:], p[REAR_EXTRAPOLATE] != 0.0)
    status = status_f if status_f != STATUS_OK else status_r
    interconnect = p[INTERCONNECT_DIAMETER]
    if interconnect > 0.0 and status == STATUS_OK:
        # Mass flow into the front spring out of the rear one (orifice law).
        flow = orifice_mass_flow(y[8], y[10], interconnect, p[INTERCONNECT_CD],
                                 front[L.GAS_CONSTANT], front[L.TEMPERATURE],
                                 p[INTERCONNECT_EPS])
        volume_f, _, _, _ = interpolate_geometry(front[L.DESIGN_HEIGHT] + y[0] - y[4],
                                                 heights[:knots], volumes[:knots],
                                                 areas[:knots], extrapolate)
        volume_r, _, _, _ = interpolate_geometry(rear[L.DESIGN_HEIGHT] + y[2] - y[6],
                                                 heights[knots:], volumes[knots:],
                                                 areas[knots:], p[REAR_EXTRAPOLATE] != 0.0)
        d_spring_f += spring_pressure_rate(y[8], volume_f, 0.0, flow, front[L.PRESSURE],
                                           front[L.POLYTROPIC_INDEX], front[L.GAS_CONSTANT],
                                           front[L.TEMPERATURE])
        d_spring_r += spring_pressure_rate(y[10], volume_r, 0.0, -flow, rear[L.PRESSURE],
                                           rear[L.POLYTROPIC_INDEX], rear[L.GAS_CONSTANT],
                                           rear[L.TEMPERATURE])
    a = p[FRONT_DISTANCE]
    b = p[REAR_DISTANCE]
    bounce = (force_f + force_r) / p[BODY_MASS]
    pitch = (a * force_f - b * force_r) / p[PITCH_INERTIA]
    tyre_f = (front[L.TYRE_STIFFNESS] * (inputs[0] - y[4])
              + front[L.TYRE_DAMPING] * (inputs[1] - y[5]))
    tyre_r = (rear[L.TYRE_STIFFNESS] * (inputs[2] - y[6])
              + rear[L.TYRE_DAMPING] * (inputs[3] - y[7]))
    dy[0] = y[1]
    dy[1] = bounce + a * pitch
    dy[2] = y[3]
    dy[3] = bounce - b * pitch
    dy[4] = y[5]
    dy[5] = (tyre_f - force_f) / front[L.UNSPRUNG_MASS]
    dy[6] = y[7]
    dy[7] = (tyre_r - force_r) / rear[L.UNSPRUNG_MASS]
    dy[8] = d_spring_f
    dy[9] = d_reservoir_f
    dy[10] = d_spring_r
    dy[11] = d_reservoir_r
    return status


@njit(cache=True)
def halfcar_lower_velocity(y, input_velocity):
    """Velocity of the front air spring's lower end: the front wheel z_uf' [m/s]."""
    return y[5]


@njit(cache=True, inline="always")
def halfcar_spring_deflection(y, input_displacement):
    """Front air-spring deflection z_f - z_uf [m]."""
    return y[0] - y[4]


@njit(cache=True, inline="always")
def halfcar_invariants(kind, p, heights, volumes, areas, x, inputs, out):
    """Conserved quantities of ``kind`` (:mod:`airsusp.models.invariants`) into ``out``.

    Total air mass: of each circuit (front, rear), one with an
    interconnection (all four volumes). Chamber masses (every valve
    closed): each chamber's, the two springs' sum with an interconnection.
    Pressures: the four (no air springs). Arguments as
    :func:`~airsusp.models.invariants.single_circuit_invariants` (``p``,
    tables and ``inputs`` as :func:`halfcar_rhs`); returns the number of
    values written.
    """
    if kind == INVARIANT_PRESSURES:
        for i in range(4):
            out[i] = x[8 + i]
        return 4
    knots = int(p[FRONT_KNOTS])
    spring_f, reservoir_f = circuit_air_masses(p[:_F], heights[:knots], volumes[:knots],
                                               areas[:knots], x[0] - x[4], x[8], x[9])
    spring_r, reservoir_r = circuit_air_masses(p[_REAR:_REAR + _F], heights[knots:],
                                               volumes[knots:], areas[knots:], x[2] - x[6],
                                               x[10], x[11])
    joined = p[INTERCONNECT_DIAMETER] > 0.0
    if kind == INVARIANT_CHAMBER_MASSES:
        if joined:
            out[0] = spring_f + spring_r
            out[1] = reservoir_f
            out[2] = reservoir_r
            return 3
        out[0] = spring_f
        out[1] = reservoir_f
        out[2] = spring_r
        out[3] = reservoir_r
        return 4
    if joined:
        out[0] = spring_f + reservoir_f + spring_r + reservoir_r
        return 1
    out[0] = spring_f + reservoir_f
    out[1] = spring_r + reservoir_r
    return 2


@njit(cache=True, inline="always")
def halfcar_response(k, y, inputs, p):
    """Value of response k (:data:`RESPONSES`) at state y.

    The accelerations' entries give their time integral (a velocity): the
    engines multiply its Fourier coefficient by i 2 pi f.
    """
    a = p[FRONT_DISTANCE]
    b = p[REAR_DISTANCE]
    length = a + b
    if k == 0:
        return (b * y[0] + a * y[2]) / length
    if k == 1:
        return (y[0] - y[2]) / length
    if k == 2:
        return y[0]
    if k == 3:
        return y[2]
    if k == 4:
        return y[0] - y[4]
    if k == 5:
        return y[2] - y[6]
    if k == 6:
        return (p[L.TYRE_STIFFNESS] * (inputs[0] - y[4])
                + p[L.TYRE_DAMPING] * (inputs[1] - y[5]))
    if k == 7:
        return (p[_REAR + L.TYRE_STIFFNESS] * (inputs[2] - y[6])
                + p[_REAR + L.TYRE_DAMPING] * (inputs[3] - y[7]))
    if k == 8:
        return (b * y[1] + a * y[3]) / length + p[SEAT_POSITION] * (y[1] - y[3]) / length
    if k == 9:
        return (y[1] - y[3]) / length
    return (b * y[1] + a * y[3]) / length
