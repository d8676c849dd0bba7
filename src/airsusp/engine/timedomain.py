"""Time histories of many runs (the contract the road studies build on).

:func:`simulate_many` integrates a list of cases over ``[0, duration]`` and
yields each run's :class:`~airsusp.result.SimulationResult` (or the
:class:`~airsusp.errors.PhysicalRangeError` that stopped it), in case
order, so that a caller can reduce each history to its metrics and drop it
(memory stays bounded by the block size, not by the run count).

Engines: ``batch`` (default) integrates blocks of runs on the compiled
engine (:mod:`airsusp.engine.batch_time`, all cores, results independent of
the thread count); ``reference`` runs the scipy reference engine one case
at a time. :func:`check_time_options` is the entry points' validation of
duration, sample rate, tolerance and method against the excitation.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator

import numpy as np

from airsusp.engine.cases import Case
from airsusp.errors import ParameterError, PhysicalRangeError
from airsusp.excitation import HARMONIC, highest_frequency
from airsusp.result import SimulationResult

__all__ = ["MAX_INPUT_FREQUENCY", "MAX_SAMPLES", "TIME_ENGINES", "check_time_options",
           "simulate_many"]

#: Engines that integrate time histories.
TIME_ENGINES = ("batch", "reference")
#: scipy methods of the reference engine.
REFERENCE_METHODS = ("DOP853", "RK45", "RK23", "LSODA", "Radau", "BDF")
#: Highest harmonic input frequency accepted [Hz]: a hundred times the
#: wheel-hop mode (about 10 Hz); the lumped model (rigid masses, massless
#: spring and tyre, quasi-static orifice) describes nothing up there, and a
#: run would take ~20 steps per input cycle.
MAX_INPUT_FREQUENCY = 1000.0
#: Most output samples one run may hold (each sample stores every state).
MAX_SAMPLES = 20_000_000
#: Relative tolerance of the reference engine when none is given [-].
REFERENCE_RTOL = 1e-9


def check_time_options(excitation, duration: float, sample_rate: float,
                       rtol: float | None = None, method: str = "DOP853",
                       engine: str = "batch") -> None:
    """Refuse time-domain options the engines cannot honour (ParameterError).

    Parameters
    ----------
    excitation : Sine, Multisine or Sampled
        The input (displacement [m]).
    duration : float
        Simulated time [s], finite and > 0.
    sample_rate : float
        Output samples per second [Hz], finite, > 0, at least twice the
        excitation's highest frequency (when it is known) and at most
        :data:`MAX_SAMPLES` samples over the run.
    rtol : float, optional
        Relative tolerance [-], 1e-14 <= rtol < 1e-2 (None: the engine's default).
    method : str
        scipy method of the reference engine.
    engine : str
        ``batch`` or ``reference``.
    """
    if engine not in TIME_ENGINES:
        raise ParameterError("engine", engine, "one of " + ", ".join(TIME_ENGINES))
    if not _finite_positive(duration):
        raise ParameterError("duration", duration, "a finite duration > 0 [s]")
    if not _finite_positive(sample_rate):
        raise ParameterError("sample_rate", sample_rate, "a finite rate > 0 [Hz]")
    if rtol is not None and not (isinstance(rtol, int | float | np.floating)
                                 and math.isfinite(rtol) and 1e-14 <= rtol < 1e-2):
        raise ParameterError("rtol", rtol, "1e-14 <= rtol < 1e-2 [-]")
    if method not in REFERENCE_METHODS:
        raise ParameterError("method", method, "one of " + ", ".join(REFERENCE_METHODS))
    if duration * sample_rate > MAX_SAMPLES:
        raise ParameterError("sample_rate", sample_rate,
                             f"<= {MAX_SAMPLES:g} samples / duration = "
                             f"{MAX_SAMPLES / duration:g} [Hz]")
    highest = highest_frequency(excitation)
    if highest is None:
        return
    if int(excitation.kind) == HARMONIC and highest > MAX_INPUT_FREQUENCY:
        raise ParameterError("frequency", highest,
                             f"<= {MAX_INPUT_FREQUENCY:g} [Hz] (the lumped quarter-car model "
                             "holds far below it)")
    if sample_rate < 2.0 * highest:
        what = "input" if int(excitation.kind) == HARMONIC else "road"
        raise ParameterError("sample_rate", sample_rate,
                             f">= 2 x the highest {what} frequency = {2.0 * highest:g} [Hz]")


def _finite_positive(value) -> bool:
    try:
        return math.isfinite(float(value)) and float(value) > 0
    except (TypeError, ValueError):
        return False


def simulate_many(cases: Iterable[Case], duration: float, sample_rate: float = 1000.0, *,
                  engine: str = "batch", rtol: float | None = None,
                  progress: Callable[[int], None] | None = None,
                  block_size: int | None = None,
                  initial_states: Iterable[np.ndarray | None] | None = None,
                  method: str = "DOP853", step_to_kinks: bool | None = None,
                  ) -> Iterator[tuple[int, SimulationResult | PhysicalRangeError]]:
    """Time histories of many cases, yielded one by one in case order.

    Parameters
    ----------
    cases : iterable of Case
        Runs (any excitation, valve law and model). Consumed lazily, one
        block at a time (a generator keeps memory bounded for any count).
    duration : float
        Simulated time of each run [s], > 0.
    sample_rate : float
        Output samples per second [Hz], > 0.
    engine : str
        ``batch`` (compiled, default) or ``reference`` (scipy).
    rtol : float, optional
        Relative tolerance [-]; absolute tolerances are rtol times each
        state's scale. Default: the engine's (batch
        :data:`~airsusp.engine.batch_time.DEFAULT_RTOL`, reference 1e-9).
    progress : callable, optional
        Called with the number of runs finished since its last call.
    block_size : int, optional
        Runs per compiled kernel call (batch engine); default 8 per thread.
    initial_states : iterable of ndarray or None, optional
        Start state of each run (None: static equilibrium, Eq. (21)).
    method : str
        scipy method of the reference engine.
    step_to_kinks : bool, optional
        Batch engine: end each step at the next predicted kink of the flow
        (an open orifice's law, a continuous valve law's clip;
        :mod:`airsusp.engine.kinks`). Default
        :data:`~airsusp.engine.batch_time.DEFAULT_STEP_TO_KINKS`.

    Yields
    ------
    (int, SimulationResult or PhysicalRangeError)
        The case's index and its result, or the error that stopped it.
    """
    check_time_options(_Probe(), duration, sample_rate, rtol, method, engine)
    if engine == "batch":
        from airsusp.engine.batch_time import DEFAULT_RTOL, DEFAULT_STEP_TO_KINKS, simulate_blocks

        runs = simulate_blocks(_checked(cases, duration, sample_rate), duration, sample_rate,
                               DEFAULT_RTOL if rtol is None else float(rtol), block_size,
                               initial_states,
                               DEFAULT_STEP_TO_KINKS if step_to_kinks is None else step_to_kinks)
    else:
        runs = _reference_runs(_checked(cases, duration, sample_rate), duration, sample_rate,
                               REFERENCE_RTOL if rtol is None else float(rtol), method,
                               initial_states)
    for index, result in enumerate(runs):
        if progress is not None:
            progress(1)
        yield index, result


class _Probe:
    """An excitation of unknown frequency content (for the option checks alone)."""

    kind = 1
    highest_frequency = None


def _checked(cases: Iterable[Case], duration: float, sample_rate: float) -> Iterator[Case]:
    """The cases, each checked against the sample rate as it is taken."""
    for case in cases:
        check_time_options(case.excitation, duration, sample_rate)
        yield case


def _reference_runs(cases: Iterable[Case], duration: float, sample_rate: float, rtol: float,
                    method: str, initial_states) -> Iterator[SimulationResult
                                                           | PhysicalRangeError]:
    from airsusp.engine.reference import simulate_reference

    starts = iter(initial_states) if initial_states is not None else None
    for case in cases:
        start = next(starts) if starts is not None else None
        try:
            yield simulate_reference(case, duration, sample_rate, rtol, method, start)
        except PhysicalRangeError as exc:
            yield exc
