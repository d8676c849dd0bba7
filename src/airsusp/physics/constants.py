"""Physical constants used by the model (docs/model.md section 2 and 4)."""

from __future__ import annotations

__all__ = [
    "ATMOSPHERIC_PRESSURE",
    "GAS_CONSTANT_AIR",
    "ORIFICE_GAMMA",
    "STANDARD_GRAVITY",
    "critical_pressure_ratio",
]

#: Specific gas constant of air, R [J/(kg K)] (paper, below Eq. (10)).
GAS_CONSTANT_AIR = 287.06

#: Standard atmospheric pressure, P_atm [Pa] (docs/model.md section 1, gauge force law).
ATMOSPHERIC_PRESSURE = 101325.0

#: Standard acceleration of gravity g_n [m/s^2] (3rd CGPM, 1901): the weight m g.
STANDARD_GRAVITY = 9.80665

#: Ratio of specific heats used for the orifice flow, gamma [-].
#: The flow through an orifice is fast and isentropic, so it uses 1.4 whatever
#: the chamber process index n (docs/model.md section 4).
ORIFICE_GAMMA = 1.4


def critical_pressure_ratio(gamma: float = ORIFICE_GAMMA) -> float:
    """Critical (choking) pressure ratio r_c = (2/(gamma+1))^(gamma/(gamma-1)) [-].

    Correction of the paper (docs/model.md section 4): the paper prints 0.518; for
    gamma = 1.4 the value is 0.5283, which makes the mass flow continuous.

    Parameters
    ----------
    gamma : float
        Ratio of specific heats [-], > 1.

    Returns
    -------
    float
        Critical downstream/upstream pressure ratio [-].
    """
    return (2.0 / (gamma + 1.0)) ** (gamma / (gamma - 1.0))
