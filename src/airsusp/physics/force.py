"""Air-spring force on the sprung mass (docs/model.md section 1, Eq. (1) in [1]).

References
----------
[1] Khettou et al. (2015), DOI 10.5937/vojtehg63-7744
"""

from __future__ import annotations

from numba import njit

__all__ = ["air_spring_force_gauge", "air_spring_force_paper"]


@njit(cache=True)
def air_spring_force_paper(spring_pressure: float, equilibrium_pressure: float,
                           effective_area: float) -> float:
    """Dynamic air-spring force, the paper's law [N], positive pushing the mass up.

    Eq. (1) in [1]::

        F_sp = (P_sp - P_sp,e) * A_eff(h)

    It enters the equation of motion with a ``+`` sign (docs/model.md section 1
    corrects the paper's ``-F_sp`` in (2), (4)).

    Parameters
    ----------
    spring_pressure : float
        Absolute air-spring pressure P_sp [Pa].
    equilibrium_pressure : float
        Static absolute pressure P_sp,e [Pa].
    effective_area : float
        Effective area A_eff(h) [m^2].

    Returns
    -------
    float
        Force on the sprung mass [N].
    """
    return (spring_pressure - equilibrium_pressure) * effective_area


@njit(cache=True)
def air_spring_force_gauge(spring_pressure: float, equilibrium_pressure: float,
                           effective_area: float, equilibrium_area: float,
                           atmospheric_pressure: float) -> float:
    """Dynamic air-spring force from the gauge pressure [N] (docs/model.md section 1).

    ::

        F_sp = (P_sp - P_atm) * A_eff(h) - (P_sp,e - P_atm) * A_eff(h_e)

    Unlike Eq. (1) it keeps the effective-area stiffness term
    ``(P_sp,e - P_atm) dA_eff/dh``; it is zero at equilibrium.

    Parameters
    ----------
    spring_pressure : float
        Absolute air-spring pressure P_sp [Pa].
    equilibrium_pressure : float
        Static absolute pressure P_sp,e [Pa].
    effective_area : float
        Effective area A_eff(h) [m^2].
    equilibrium_area : float
        Effective area at design height A_eff(h_e) [m^2].
    atmospheric_pressure : float
        Ambient pressure P_atm [Pa].

    Returns
    -------
    float
        Force on the sprung mass [N].
    """
    return ((spring_pressure - atmospheric_pressure) * effective_area
            - (equilibrium_pressure - atmospheric_pressure) * equilibrium_area)
