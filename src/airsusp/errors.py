"""Exceptions raised by airsusp.

Two kinds of failure matter to a user:

* :class:`ParameterError` - an input is invalid. The message names the
  parameter, the value given and the allowed range.
* :class:`PhysicalRangeError` - a simulation left the physical range
  (volume, area or pressure <= 0, or a non-finite state). The message names
  the time and the state at which it happened.

A legal value that is probably a mistake (``pressure = 6e6``, a 0.8 m
valve) is not an error: it gives an :class:`ImplausibleParameterWarning`
(:mod:`airsusp.plausibility`).
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = ["AirsuspError", "ArgumentTypeError", "ChatteringError", "ImplausibleParameterWarning",
           "MissingExtraError", "ParameterError", "PhysicalRangeError", "did_you_mean",
           "require_type", "unknown_name"]


class AirsuspError(Exception):
    """Base class of every error airsusp raises on purpose."""


class ParameterError(AirsuspError, ValueError):
    """An input value is outside its allowed range.

    Parameters
    ----------
    name : str
        Parameter name as the user spells it (CLI / TOML name).
    value : object
        The offending value.
    allowed : str
        Human-readable allowed range, e.g. ``"> 0 [kg]"``.
    """

    def __init__(self, name: str, value: object, allowed: str) -> None:
        self.name = name
        self.value = value
        self.allowed = allowed
        super().__init__(f"invalid {name} = {value!r}: allowed {allowed}")


class ImplausibleParameterWarning(UserWarning):
    """A legal parameter value outside its typical range, most often a unit slip.

    Issued when a parameter set is built (:mod:`airsusp.plausibility`,
    docs/parameters.md "Typical ranges"); the message names the value in
    practical units, what it probably meant and the typical range. Silence
    it with ``warnings.simplefilter("ignore", ImplausibleParameterWarning)``.
    """


class ArgumentTypeError(ParameterError, TypeError):
    """An argument of the wrong type (``simulate(excitation=1.3)``), named at the entry point.

    Both a :class:`ParameterError` (same message: name, value, what is
    allowed) and a :class:`TypeError`.
    """


class MissingExtraError(ParameterError, ImportError):
    """An option that needs an optional extra whose packages are not installed.

    Both a :class:`ParameterError` (the command line: one line, exit 2) and
    an :class:`ImportError`. The message names the option, the missing
    packages and the command that installs them
    (``pip install 'airsusp[distributed]'``).

    Parameters
    ----------
    option : str
        The option as the user spells it (``--workers``, ``client``).
    missing : sequence of str
        The packages that did not import.
    extra : str
        The extra that installs them.
    """

    def __init__(self, option: str, missing: Iterable[str], extra: str = "distributed"
                 ) -> None:
        self.option = option
        self.missing = tuple(missing)
        self.extra = extra
        self.install = f"pip install 'airsusp[{extra}]'"
        ParameterError.__init__(self, option, None, self.install)
        packages = ", ".join(self.missing)
        self.args = (f"{option} needs the {extra} extra ({packages} not installed): "
                     f"{self.install}",)

    def __str__(self) -> str:
        return self.args[0]

    def __reduce__(self):
        return (type(self), (self.option, self.missing, self.extra))


def require_type(name: str, value: object, types: type | tuple[type, ...], allowed: str
                 ) -> None:
    """Raise :class:`ArgumentTypeError` naming ``name`` unless ``value`` is one of ``types``.

    Parameters
    ----------
    name : str
        The argument's name.
    value : object
        The value given.
    types : type or tuple of type
        Accepted types.
    allowed : str
        What is accepted, in words.
    """
    if not isinstance(value, types):
        raise ArgumentTypeError(name, value, f"{allowed} (got {type(value).__name__})")


def did_you_mean(name: str, known: Iterable[str]) -> str:
    """`` (did you mean 'mass'?)`` for the closest known name, or ``""`` if none is close."""
    close = difflib.get_close_matches(str(name), list(known), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def unknown_name(name: str, value: object, known: Iterable[str], where: str = ""
                 ) -> ParameterError:
    """The error for a misspelt or unknown parameter name, suggesting the closest one.

    Parameters
    ----------
    name : str
        The name as given.
    value : object
        The value given with it.
    known : iterable of str
        Every accepted name.
    where : str
        Where the name was read (a file, ``--set``), for the message.
    """
    known = list(known)
    hint = did_you_mean(name, known)
    place = f" in {where}" if where else ""
    listing = "" if hint else "; known: " + ", ".join(known)
    return ParameterError(name, value, f"a known parameter name{place}{hint}{listing}")


# Status codes returned by the compiled right-hand sides (0 = fine).
STATUS_OK = 0
STATUS_VOLUME = 1
STATUS_AREA = 2
STATUS_PRESSURE = 3
STATUS_NONFINITE = 4
STATUS_TABLE = 5
STATUS_MAX_STEPS = 6
STATUS_CHATTER = 7

STATUS_TEXT = {
    STATUS_OK: "ok",
    STATUS_VOLUME: "air-spring volume <= 0 (spring bottomed out)",
    STATUS_AREA: "effective area <= 0 (spring bottomed out)",
    STATUS_PRESSURE: "pressure <= 0",
    STATUS_NONFINITE: "non-finite state",
    STATUS_TABLE: "air-spring height outside the tabulated geometry",
    STATUS_MAX_STEPS: "step limit reached",
    STATUS_CHATTER: ("the valve chatters: the switching law slides along its switching "
                     "surface (switches without end at one instant); a real valve needs "
                     "valve_min_dwell > 0 or valve_delay > 0 here"),
}


class PhysicalRangeError(AirsuspError, RuntimeError):
    """A simulation left the physical range.

    Parameters
    ----------
    reason : str
        What went wrong (e.g. ``"pressure <= 0"``).
    time : float
        Simulation time at which it was detected [s].
    state : dict
        State at that time, by state name, SI units.
    """

    def __init__(self, reason: str, time: float, state: dict[str, float]) -> None:
        self.reason = reason
        self.time = time
        self.state = dict(state)
        state_text = ", ".join(f"{k}={v:.6g}" for k, v in self.state.items())
        super().__init__(f"simulation left the physical range at t = {time:.6g} s: "
                         f"{reason} ({state_text})")

    def __reduce__(self):
        # Picklable with its fields (a run's error crosses processes in dask).
        return (type(self), (self.reason, self.time, self.state))

    @classmethod
    def from_status(cls, status: int, time: float, state: dict[str, float]) -> PhysicalRangeError:
        """Build the error from a compiled right-hand side's status code."""
        if int(status) == STATUS_CHATTER:
            return ChatteringError(STATUS_TEXT[STATUS_CHATTER], time, state)
        return cls(STATUS_TEXT.get(int(status), f"status {status}"), time, state)


class ChatteringError(PhysicalRangeError):
    """An ideal on/off valve would switch without end at one instant (Zeno).

    A law whose switching factor has relative degree one (the body
    acceleration of ``add``: the valve state changes its rate at once) can
    slide along the switching surface, where every switch sends the state
    back across it. The engines detect ``CHATTER_COUNT`` consecutive
    switches less than ``CHATTER_GAP`` apart (:mod:`airsusp.control`) and
    stop with this error, naming the time and the state.
    """

    def __init__(self, reason: str, time: float, state: dict[str, float]) -> None:
        super().__init__(reason, time, state)
        state_text = ", ".join(f"{k}={v:.6g}" for k, v in self.state.items())
        self.args = (f"simulation stopped at t = {time:.6g} s: {reason} ({state_text})",)

    def __str__(self) -> str:
        return self.args[0]
