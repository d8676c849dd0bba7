"""Up-front size checks: refuse a request that cannot fit before allocating it.

``tf --points 1e12``, ``simulate --duration 1e9`` or a study with a billion
frequencies would otherwise die in a ``MemoryError`` traceback (or swap for
minutes). Every entry point that sizes an array from user input calls
:func:`check_size` first; the error names the option, the count and the
memory it would need.
"""

from __future__ import annotations

import math
import os

from airsusp.errors import ParameterError

__all__ = ["MAX_RUNS", "RUN_BYTES", "RUN_SECONDS", "SAMPLE_BYTES", "available_memory",
           "check_frequencies", "check_run_count", "check_samples", "check_size",
           "format_bytes"]


def available_memory() -> int:
    """Memory a new allocation can take [bytes]: MemAvailable, else physical memory."""
    try:
        with open("/proc/meminfo", encoding="ascii") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 8 * 1024**3


def format_bytes(count: float) -> str:
    """``1.5 GB`` style text of a byte count."""
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if abs(count) < 1000 or unit == "PB":
            return f"{count:.3g} {unit}"
        count /= 1000
    return f"{count:.3g} PB"  # pragma: no cover


def check_size(name: str, value: object, count: float, bytes_per_item: float,
               what: str) -> int:
    """Refuse ``count`` items if they cannot fit in the memory available.

    Parameters
    ----------
    name : str
        The option or parameter that set the size (``points``, ``duration``).
    value : object
        Its value as given.
    count : float
        Number of items the request makes [-].
    bytes_per_item : float
        Memory each item takes [bytes].
    what : str
        What an item is, plural (``"frequencies"``, ``"samples"``).

    Returns
    -------
    int
        ``count`` as an integer.

    Raises
    ------
    ParameterError
        If ``count`` is not finite or ``count * bytes_per_item`` exceeds half
        the memory available.
    """
    limit = available_memory() // 2
    needed = count * bytes_per_item
    if not math.isfinite(needed) or needed > limit:
        most = int(limit // bytes_per_item)
        raise ParameterError(name, value, f"a size that fits in memory: {count:.3g} {what} "
                             f"would need {format_bytes(needed)}, half the memory available "
                             f"is {format_bytes(limit)} (at most about {most:.3g} {what})")
    return int(count)


#: Memory of one output sample of a time history [bytes]: the time, the
#: states, the inputs and the valve diameter, twice over (the result and its
#: Dataset / CSV copy).
SAMPLE_BYTES = 256


def check_samples(duration: float, sample_rate: float, bytes_per_sample: float = SAMPLE_BYTES
                  ) -> int:
    """Refuse a time grid ``duration * sample_rate`` that cannot fit in memory.

    Parameters
    ----------
    duration : float
        Time span [s].
    sample_rate : float
        Samples per second [Hz].
    bytes_per_sample : float
        Memory per sample [bytes].

    Returns
    -------
    int
        The number of samples.
    """
    count = float(duration) * float(sample_rate) + 1.0
    return check_size("duration x sample_rate", f"{duration:g} s x {sample_rate:g} Hz", count,
                      bytes_per_sample, "samples")


#: Memory one steady-state run (one frequency of one curve) holds until the
#: results are written [bytes]: its case, its record in the batch, its H,
#: period multiple and switch counts, and its share of the Dataset. Measured:
#: 3.5 kB per run (tracemalloc peak of ``run_studies``, fig5_damping at 200
#: points, 804 runs, batch engine).
RUN_BYTES = 4096


def check_frequencies(name: str, value: object, count: float, curves: int = 1) -> int:
    """Refuse a frequency grid of ``count`` points (times ``curves``) that cannot fit.

    Parameters
    ----------
    name : str
        The option or key that set the count (``points``, ``frequency.points``).
    value : object
        Its value as given.
    count : float
        Frequencies per curve [-].
    curves : int
        Curves sharing the grid [-].

    Returns
    -------
    int
        ``count`` as an integer.
    """
    check_size(name, value, float(count) * curves, RUN_BYTES, "runs")
    return int(count)


#: Default most steady-state runs one command starts (``--max-runs``).
MAX_RUNS = 1_000_000

#: CPU time of one steady-state run on the batch engine [s], rounded up:
#: ``reproduce``'s 2582 runs take 3.9-6 s of batch time on two cores
#: (docs/performance.md), and fig5_damping at 200 points took 6.6 ms of CPU
#: per run on a loaded machine.
RUN_SECONDS = 5e-3


def check_run_count(runs: int, limit: int = MAX_RUNS, option: str = "--max-runs") -> int:
    """Refuse more than ``limit`` runs, with the count, the time and the memory they need.

    Parameters
    ----------
    runs : int
        Steady-state runs the command would start [-].
    limit : int
        Most runs allowed [-].
    option : str
        The option that raises the limit, for the message.

    Returns
    -------
    int
        ``runs``.
    """
    if runs > limit:
        hours = runs * RUN_SECONDS / 3600.0
        raise ParameterError("runs", runs,
                             f"<= {option} = {limit} (these studies need {runs:,} runs: about "
                             f"{hours:.3g} h of CPU and {format_bytes(runs * RUN_BYTES)} of "
                             f"memory; shrink the grid or raise {option})")
    check_size("runs", runs, runs, RUN_BYTES, "runs")
    return runs
