"""Pure physics functions, SI units, each citing its equation.

Every function here is compiled with numba (``njit``) so that the scipy
reference path and the compiled batch engine call the very same code.
Each is callable from Python with scalar arguments. The one exception,
:mod:`airsusp.physics.dissipation` (the orifice's throttling power), is
numpy on sampled states: a model's conduit power and the comfort measures
compute it after a run.
"""

from airsusp.physics.constants import (
    ATMOSPHERIC_PRESSURE,
    GAS_CONSTANT_AIR,
    ORIFICE_GAMMA,
    critical_pressure_ratio,
)
from airsusp.physics.force import air_spring_force_gauge, air_spring_force_paper
from airsusp.physics.gas import air_mass, reservoir_pressure_rate, spring_pressure_rate
from airsusp.physics.geometry import interpolate_geometry
from airsusp.physics.orifice import orifice_mass_flow, orifice_mass_flow_exact

__all__ = [
    "ATMOSPHERIC_PRESSURE",
    "GAS_CONSTANT_AIR",
    "ORIFICE_GAMMA",
    "critical_pressure_ratio",
    "air_mass",
    "air_spring_force_gauge",
    "air_spring_force_paper",
    "interpolate_geometry",
    "orifice_mass_flow",
    "orifice_mass_flow_exact",
    "reservoir_pressure_rate",
    "spring_pressure_rate",
]
