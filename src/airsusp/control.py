"""Semi-active valve laws (docs/model.md section 7, paper "Control strategy").

Contract of a valve law, numbered:

1. ``name``: the registry/CLI name.
2. ``code``: the integer the compiled engines dispatch on
   (:func:`switching_function`, :func:`commanded_diameter`).
3. ``switching``: whether the law switches (the engines then locate each
   switch instant as a root of the switching function and restart there).

On/off laws switch on the sign of a switching function ``s``; the valve
opening follows from the sign of ``s`` (the hybrid "mode", 1 when s > 0).
"""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from airsusp.errors import ParameterError

__all__ = [
    "ADD",
    "CHATTER_COUNT",
    "CHATTER_GAP",
    "CONTROLLERS",
    "DIRECT",
    "FIXED",
    "GROUNDHOOK",
    "GROUNDHOOK_CONTINUOUS",
    "HYBRID",
    "HYBRID_CONTINUOUS",
    "INVERTED",
    "SKYHOOK_CONTINUOUS",
    "ValveLaw",
    "commanded_diameter",
    "get_controller",
    "hysteresis_bands",
    "opening_fraction",
    "switching_factors",
    "switching_function",
    "tracked_factors",
]

#: Chattering test of both engines: this many consecutive switches, each
#: less than CHATTER_GAP [s] after the previous one, stop the run
#: (:class:`~airsusp.errors.ChatteringError`).
CHATTER_COUNT = 20
CHATTER_GAP = 1e-9

FIXED = 0
DIRECT = 1
INVERTED = 2
GROUNDHOOK = 3
HYBRID = 4
ADD = 5
SKYHOOK_CONTINUOUS = 6
GROUNDHOOK_CONTINUOUS = 7
HYBRID_CONTINUOUS = 8


@dataclass(frozen=True)
class ValveLaw:
    """A valve law: its name, engine code and description (see module contract).

    Attributes
    ----------
    name : str
        Registry/CLI name.
    code : int
        Engine code.
    switching : bool
        Whether the law has a switching function (its zeros are located).
    description : str
        One line: the rule.
    continuous : bool
        Whether the opening varies continuously between switches
        (:func:`opening_fraction`) instead of being on/off.
    uses_acceleration : bool
        Whether the switching function needs the body acceleration z''.
    """

    name: str
    code: int
    switching: bool
    description: str
    continuous: bool = False
    uses_acceleration: bool = False


_HYBRID_SOURCE = ("hybrid skyhook-groundhook (Goncalves & Ahmadian 2003): "
                  "(z'-z_l')(alpha z' - (1-alpha) z_l') > 0 -> valve_d_max, otherwise "
                  "valve_d_min; alpha = hybrid_weight")

CONTROLLERS: dict[str, ValveLaw] = {
    "fixed": ValveLaw("fixed", FIXED, False, "fixed orifice of diameter valve_diameter"),
    "direct": ValveLaw("direct", DIRECT, True,
                       "z'(z'-z0') > 0 -> valve_d_max, otherwise valve_d_min"),
    "inverted": ValveLaw("inverted", INVERTED, True,
                         "z'(z'-z0') > 0 -> valve_d_min, otherwise valve_d_max"),
    # On/off skyhook, Karnopp, Crosby, Harwood, J. Eng. Ind. 96 (1974) 619-626,
    # DOI 10.1115/1.3438373: damping on when z'(z'-z_l') > 0. Its switching
    # function and commanded opening are exactly those of ``direct`` (with
    # valve_d_max as the "on" state), so it shares direct's engine code.
    "skyhook": ValveLaw("skyhook", DIRECT, True,
                        "on/off skyhook (Karnopp 1974): z'(z'-z_l') > 0 -> valve_d_max, "
                        "otherwise valve_d_min; identical to direct"),
    # On/off groundhook, Valasek, Novak, Sika, Vaculin, Extended ground-hook -
    # new concept of semi-active control of truck's suspension, Vehicle
    # System Dynamics 27 (1997) 289-303, DOI 10.1080/00423119708969333.
    "groundhook": ValveLaw("groundhook", GROUNDHOOK, True,
                           "on/off groundhook (Valasek 1997): -z_l'(z'-z_l') > 0 -> "
                           "valve_d_max, otherwise valve_d_min"),
    # Hybrid: the sum of a skyhook and a groundhook virtual damper weighted by
    # alpha, on where that force is dissipative. Goncalves, Ahmadian, A hybrid
    # control policy for semi-active vehicle suspensions, Shock and
    # Vibration 10 (2003) 59-69.
    "hybrid": ValveLaw("hybrid", HYBRID, True, _HYBRID_SOURCE),
    # Acceleration-driven damper, Savaresi, Silani, Bittanti, J. Dyn. Syst.
    # Meas. Control 127 (2005) 218-229, DOI 10.1115/1.1898241.
    "add": ValveLaw("add", ADD, True,
                    "acceleration-driven damper (Savaresi 2005): z''(z'-z_l') > 0 -> "
                    "valve_d_max, otherwise valve_d_min", uses_acceleration=True),
    # Continuous (clipped) versions: the opening emulates the ideal virtual
    # damper with c_virtual = c(valve_d_max), Karnopp et al. (1974).
    "skyhook-continuous": ValveLaw(
        "skyhook-continuous", SKYHOOK_CONTINUOUS, True,
        "clipped skyhook (Karnopp 1974): d = d_min + u (d_max - d_min), "
        "u = clip(z'/(z'-z_l'), 0, 1) where z'(z'-z_l') > 0, else u = 0", continuous=True),
    "groundhook-continuous": ValveLaw(
        "groundhook-continuous", GROUNDHOOK_CONTINUOUS, True,
        "clipped groundhook: u = clip(-z_l'/(z'-z_l'), 0, 1) where -z_l'(z'-z_l') > 0, "
        "else u = 0", continuous=True),
    "hybrid-continuous": ValveLaw(
        "hybrid-continuous", HYBRID_CONTINUOUS, True,
        "clipped hybrid: u = clip((alpha z' - (1-alpha) z_l')/(z'-z_l'), 0, 1) where "
        "positive, else u = 0", continuous=True),
}


def get_controller(name: str | ValveLaw) -> ValveLaw:
    """Look a valve law up by name (``fixed``, ``direct``, ``inverted``, ...).

    Parameters
    ----------
    name : str or ValveLaw
        Registry name of the law (or a law, returned unchanged).

    Returns
    -------
    ValveLaw
    """
    if isinstance(name, ValveLaw):
        return name
    if name not in CONTROLLERS:
        raise ParameterError("controller", name, "one of " + ", ".join(CONTROLLERS))
    return CONTROLLERS[name]


@njit(cache=True)
def switching_factors(law: int, body_velocity: float, lower_velocity: float,
                      body_acceleration: float, hybrid_weight: float):
    """The two factors whose product is the law's switching function [m/s or m/s^2], [m/s].

    docs/model.md section 7 and docs/valve-laws.md::

        direct, inverted, skyhook(-continuous):  f1 = z'                        f2 = z' - z_l'
        groundhook(-continuous):                 f1 = -z_l'                     f2 = z' - z_l'
        hybrid(-continuous):                     f1 = alpha z' - (1-alpha) z_l' f2 = z' - z_l'
        add:                                     f1 = z''                       f2 = z' - z_l'

    ``z'`` the sprung-mass velocity, ``z_l'`` the velocity of the air spring's
    lower end (the base z0' in the 1-DOF model, the unsprung mass in 2-DOF),
    ``z''`` the sprung-mass acceleration, ``alpha`` the hybrid weight (1:
    skyhook, 0: groundhook). The engines locate the zeros of each factor
    separately, because the product can cross zero twice within one
    integration step (when the zeros of the factors are close) and a sign
    test on the product alone would miss both. The mode (1 when the product
    is > 0) flips at every zero of either factor. The fixed valve has none
    (returns 1, 1).

    Parameters
    ----------
    law : int
        Valve-law code.
    body_velocity : float
        Sprung-mass velocity z' [m/s].
    lower_velocity : float
        Velocity of the lower end of the air spring [m/s].
    body_acceleration : float
        Sprung-mass acceleration z'' [m/s^2] (used by ``add`` only).
    hybrid_weight : float
        alpha [-] (used by the hybrid laws only).

    Returns
    -------
    (float, float)
        f1, f2 with ``switching_function = f1 * f2``.
    """
    relative = body_velocity - lower_velocity
    if law == FIXED:
        return 1.0, 1.0
    if law == GROUNDHOOK or law == GROUNDHOOK_CONTINUOUS:
        return -lower_velocity, relative
    if law == HYBRID or law == HYBRID_CONTINUOUS:
        return hybrid_weight * body_velocity - (1.0 - hybrid_weight) * lower_velocity, relative
    if law == ADD:
        return body_acceleration, relative
    return body_velocity, relative


@njit(cache=True)
def switching_function(law: int, body_velocity: float, lower_velocity: float,
                       body_acceleration: float, hybrid_weight: float) -> float:
    """Switching function s of the law: the product of :func:`switching_factors`.

    docs/model.md section 7: ``s = z' (z' - z_l')`` for the paper's laws; the
    valve is "on" (mode 1) where s > 0.

    Parameters
    ----------
    law : int
        Valve-law code.
    body_velocity, lower_velocity : float
        z', z_l' [m/s].
    body_acceleration : float
        z'' [m/s^2] (``add`` only).
    hybrid_weight : float
        alpha [-] (hybrid laws only).

    Returns
    -------
    float
        s [m^2/s^2] (``add``: [m^2/s^3]).
    """
    f1, f2 = switching_factors(law, body_velocity, lower_velocity, body_acceleration,
                               hybrid_weight)
    return f1 * f2


@njit(cache=True)
def hysteresis_bands(law: int, hysteresis: float):
    """Hysteresis half-band of each factor [m/s] (0 for an acceleration factor).

    With a band ``b_i`` a tracked factor of sign ``s_i`` flips only when it
    crosses ``-s_i b_i`` (it must overshoot zero by ``b_i``): the valve then
    cannot chatter on noise or on a velocity that hovers around zero. The
    band applies to the velocity factors; the acceleration factor of ``add``
    has none (its units differ; use ``valve_min_dwell`` there).

    Parameters
    ----------
    law : int
        Valve-law code.
    hysteresis : float
        ``valve_hysteresis`` [m/s], >= 0.

    Returns
    -------
    (float, float)
        b1, b2.
    """
    if law == ADD:
        return 0.0, hysteresis
    return hysteresis, hysteresis


@njit(cache=True)
def tracked_factors(f1: float, f2: float, sign1: float, sign2: float, band1: float,
                    band2: float):
    """The factors shifted by their hysteresis band, ``f_i + s_i b_i``.

    Their zeros are the switch instants: a factor tracked with sign ``s_i``
    flips where ``f_i = -s_i b_i`` (with no hysteresis, at ``f_i = 0``).

    Parameters
    ----------
    f1, f2 : float
        Raw factors (:func:`switching_factors`) [m/s] (``add``'s f1 [m/s^2]).
    sign1, sign2 : float
        Tracked signs (+1 or -1) [-].
    band1, band2 : float
        Hysteresis half-bands (:func:`hysteresis_bands`) [m/s].

    Returns
    -------
    (float, float)
        The shifted factors [m/s] (``add``'s first [m/s^2]).
    """
    return f1 + sign1 * band1, f2 + sign2 * band2


@njit(cache=True)
def opening_fraction(law: int, mode: int, f1: float, f2: float) -> float:
    """Opening u in [0, 1] between valve_d_min (0) and valve_d_max (1) [-].

    On/off laws: ``u = mode`` (``inverted``: ``1 - mode``); fixed: 1.
    Continuous laws (clipped virtual damper, Karnopp et al. 1974): in mode 1
    the opening emulates the virtual damper force ``c_max f1`` with the real
    one ``c_max u f2``, ``u = clip(f1 / f2, 0, 1)``; in mode 0, ``u = 0``.
    It is continuous where f1 crosses zero and jumps where f2 does (a
    located switch).

    Parameters
    ----------
    law : int
        Valve-law code.
    mode : int
        1 when the (tracked) switching function is > 0, else 0.
    f1, f2 : float
        Raw factors (:func:`switching_factors`) [m/s].

    Returns
    -------
    float
        u [-].
    """
    if law == FIXED:
        return 1.0
    if law == INVERTED:
        return 0.0 if mode == 1 else 1.0
    if mode != 1:
        return 0.0
    if law == SKYHOOK_CONTINUOUS or law == GROUNDHOOK_CONTINUOUS or law == HYBRID_CONTINUOUS:
        if f2 == 0.0:
            return 1.0
        return min(max(f1 / f2, 0.0), 1.0)
    return 1.0


@njit(cache=True)
def commanded_diameter(law: int, mode: int, f1: float, f2: float, valve_diameter: float,
                       d_min: float, d_max: float) -> float:
    """Valve diameter a law commands [m] (docs/model.md section 7).

    ``fixed``: ``valve_diameter``; every other law:
    ``d = d_min + u (d_max - d_min)`` with u from :func:`opening_fraction`
    (on/off laws: ``s > 0 -> d_max``, else ``d_min``; ``inverted`` the
    opposite).

    Parameters
    ----------
    law : int
        Valve-law code.
    mode : int
        1 when the switching function is > 0, else 0.
    f1, f2 : float
        Raw factors of the switching function (continuous laws only) [m/s].
    valve_diameter : float
        Fixed-valve diameter [m].
    d_min, d_max : float
        Closed/open diameters of the switching laws [m].

    Returns
    -------
    float
        Orifice diameter [m].
    """
    if law == FIXED:
        return valve_diameter
    u = opening_fraction(law, mode, f1, f2)
    if u == 1.0:
        return d_max
    if u == 0.0:
        return d_min
    return d_min + u * (d_max - d_min)
