"""Dynamic spring rate and natural frequency at design height, from manufacturer data.

Manufacturers publish an air spring by its static data at design height and
half an inch (12.7 mm) above and below it: gauge pressure, effective areas,
internal volumes, load. Firestone's dynamic spring rate formula ([1], p. 22,
"Dynamic spring rate formula") reads, in its imperial form (psig, in^2, in^3,
per inch of travel)::

    K = (P_g + 14.7) [A_c (V_1/V_c)^1.38 - A_e (V_1/V_e)^1.38] - 14.7 (A_c - A_e)

``c`` at 1/2 in below (compressed), ``e`` at 1/2 in above (extended) design
height, ``1`` at design height. It is the difference of the gauge force
``(P - P_atm) A`` between the two heights, the pressure following the
polytropic ``P = (P_g + P_atm)(V_1/V)^n`` of a closed chamber, divided by the
1 in between them. In SI with a general half-stroke ``s`` and index ``n``::

    K = {(P_g + P_atm) [A_c (V_1/V_c)^n - A_e (V_1/V_e)^n] - P_atm (A_c - A_e)} / (2 s)

and the natural frequency of the load it carries ([1], "Natural frequency
formula", ``f_n = 188 sqrt(K / Load)`` cpm in lb/in and lb)::

    f_n = (1 / (2 pi)) sqrt(K g / Load),   Load = P_g A_1

As s -> 0 this tends to the linearised closed-valve stiffness of the gauge
force law (docs/model.md sections 1 and 9)::

    K -> n (P_g + P_atm) A_1 (dV/dh) / V_1 - P_g dA/dh

References
----------
[1] Firestone Industrial Products, Airstroke Actuators / Airmount Isolators
    Engineering Manual & Design Guide (EMDG 198), p. 22: dynamic spring rate
    and natural frequency formulas, worked example for the #22 Airmount
    (Style 22) at 80 psig, design height 9.5 in.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from airsusp.errors import ParameterError
from airsusp.params import Parameters, axle_parameters
from airsusp.physics.constants import ATMOSPHERIC_PRESSURE, STANDARD_GRAVITY

__all__ = [
    "FIRESTONE_HALF_STROKE",
    "FIRESTONE_POLYTROPIC_INDEX",
    "STANDARD_GRAVITY",
    "SpringRate",
    "spring_rate",
    "spring_rate_from_parameters",
    "spring_rates_per_axle",
]

#: Half the travel between the two published heights, 1/2 inch [m] ([1]).
FIRESTONE_HALF_STROKE = 0.0127

#: Polytropic index of Firestone's dynamic spring rate formula [-] ([1]).
FIRESTONE_POLYTROPIC_INDEX = 1.38



@dataclass(frozen=True)
class SpringRate:
    """Dynamic spring rate at design height and what it implies.

    Attributes
    ----------
    rate : float
        Vertical dynamic spring rate K [N/m].
    load : float
        Load carried at design height [N].
    natural_frequency : float
        Natural frequency of that load on this spring f_n [Hz].
    gauge_pressure : float
        Gauge pressure at design height P_g [Pa].
    polytropic_index : float
        Index n used [-].
    half_stroke : float
        Distance from design height to each of the two published heights s [m].
    """

    rate: float
    load: float
    natural_frequency: float
    gauge_pressure: float
    polytropic_index: float
    half_stroke: float

    def to_dict(self) -> dict[str, Any]:
        """Plain mapping with units in the keys, JSON ready."""
        data = asdict(self)
        return {"rate_n_per_m": data["rate"], "load_n": data["load"],
                "natural_frequency_hz": data["natural_frequency"],
                "gauge_pressure_pa": data["gauge_pressure"],
                "polytropic_index": data["polytropic_index"],
                "half_stroke_m": data["half_stroke"]}


def _positive(name: str, value: float, unit: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, value, f"a finite number > 0 [{unit}]") from None
    if not (math.isfinite(number) and number > 0):
        raise ParameterError(name, value, f"a finite number > 0 [{unit}]")
    return number


def spring_rate(gauge_pressure: float, area_compressed: float, area_extended: float,
                volume_design: float, volume_compressed: float, volume_extended: float,
                area_design: float | None = None, load: float | None = None,
                half_stroke: float = FIRESTONE_HALF_STROKE,
                polytropic_index: float = FIRESTONE_POLYTROPIC_INDEX,
                atmospheric_pressure: float = ATMOSPHERIC_PRESSURE,
                gravity: float = STANDARD_GRAVITY) -> SpringRate:
    """Dynamic spring rate and natural frequency from manufacturer data (Firestone [1]).

    ::

        K   = {(P_g + P_atm)[A_c (V_1/V_c)^n - A_e (V_1/V_e)^n] - P_atm (A_c - A_e)} / (2 s)
        f_n = sqrt(K g / Load) / (2 pi),   Load = P_g A_1 unless given

    Parameters
    ----------
    gauge_pressure : float
        Gauge pressure at design height P_g [Pa], > 0.
    area_compressed : float
        Effective area ``s`` below design height A_c [m^2], > 0.
    area_extended : float
        Effective area ``s`` above design height A_e [m^2], > 0.
    volume_design : float
        Internal volume at design height V_1 [m^3], > 0 (add an auxiliary
        reservoir's volume to all three volumes when it is connected).
    volume_compressed : float
        Internal volume ``s`` below design height V_c [m^3], > 0.
    volume_extended : float
        Internal volume ``s`` above design height V_e [m^3], > 0.
    area_design : float, optional
        Effective area at design height A_1 [m^2]; gives the load ``P_g A_1``.
    load : float, optional
        Load carried at design height [N]; overrides ``P_g A_1``. One of
        ``load`` and ``area_design`` is required.
    half_stroke : float
        Distance s from design height to each published height [m]; default
        1/2 in = 0.0127 m.
    polytropic_index : float
        n [-], 1 <= n <= 1.4; default Firestone's 1.38.
    atmospheric_pressure : float
        P_atm [Pa]; default 101325 (Firestone: 14.7 psi).
    gravity : float
        g [m/s^2]; default 9.80665.

    Returns
    -------
    SpringRate
        K [N/m], load [N], f_n [Hz] and the inputs that define them.

    Notes
    -----
    Valid while the air spring is used near its design height, for motions
    fast enough for the polytropic process (n) to hold and slow against the
    acoustic modes of the chamber. A rate <= 0 (an unstable spring) is refused.
    """
    gauge = _positive("gauge_pressure", gauge_pressure, "Pa")
    a_c = _positive("area_compressed", area_compressed, "m^2")
    a_e = _positive("area_extended", area_extended, "m^2")
    v_1 = _positive("volume_design", volume_design, "m^3")
    v_c = _positive("volume_compressed", volume_compressed, "m^3")
    v_e = _positive("volume_extended", volume_extended, "m^3")
    stroke = _positive("half_stroke", half_stroke, "m")
    p_atm = _positive("atmospheric_pressure", atmospheric_pressure, "Pa")
    g = _positive("gravity", gravity, "m/s^2")
    n = float(polytropic_index)
    if not 1.0 <= n <= 1.4:
        raise ParameterError("polytropic_index", polytropic_index, "1 <= n <= 1.4 [-]")
    if not v_c < v_1 < v_e:
        raise ParameterError("volume_design", volume_design,
                             f"between volume_compressed = {v_c:.6g} and "
                             f"volume_extended = {v_e:.6g} [m^3]")
    if load is not None:
        weight = _positive("load", load, "N")
    elif area_design is not None:
        weight = gauge * _positive("area_design", area_design, "m^2")
    else:
        raise ParameterError("load", None, "a load [N] or area_design [m^2] to give it")
    absolute = gauge + p_atm
    rate = (absolute * (a_c * (v_1 / v_c) ** n - a_e * (v_1 / v_e) ** n)
            - p_atm * (a_c - a_e)) / (2.0 * stroke)
    if not rate > 0:
        raise ParameterError("area_compressed", area_compressed,
                             f"data giving a positive spring rate (got {rate:.6g} N/m)")
    frequency = math.sqrt(rate * g / weight) / (2.0 * math.pi)
    return SpringRate(rate, weight, frequency, gauge, n, stroke)


def spring_rate_from_parameters(params: Parameters, half_stroke: float = FIRESTONE_HALF_STROKE,
                                polytropic_index: float | None = None,
                                with_reservoir: bool = False,
                                gravity: float = STANDARD_GRAVITY) -> SpringRate:
    """Firestone's dynamic spring rate of a parameter set's air spring at design height.

    Samples the geometry (``V_sp(h)``, ``A_eff(h)``, docs/model.md section 3) at
    ``h_e`` and ``h_e +/- s`` and applies :func:`spring_rate` with
    ``P_g = P_sp,e - P_atm`` and ``Load = P_g A_eff(h_e)``.

    Parameters
    ----------
    params : Parameters
        Parameter set (pressure, geometry, design height, reservoir).
    half_stroke : float
        s [m]; default 1/2 in = 0.0127 m.
    polytropic_index : float, optional
        n [-]; default ``params.polytropic_index``.
    with_reservoir : bool
        Add the reservoir volume V_r to the chamber (valve wide open).
    gravity : float
        g [m/s^2].

    Returns
    -------
    SpringRate
    """
    stroke = _positive("half_stroke", half_stroke, "m")
    h = params.design_height
    try:
        v_c, _, a_c = params.geometry.evaluate(h - stroke)
        v_e, _, a_e = params.geometry.evaluate(h + stroke)
    except ParameterError:
        raise ParameterError("half_stroke", half_stroke,
                             "a stroke keeping h_e +/- s inside the tabulated geometry [m]"
                             ) from None
    extra = params.reservoir_volume if with_reservoir else 0.0
    gauge = params.pressure - ATMOSPHERIC_PRESSURE
    if not gauge > 0:
        raise ParameterError("pressure", params.pressure,
                             f"> P_atm = {ATMOSPHERIC_PRESSURE} Pa (a positive gauge pressure)")
    for name, value in (("volume", v_c), ("area", a_c)):
        if value <= 0:
            raise ParameterError("half_stroke", half_stroke,
                                 f"a stroke keeping the {name} > 0 at h_e - s")
    return spring_rate(gauge, a_c, a_e, params.equilibrium_volume + extra, v_c + extra,
                       v_e + extra, area_design=params.equilibrium_area,
                       half_stroke=stroke,
                       polytropic_index=(params.polytropic_index if polytropic_index is None
                                         else polytropic_index),
                       gravity=gravity)


def spring_rates_per_axle(params, half_stroke: float = FIRESTONE_HALF_STROKE,
                          polytropic_index: float | None = None, with_reservoir: bool = False,
                          gravity: float = STANDARD_GRAVITY) -> dict[str, SpringRate]:
    """:func:`spring_rate_from_parameters` of each axle's air spring.

    Parameters
    ----------
    params : Parameters or HalfCarParameters
        A parameter set (:func:`airsusp.params.axle_parameters` gives its axles).
    half_stroke : float
        s [m]; default 1/2 in = 0.0127 m.
    polytropic_index : float, optional
        n [-]; default each axle's ``polytropic_index``.
    with_reservoir : bool
        Add each axle's reservoir volume (valve wide open).
    gravity : float
        g [m/s^2].

    Returns
    -------
    dict of str to SpringRate
        By axle name (``front``, ``rear``; ``""`` for a quarter car). A
        failure names the axle (``front.pressure``).
    """
    rates = {}
    for axle, quarter in axle_parameters(params).items():
        try:
            rates[axle] = spring_rate_from_parameters(quarter, half_stroke, polytropic_index,
                                                      with_reservoir, gravity)
        except ParameterError as exc:
            if not axle:
                raise
            raise ParameterError(f"{axle}.{exc.name}", exc.value, exc.allowed) from None
    return rates
