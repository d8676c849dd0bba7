"""Power dissipated by the throttling flow through the valve orifice.

Air crossing the orifice from the higher pressure P_u to the lower P_d is
throttled: adiabatic, no work, so (ideal gas) its enthalpy and temperature
are the same on both sides while its entropy rises by ``R ln(P_u / P_d)``
per kilogram. By the Gouy-Stodola theorem the work lost, with the
surroundings at T_e, is T_e times the entropy generated::

    P_orifice(t) = |m_dot| R T_e ln(P_u / P_d)        [W]

with ``m_dot`` the orifice mass flow of the model (docs/model.md section 4,
Eqs. (22), (23) corrected), R the specific gas constant and T_e the
equilibrium temperature the flow law uses. It is >= 0, zero with the valve
closed or the pressures equal, and for a small pressure drop it is the
hydraulic ``Q dP`` with ``Q = m_dot / rho_u`` the volume flow
(``ln(P_u/P_d) = dP/P_u + O(dP^2)``, ``rho_u = P_u / (R T_e)``). This is the
power the valve turns into heat: the damping a semi-active law buys with it.

References
----------
A. Bejan, Advanced Engineering Thermodynamics, 4th ed., Wiley, 2016,
ch. 3 (entropy generation, lost work: the Gouy-Stodola theorem).
"""

from __future__ import annotations

import numpy as np

__all__ = ["throttling_power"]


def throttling_power(mass_flow, spring_pressure, reservoir_pressure, gas_constant: float,
                     temperature: float) -> np.ndarray:
    """Power dissipated by the orifice flow, ``|m_dot| R T_e ln(P_u/P_d)`` [W] ([9.5]).

    Parameters
    ----------
    mass_flow : float or array
        Orifice mass flow [kg/s] (either sign).
    spring_pressure : float or array
        Absolute air-spring pressure P_sp [Pa], > 0.
    reservoir_pressure : float or array
        Absolute reservoir pressure P_r [Pa], > 0.
    gas_constant : float
        Specific gas constant R [J/(kg K)].
    temperature : float
        Equilibrium temperature T_e [K].

    Returns
    -------
    ndarray
        Dissipated power [W], >= 0.

    Notes
    -----
    ``P_u = max(P_sp, P_r)``, ``P_d = min(P_sp, P_r)``; module docstring for
    the derivation.
    """
    flow = np.abs(np.asarray(mass_flow, dtype=float))
    p_sp = np.asarray(spring_pressure, dtype=float)
    p_r = np.asarray(reservoir_pressure, dtype=float)
    ratio = np.log(np.maximum(p_sp, p_r) / np.minimum(p_sp, p_r))
    return flow * float(gas_constant) * float(temperature) * ratio
