"""The suspension element between sprung mass and its lower end.

Spring k, damper c and the air spring with its reservoir and valve, as a
function of the relative motion ``h - h_e = z - z_l``. Both quarter-car
models compose it (docs/model.md sections 1-4).
"""

from __future__ import annotations

import math

from numba import njit

from airsusp.errors import STATUS_AREA, STATUS_OK, STATUS_PRESSURE, STATUS_TABLE, STATUS_VOLUME
from airsusp.models import layout as L
from airsusp.physics.force import air_spring_force_gauge, air_spring_force_paper
from airsusp.physics.gas import pressure_rates
from airsusp.physics.geometry import interpolate_geometry
from airsusp.physics.orifice import orifice_mass_flow_from_logs

__all__ = ["suspension_element"]


# Inlined into its callers: the arrays it takes are then not reference-counted
# at every call (measured: the engine's derivative 236 -> 195 ns).
@njit(cache=True, inline="always")
def suspension_element(relative_displacement: float, relative_velocity: float,
                       spring_pressure: float, reservoir_pressure: float,
                       valve_diameter: float, p, heights, volumes, areas, extrapolate):
    """Force of the suspension on the sprung mass and the two pressure rates.

    docs/model.md section 1-4::

        h    = h_e + (z - z_l)                              air-spring height
        F    = -k (z - z_l) - c (z' - z_l') + F_sp           (2), (4), sign corrected
        V'   = (dV/dh) h'                                   (18)
        m'   = orifice flow into the spring                 (22), (23)
        P_sp', P_r'                                         (14), (19), corrected

    The three powers of (22), (14) and (19) are exponentials of the two
    logarithms ``ln(P_sp/P_sp,e)`` and ``ln(P_r/P_sp,e)``, taken once here
    (none with a closed valve): ``(P_d/P_u)^(1/gamma)`` from their
    difference, ``(P/P_sp,e)^((n-1)/n)`` from each.

    Parameters
    ----------
    relative_displacement : float
        z - z_l [m] (deflection from design height, positive extension).
    relative_velocity : float
        z' - z_l' [m/s].
    spring_pressure, reservoir_pressure : float
        P_sp, P_r [Pa], absolute.
    valve_diameter : float
        Orifice diameter now [m].
    p : ndarray
        Packed parameters (:mod:`airsusp.models.layout`).
    heights, volumes, areas : ndarray
        Geometry knot tables [m], [m^3], [m^2].
    extrapolate : bool
        Whether the geometry extends beyond its table.

    Returns
    -------
    force : float
        Force on the sprung mass, up positive [N].
    spring_pressure_rate : float
        dP_sp/dt [Pa/s].
    reservoir_pressure_rate : float
        dP_r/dt [Pa/s].
    status : int
        0, or the code of the physical-range violation.
    """
    force = -p[L.SPRING_STIFFNESS] * relative_displacement - p[L.DAMPING] * relative_velocity
    if p[L.AIR_SPRING_ON] == 0.0:
        return force, 0.0, 0.0, STATUS_OK
    height = p[L.DESIGN_HEIGHT] + relative_displacement
    volume, volume_slope, area, inside = interpolate_geometry(height, heights, volumes, areas,
                                                              extrapolate)
    if not inside:
        return force, 0.0, 0.0, STATUS_TABLE
    if not volume > 0.0:
        return force, 0.0, 0.0, STATUS_VOLUME
    if not area > 0.0:
        return force, 0.0, 0.0, STATUS_AREA
    if not (spring_pressure > 0.0 and reservoir_pressure > 0.0):
        return force, 0.0, 0.0, STATUS_PRESSURE
    equilibrium_pressure = p[L.PRESSURE]
    n = p[L.POLYTROPIC_INDEX]
    gas_constant = p[L.GAS_CONSTANT]
    temperature = p[L.TEMPERATURE]
    if valve_diameter > 0.0:
        # ln(P / P_sp,e) of both chambers, taken once: the orifice's pressure
        # ratio and the gas's two powers are exponentials of them.
        spring_log_ratio = math.log(spring_pressure / equilibrium_pressure)
        reservoir_log_ratio = math.log(reservoir_pressure / equilibrium_pressure)
    else:
        spring_log_ratio = 0.0  # closed valve: no flow, not read
        reservoir_log_ratio = 0.0
    mass_flow = orifice_mass_flow_from_logs(spring_pressure, reservoir_pressure,
                                            spring_log_ratio, reservoir_log_ratio,
                                            valve_diameter, p[L.DISCHARGE_COEFFICIENT],
                                            gas_constant, temperature, p[L.ORIFICE_EPS])
    d_spring, d_reservoir = pressure_rates(spring_pressure, volume,
                                           volume_slope * relative_velocity, reservoir_pressure,
                                           p[L.RESERVOIR_VOLUME], mass_flow,
                                           equilibrium_pressure, n, gas_constant, temperature,
                                           spring_log_ratio, reservoir_log_ratio)
    if p[L.FORCE_LAW] == 0.0:
        force += air_spring_force_paper(spring_pressure, equilibrium_pressure, area)
    else:
        force += air_spring_force_gauge(spring_pressure, equilibrium_pressure, area,
                                        p[L.EQUILIBRIUM_AREA], p[L.ATMOSPHERIC])
    if not (math.isfinite(force) and math.isfinite(d_spring) and math.isfinite(d_reservoir)):
        return force, d_spring, d_reservoir, 4
    return force, d_spring, d_reservoir, STATUS_OK
