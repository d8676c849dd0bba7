"""The first orbit of a branch of an airsusp case: a steady-state run, then shooting."""

from __future__ import annotations

import numpy as np

from airsusp.analysis.floquet import PeriodicOrbit, shoot
from airsusp.analysis.periodic_system import CaseSystem
from airsusp.analysis.steady_orbits import decide_period_multiples
from airsusp.engine import dispatch
from airsusp.errors import ParameterError

__all__ = ["start_orbit"]


def start_orbit(system: CaseSystem, value: float, periods: int | None = None,
                engine: str = "batch") -> PeriodicOrbit:
    """The period-k orbit at a parameter value, from the steady state of a run from rest.

    The case at ``value`` is run to its steady state (the steady-state
    engine matching ``engine``; its period multiple decided by orbit
    stability, :func:`~airsusp.analysis.steady_orbits.decide_period_multiples`); the
    orbit is then shot for from its final state, with ``periods`` (default
    the steady state's period multiple, 1 if not periodic: the unstable
    forced orbit).

    Parameters
    ----------
    system : CaseSystem
        The case as a periodic system [-].
    value : float
        Parameter value [unit of the parameter].
    periods : int, optional
        k [-].
    engine : str
        ``batch`` or ``reference``.

    Returns
    -------
    PeriodicOrbit
        Converged (ParameterError naming ``start`` otherwise).
    """
    case = system.case_at(value)
    steady_engine = "reference" if engine == "reference" else "batch"
    states = dispatch.run_steady_states([case], None, steady_engine)
    state = decide_period_multiples([case], states, steady_engine)[0]
    k = periods or state.period_multiple or 1
    start = np.asarray(state.final_state, dtype=float)
    if start.size != len(system.state_names):
        full = system.equilibrium(value)
        full[:start.size] = start[:full.size]
        start = full
    orbit = shoot(system, start, k, value)
    if not orbit.converged:
        raise ParameterError("start", value, f"a value where shooting finds a period-{k} "
                             f"orbit (residual {orbit.residual:.2g} after "
                             f"{orbit.iterations} Newton iterations)")
    return orbit
