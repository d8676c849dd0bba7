"""Time histories of many runs (the contract the road studies build on).

:func:`simulate_many` integrates a list of cases over ``[0, duration]`` and
yields each run's :class:`~airsusp.result.SimulationResult` (or the
:class:`~airsusp.errors.PhysicalRangeError` that stopped it), in case
order, so that a caller can reduce each history to its metrics and drop it
(memory stays bounded by the block size, not by the run count).

This first implementation runs the scipy reference engine one case at a
time; the compiled engine replaces it behind the same signature.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence

from airsusp.engine.cases import Case
from airsusp.errors import ParameterError, PhysicalRangeError
from airsusp.result import SimulationResult

__all__ = ["simulate_many"]

#: Engines that integrate time histories.
TIME_ENGINES = ("batch", "reference")


def simulate_many(cases: Sequence[Case], duration: float, sample_rate: float = 1000.0, *,
                  engine: str = "batch", rtol: float = 1e-9,
                  progress: Callable[[int], None] | None = None,
                  ) -> Iterator[tuple[int, SimulationResult | PhysicalRangeError]]:
    """Time histories of many cases, yielded one by one in case order.

    Parameters
    ----------
    cases : sequence of Case
        Runs (any excitation).
    duration : float
        Simulated time of each run [s], > 0.
    sample_rate : float
        Output samples per second [Hz], > 0.
    engine : str
        ``batch`` (compiled) or ``reference`` (scipy).
    rtol : float
        Relative tolerance of the reference engine [-].
    progress : callable, optional
        Called with the number of runs finished since its last call.

    Yields
    ------
    (int, SimulationResult or PhysicalRangeError)
        The case's index and its result, or the error that stopped it.
    """
    if engine not in TIME_ENGINES:
        raise ParameterError("engine", engine, "one of " + ", ".join(TIME_ENGINES))
    from airsusp.engine.reference import simulate_reference

    for index, case in enumerate(cases):
        try:
            result: SimulationResult | PhysicalRangeError = simulate_reference(
                case, duration, sample_rate, rtol)
        except PhysicalRangeError as exc:
            result = exc
        if progress is not None:
            progress(1)
        yield index, result
