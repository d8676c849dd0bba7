"""Base and road inputs (docs/model.md section 5).

Contract of an excitation (what the engines need), numbered:

1. ``kind``: ``HARMONIC`` (a sum of sines) or ``SAMPLED`` (a table of
   displacement and velocity against time, interpolated by cubic Hermite
   segments: displacement and velocity continuous, the velocity the exact
   derivative of the displacement; docs/roads-and-comfort.md).
2. ``arrays()``: three float arrays. Harmonic: amplitudes [m], frequencies
   [Hz], phases [rad] of ``z0 = sum a sin(2 pi f t + phi)``. Sampled: times
   [s], displacements [m], velocities [m/s].
3. ``period``: the common period [s] of a periodic input (None otherwise);
   steady state and DFTs use whole multiples of it.
4. ``lines``: frequencies [Hz] at which a transfer function is resolved.

Both engines evaluate inputs through :func:`excitation_input`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from airsusp.errors import ParameterError
from airsusp.physics.tables import segment_index

__all__ = [
    "HARMONIC",
    "SAMPLED",
    "Multisine",
    "Sampled",
    "Sine",
    "excitation_input",
    "highest_frequency",
    "knot_segment",
    "multisine_frequencies",
]

HARMONIC = 0
SAMPLED = 1


@njit(cache=True, inline="always")
def excitation_input(kind: int, time: float, first: np.ndarray, second: np.ndarray,
                     third: np.ndarray):
    """Input displacement [m] and velocity [m/s] at ``time`` [s].

    Harmonic (docs/model.md section 5)::

        z0  = sum_i a_i sin(2 pi f_i t + phi_i)
        z0' = sum_i a_i 2 pi f_i cos(2 pi f_i t + phi_i)

    Sampled: the cubic Hermite interpolant of the tabulated displacement
    z_k and velocity v_k on each segment ``[t_k, t_k+1]`` (h = t_k+1 - t_k,
    s = (t - t_k) / h)::

        z0  = (2s^3 - 3s^2 + 1) z_k + (s^3 - 2s^2 + s) h v_k
              + (3s^2 - 2s^3) z_k+1 + (s^3 - s^2) h v_k+1
        z0' = d z0 / dt

    which passes through every knot with the tabulated velocity, so the
    input is continuously differentiable (only z0'' jumps at a knot) and
    its velocity is consistent with its displacement. Held at the end
    values outside the table.

    Parameters
    ----------
    kind : int
        ``HARMONIC`` (0) or ``SAMPLED`` (1).
    time : float
        Time t [s].
    first, second, third : ndarray
        Harmonic: amplitudes [m], frequencies [Hz], phases [rad].
        Sampled: times [s], displacements [m], velocities [m/s].

    Returns
    -------
    displacement : float
        z0(t) [m].
    velocity : float
        z0'(t) [m/s].
    """
    if kind == HARMONIC:
        displacement = 0.0
        velocity = 0.0
        for i in range(first.shape[0]):
            omega = 2.0 * math.pi * second[i]
            angle = omega * time + third[i]
            displacement += first[i] * math.sin(angle)
            velocity += first[i] * omega * math.cos(angle)
        return displacement, velocity
    count = first.shape[0]
    if time <= first[0]:
        return second[0], third[0]
    if time >= first[count - 1]:
        return second[count - 1], third[count - 1]
    lo = knot_segment(first, time)
    h = first[lo + 1] - first[lo]
    s = (time - first[lo]) / h
    s2 = s * s
    z0, z1 = second[lo], second[lo + 1]
    v0, v1 = third[lo], third[lo + 1]
    displacement = (z0 + s2 * (2.0 * s - 3.0) * (z0 - z1)
                    + h * s * (1.0 - s) * ((1.0 - s) * v0 - s * v1))
    velocity = (6.0 * s * (s - 1.0) * (z0 - z1) / h
                + (1.0 - s) * (1.0 - 3.0 * s) * v0 + s * (3.0 * s - 2.0) * v1)
    return displacement, velocity


@njit(cache=True, inline="always")
def knot_segment(knots: np.ndarray, x: float) -> int:
    """Index ``i`` with ``knots[i] <= x < knots[i+1]`` for x inside the table.

    O(1) on an evenly spaced table (the index is guessed from the spacing
    and checked); bisection (:func:`~airsusp.physics.tables.segment_index`)
    otherwise.

    Parameters
    ----------
    knots : ndarray
        Strictly increasing knot times [s], at least two.
    x : float
        Time looked up, ``knots[0] < x < knots[-1]`` [s].

    Returns
    -------
    int
        Segment index [-].
    """
    last = knots.shape[0] - 1
    i = int((x - knots[0]) / (knots[last] - knots[0]) * last)
    i = min(max(i, 0), last - 1)
    if knots[i] <= x:
        if x < knots[i + 1]:
            return i
        if i + 2 <= last and x < knots[i + 2]:
            return i + 1
    elif i > 0 and knots[i - 1] <= x:
        return i - 1
    return segment_index(knots, x)


def _positive(name: str, value: float) -> float:
    if isinstance(value, bool | str | bytes):  # True is not 1 m, "0.012" is not a number
        raise ParameterError(name, value, "a finite number > 0 (not a boolean or a string)")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, value, "a finite number > 0") from None
    if not math.isfinite(number) or number <= 0:
        raise ParameterError(name, value, "a finite number > 0")
    return number


@dataclass(frozen=True)
class Sine:
    """Single-sine base motion ``z0 = amplitude sin(2 pi frequency t + phase)``.

    Attributes
    ----------
    frequency : float
        Excitation frequency f [Hz], > 0.
    amplitude : float
        Displacement amplitude a [m], > 0. Default 0.012 (the paper's).
    phase : float
        Phase [rad].
    """

    frequency: float
    amplitude: float = 0.012
    phase: float = 0.0

    kind = HARMONIC

    def __post_init__(self) -> None:
        object.__setattr__(self, "frequency", _positive("frequency", self.frequency))
        object.__setattr__(self, "amplitude", _positive("amplitude", self.amplitude))

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Amplitudes [m], frequencies [Hz], phases [rad]."""
        return (np.array([self.amplitude]), np.array([self.frequency]), np.array([self.phase]))

    @property
    def period(self) -> float:
        """1 / frequency [s]."""
        return 1.0 / self.frequency

    @property
    def lines(self) -> np.ndarray:
        """The excitation frequency [Hz]."""
        return np.array([self.frequency])


def multisine_frequencies(f_min: float = 0.5, f_max: float = 30.0, count: int = 10,
                          resolution: float = 0.1) -> np.ndarray:
    """Log-spaced frequencies rounded onto a grid of ``resolution`` [Hz].

    Rounding onto a common grid makes one window of ``1/resolution`` seconds
    hold whole periods of every line (docs/model.md section 5). Lines that round
    onto the same grid point are pushed one grid step apart.

    Parameters
    ----------
    f_min, f_max : float
        Lowest and highest line before rounding [Hz].
    count : int
        Number of lines [-].
    resolution : float
        Frequency grid [Hz].

    Returns
    -------
    ndarray
        Line frequencies [Hz], strictly increasing.
    """
    f_min = _positive("f_min", f_min)
    f_max = _positive("f_max", f_max)
    resolution = _positive("resolution", resolution)
    if f_max <= f_min:
        raise ParameterError("f_max", f_max, f"> f_min = {f_min} [Hz]")
    if int(count) < 1:
        raise ParameterError("count", count, ">= 1")
    raw = np.geomspace(f_min, f_max, int(count))
    steps = np.maximum(np.round(raw / resolution), 1).astype(int)
    for i in range(1, steps.size):
        steps[i] = max(steps[i], steps[i - 1] + 1)
    return steps * resolution


@dataclass(frozen=True)
class Multisine:
    """The paper's poly-harmonic base motion (docs/model.md section 5).

    ``z0 = sum_i amplitude sin(2 pi f_i t + phi_i)`` with ten lines log-spaced
    from 0.5 to 30 Hz, rounded onto a ``resolution`` grid so that one window
    of ``1/resolution`` s holds whole periods of all of them.

    Attributes
    ----------
    amplitude : float
        Amplitude of each line [m], > 0. Default 0.012.
    f_min, f_max : float
        Lowest and highest line [Hz].
    count : int
        Number of lines [-].
    resolution : float
        Frequency grid [Hz]; the window is 1/resolution [s].
    phases : str
        ``"zero"`` (default), ``"schroeder"`` or ``"random"``. For the
        paper's ten sparse log-spaced lines the sine-phase (zero) multisine has
        the lowest peak (0.081 m against 0.091 m for Schroeder's phases and
        0.091 m on average for random ones, with 0.012 m per line): Schroeder's
        rule lowers the crest factor of dense harmonic combs, not of these.
    seed : int
        Seed of the random phases.
    """

    amplitude: float = 0.012
    f_min: float = 0.5
    f_max: float = 30.0
    count: int = 10
    resolution: float = 0.1
    phases: str = "zero"
    seed: int = 0
    frequencies: tuple[float, ...] = field(init=False, default=())

    kind = HARMONIC

    def __post_init__(self) -> None:
        object.__setattr__(self, "amplitude", _positive("amplitude", self.amplitude))
        if self.phases not in ("schroeder", "zero", "random"):
            raise ParameterError("phases", self.phases, "'schroeder', 'zero' or 'random'")
        lines = multisine_frequencies(self.f_min, self.f_max, self.count, self.resolution)
        object.__setattr__(self, "frequencies", tuple(float(f) for f in lines))

    def phase_values(self) -> np.ndarray:
        """Phases phi_i [rad]: Schroeder phi_i = -pi i (i-1) / N, zero, or seeded random."""
        n = len(self.frequencies)
        if self.phases == "zero":
            return np.zeros(n)
        if self.phases == "random":
            return np.random.default_rng(self.seed).uniform(0.0, 2.0 * np.pi, n)
        i = np.arange(1, n + 1)
        return -np.pi * i * (i - 1) / n

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Amplitudes [m], frequencies [Hz], phases [rad]."""
        lines = np.asarray(self.frequencies)
        return (np.full(lines.size, self.amplitude), lines, self.phase_values())

    @property
    def period(self) -> float:
        """Window length 1/resolution [s] (whole periods of every line)."""
        return 1.0 / self.resolution

    @property
    def lines(self) -> np.ndarray:
        """The line frequencies [Hz]."""
        return np.asarray(self.frequencies)


@dataclass(frozen=True)
class Sampled:
    """A tabulated input: displacement and velocity against time (roads, bumps).

    Attributes
    ----------
    time : ndarray
        Strictly increasing times [s].
    displacement : ndarray
        Input displacement at those times [m].
    velocity : ndarray
        Input velocity at those times [m/s].
    highest_frequency : float, optional
        Highest frequency the signal holds [Hz] (a road: speed times its
        highest spatial frequency), when known; the entry points then refuse
        an output sample rate below twice it.
    """

    time: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    highest_frequency: float | None = None

    kind = SAMPLED
    period = None
    lines = np.array([])

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Times [s], displacements [m], velocities [m/s]."""
        return (np.asarray(self.time, dtype=float), np.asarray(self.displacement, dtype=float),
                np.asarray(self.velocity, dtype=float))


def highest_frequency(excitation) -> float | None:
    """Highest frequency an excitation holds [Hz], None if it is not known.

    Harmonic inputs: their highest line; a sampled input: its
    ``highest_frequency`` (a road sets it), else None.

    Parameters
    ----------
    excitation : Sine, Multisine or Sampled
        The input (displacement [m]).

    Returns
    -------
    float or None
        The frequency [Hz].
    """
    if int(excitation.kind) == HARMONIC:
        return float(np.max(excitation.arrays()[1]))
    value = getattr(excitation, "highest_frequency", None)
    return None if value is None else float(value)
