"""Ride comfort and road holding: ISO 2631-1 weighting, VDV, travel, tyre load.

Frequency weightings of ISO 2631-1:1997 (Annex A; the same filters are
specified for instruments in ISO 8041:2005, Table 3.1 of its reproductions).
Each weighting is the product of four analogue stages, ``s = j 2 pi f``,
``omega_i = 2 pi f_i``::

    band limiting, high pass  H_h = s^2 / (s^2 + sqrt(2) omega_1 s + omega_1^2)
    band limiting, low pass   H_l = omega_2^2 / (s^2 + sqrt(2) omega_2 s + omega_2^2)
    a-v transition            H_t = (1 + s/omega_3) / (1 + s/(Q_4 omega_4) + (s/omega_4)^2)
    upward step               H_s = (1 + s/(Q_5 omega_5) + (s/omega_5)^2)
                                    / (1 + s/(Q_6 omega_6) + (s/omega_6)^2) (omega_5/omega_6)^2

    W = |H_h H_l H_t H_s|

with (Hz): Wk f1 = 0.4, f2 = 100, f3 = f4 = 12.5, Q4 = 0.63, f5 = 2.37,
Q5 = 0.91, f6 = 3.35, Q6 = 0.91 (vertical, seated/standing/recumbent);
Wd f1 = 0.4, f2 = 100, f3 = f4 = 2, Q4 = 0.63 and no upward step
(horizontal); We f1 = 0.4, f2 = 100, f3 = f4 = 1, Q4 = 0.63 and no upward
step (rotational: roll, pitch, yaw on the seat, applied to the angular
acceleration in rad/s^2; ISO 2631-1 Annex A, ISO 8041 Table 3.1 of the
HVM200 manual's reproduction: W_e(100 rad/s) = 0.06287). For comfort,
ISO 2631-1 clause 8.2 multiplies a seat's rotational weighted value by
k = 0.40 m/rad for pitch (r_y) before it is combined with translations.
Time signals are weighted by the bilinear transform of each stage
(second-order sections), as ISO 8041's informative example does.

References
----------
ISO 2631-1:1997, Mechanical vibration and shock - Evaluation of human exposure
to whole-body vibration - Part 1: General requirements (Annex A; Table 3;
6.1 r.m.s., 6.3.1 running r.m.s. and MTVV, 6.3.2 VDV, 6.2.1 crest factor).
ISO 8041:2005, Human response to vibration - Measuring instrumentation
(filter parameters, reproduced in the Larson Davis HVM200 Reference Manual,
Table 3.1, and in GOST R 59701.1-2022 Appendix C).
D. Cebon, Handbook of Vehicle-Road Interaction, Swets & Zeitlinger, 1999
(dynamic load coefficient: r.m.s. dynamic tyre force over static load).
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass

import numpy as np

from airsusp.analysis.sample_outputs import run_parameters, sample_axles, sample_outputs
from airsusp.errors import ParameterError
from airsusp.models import get_model
from airsusp.models.registry import DEFAULT_ROAD_MODEL
from airsusp.params import Parameters
from airsusp.physics.constants import STANDARD_GRAVITY
from airsusp.physics.dissipation import throttling_power

__all__ = [
    "COMFORT_UNITS",
    "DEFAULT_VALVES",
    "PITCH_COMFORT_FACTOR",
    "STANDARD_GRAVITY",
    "WEIGHTINGS",
    "AxleComfortMetrics",
    "ComfortMetrics",
    "ComparisonRun",
    "body_acceleration",
    "comfort_metrics",
    "compare_controllers",
    "crest_factor",
    "spectral_weighted_rms",
    "iso2631_weighting",
    "law_plan",
    "maximum_transient_vibration_value",
    "rms",
    "switching_law_groups",
    "travel_exceedance",
    "vibration_dose_value",
    "weighted_acceleration",
    "weighting_sos",
]


#: Filter parameters of ISO 2631-1:1997 Annex A (Table A.1) [Hz] and [-];
#: ``None`` for a stage the weighting does not have.
WEIGHTINGS: dict[str, dict[str, float | None]] = {
    "Wk": {"f1": 0.4, "f2": 100.0, "f3": 12.5, "f4": 12.5, "Q4": 0.63,
           "f5": 2.37, "Q5": 0.91, "f6": 3.35, "Q6": 0.91},
    "Wd": {"f1": 0.4, "f2": 100.0, "f3": 2.0, "f4": 2.0, "Q4": 0.63,
           "f5": None, "Q5": None, "f6": None, "Q6": None},
    "We": {"f1": 0.4, "f2": 100.0, "f3": 1.0, "f4": 1.0, "Q4": 0.63,
           "f5": None, "Q5": None, "f6": None, "Q6": None},
}

#: ISO 2631-1 clause 8.2 (comfort, seated): multiplying factor of the seat's pitch
#: (r_y) weighted acceleration [m/rad], to set it beside the translations.
PITCH_COMFORT_FACTOR = 0.40


def _curve(curve: str) -> dict[str, float | None]:
    if curve not in WEIGHTINGS:
        raise ParameterError("curve", curve, "one of " + ", ".join(WEIGHTINGS))
    return WEIGHTINGS[curve]


def _analog_stages(curve: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """The weighting's analogue stages as (numerator, denominator) in powers of s."""
    c = _curve(curve)
    w1, w2, w3, w4 = (2.0 * math.pi * c[k] for k in ("f1", "f2", "f3", "f4"))
    q4 = c["Q4"]
    root2 = math.sqrt(2.0)
    stages = [
        (np.array([1.0, 0.0, 0.0]), np.array([1.0, root2 * w1, w1 * w1])),      # high pass
        (np.array([w2 * w2]), np.array([1.0, root2 * w2, w2 * w2])),           # low pass
        (np.array([1.0 / w3, 1.0]), np.array([1.0 / w4 ** 2, 1.0 / (q4 * w4), 1.0])),  # a-v
    ]
    if c["f5"] is not None:
        w5, w6 = 2.0 * math.pi * c["f5"], 2.0 * math.pi * c["f6"]
        gain = (w5 / w6) ** 2
        stages.append((gain * np.array([1.0 / w5 ** 2, 1.0 / (c["Q5"] * w5), 1.0]),
                       np.array([1.0 / w6 ** 2, 1.0 / (c["Q6"] * w6), 1.0])))  # upward step
    return stages


def iso2631_weighting(frequency, curve: str = "Wk") -> np.ndarray:
    """Magnitude of an ISO 2631-1 frequency weighting [-].

    ISO 2631-1:1997 Annex A (module docstring): ``W(f) = |H_h H_l H_t H_s|``
    at ``s = j 2 pi f``.

    Parameters
    ----------
    frequency : float or array
        Frequency f [Hz], > 0.
    curve : str
        ``"Wk"`` (vertical), ``"Wd"`` (horizontal) or ``"We"`` (rotational).

    Returns
    -------
    ndarray
        Weighting factor |W(f)| [-] (ISO 2631-1 Table 3 lists it x 1000).

    Notes
    -----
    Table 3 of ISO 2631-1 evaluates the formula at the nominal one-third
    octave frequencies (1, 1.25, 1.6 ... Hz), not at the exact ones 10^(k/10).
    """
    f = np.asarray(frequency, dtype=float)
    if np.any(~np.isfinite(f)) or np.any(f <= 0):
        raise ParameterError("frequency", frequency, "finite frequencies > 0 [Hz]")
    s = 2j * np.pi * f
    response = np.ones_like(s)
    for numerator, denominator in _analog_stages(curve):
        response = response * np.polyval(numerator, s) / np.polyval(denominator, s)
    return np.abs(response)


def weighting_sos(sample_rate: float, curve: str = "Wk") -> np.ndarray:
    """Digital ISO 2631-1 weighting as second-order sections (bilinear transform).

    Each analogue stage of :func:`iso2631_weighting` is mapped by
    ``s = 2 fs (z - 1) / (z + 1)`` (no pre-warping).

    Parameters
    ----------
    sample_rate : float
        Sampling rate fs [Hz], > 0.
    curve : str
        ``"Wk"`` or ``"Wd"``.

    Returns
    -------
    ndarray
        ``(n_sections, 6)`` array for :func:`scipy.signal.sosfilt`.

    Notes
    -----
    The bilinear map compresses frequencies: the digital magnitude at f
    equals the analogue one at ``(fs/pi) tan(pi f / fs)``. At fs = 1 kHz the
    weighted magnitude stays within 1 % of the analogue one up to 40 Hz and
    within 4 % up to 80 Hz; sample at least ten times the highest frequency
    of interest.
    """
    try:
        rate = float(sample_rate)
    except (TypeError, ValueError):
        raise ParameterError("sample_rate", sample_rate, "a finite rate > 0 [Hz]") from None
    if not (math.isfinite(rate) and rate > 0):
        raise ParameterError("sample_rate", sample_rate, "a finite rate > 0 [Hz]")
    _curve(curve)
    return np.array(_sections(rate, curve))


@functools.lru_cache(maxsize=32)
def _sections(rate: float, curve: str) -> tuple[tuple[float, ...], ...]:
    """The weighting's sections at one rate (cached: a study weights thousands of runs)."""
    from scipy import signal  # imported here: scipy.signal costs 0.3 s at import

    sections = []
    for numerator, denominator in _analog_stages(curve):
        b, a = signal.bilinear(numerator, denominator, fs=rate)
        b = np.pad(b, (3 - b.size, 0)) if b.size < 3 else b
        a = np.pad(a, (3 - a.size, 0)) if a.size < 3 else a
        b, a = b / a[0], a / a[0]
        sections.append(tuple(float(v) for v in np.concatenate([b, a])))
    return tuple(sections)


def _uniform_rate(time: np.ndarray) -> float:
    t = np.asarray(time, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ParameterError("time", "array", "at least two sample times [s]")
    steps = np.diff(t)
    if np.any(steps <= 0) or np.ptp(steps) > 1e-6 * steps.mean():
        raise ParameterError("time", "array", "uniformly spaced, increasing sample times [s]")
    return 1.0 / steps.mean()


def weighted_acceleration(acceleration, sample_rate: float, curve: str = "Wk") -> np.ndarray:
    """Frequency-weighted acceleration a_w(t) [m/s^2] (ISO 2631-1, 6.4 and Annex A).

    Parameters
    ----------
    acceleration : array
        Acceleration a(t) at uniform samples [m/s^2], starting from rest
        (the filter starts with zero state).
    sample_rate : float
        Sampling rate [Hz], > 0.
    curve : str
        ``"Wk"`` or ``"Wd"``.

    Returns
    -------
    ndarray
        a_w at the same samples [m/s^2].
    """
    a = np.asarray(acceleration, dtype=float)
    if a.ndim != 1 or not np.all(np.isfinite(a)):
        raise ParameterError("acceleration", "array", "a 1-D array of finite values [m/s^2]")
    from scipy import signal

    return signal.sosfilt(weighting_sos(sample_rate, curve), a)


def _integral(values: np.ndarray, time: np.ndarray) -> float:
    return float(np.trapezoid(values, time)) if hasattr(np, "trapezoid") else float(
        np.trapz(values, time))


def rms(values, time) -> float:
    """Root mean square over the record [unit of values] (ISO 2631-1, Eq. (1)).

    ``a_rms = ( (1/T) int_0^T a^2 dt )^(1/2)``, trapezoidal rule.

    Parameters
    ----------
    values : array
        Signal samples [any unit].
    time : array
        Sample times [s], increasing.

    Returns
    -------
    float
        RMS [unit of values].
    """
    v = np.asarray(values, dtype=float)
    t = np.asarray(time, dtype=float)
    span = t[-1] - t[0]
    if not span > 0:
        raise ParameterError("time", "array", "a record longer than zero [s]")
    return math.sqrt(_integral(v * v, t) / span)


def vibration_dose_value(values, time) -> float:
    """Vibration dose value [m/s^1.75] (ISO 2631-1, 6.3.2, Eq. (8)).

    ``VDV = ( int_0^T a_w^4 dt )^(1/4)``, trapezoidal rule.

    Parameters
    ----------
    values : array
        Frequency-weighted acceleration a_w [m/s^2].
    time : array
        Sample times [s].

    Returns
    -------
    float
        VDV [m/s^1.75].
    """
    v = np.asarray(values, dtype=float)
    squares = v * v  # (v*v)^2: a tenth of the time of v**4 (pow)
    return _integral(squares * squares, np.asarray(time, dtype=float)) ** 0.25


def crest_factor(values, time) -> float:
    """Crest factor: peak |a_w| over its r.m.s. [-] (ISO 2631-1, 6.2.1).

    Parameters
    ----------
    values : array
        Frequency-weighted acceleration a_w [m/s^2].
    time : array
        Sample times [s].

    Returns
    -------
    float
        Crest factor [-] (sqrt(2) for a sine; above 9 ISO 2631-1 asks for VDV).
    """
    level = rms(values, time)
    if level == 0:
        return 0.0
    return float(np.max(np.abs(values))) / level


def maximum_transient_vibration_value(values, time, integration_time: float = 1.0) -> float:
    """Maximum transient vibration value MTVV [m/s^2] (ISO 2631-1, 6.3.1, Eqs. (5), (6)).

    The largest running r.m.s. with linear integration over ``tau``::

        a_w(t0) = ( (1/tau) int_{t0 - tau}^{t0} a_w^2 dt )^(1/2),  MTVV = max a_w(t0)

    Parameters
    ----------
    values : array
        Frequency-weighted acceleration a_w at uniform samples [m/s^2].
    time : array
        Sample times [s].
    integration_time : float
        tau [s], > 0 (ISO 2631-1 recommends 1 s).

    Returns
    -------
    float
        MTVV [m/s^2]; the running r.m.s. over the whole record if it is
        shorter than tau.
    """
    rate = _uniform_rate(time)
    tau = float(integration_time)
    if not (math.isfinite(tau) and tau > 0):
        raise ParameterError("integration_time", integration_time, "> 0 [s]")
    v = np.asarray(values, dtype=float)
    width = max(1, int(round(tau * rate)))
    if width >= v.size:
        return rms(v, time)
    squares = np.concatenate([[0.0], np.cumsum(v * v)])
    windows = (squares[width:] - squares[:-width]) / width
    return float(math.sqrt(max(windows.max(), 0.0)))


def body_acceleration(result) -> np.ndarray:
    """Sprung-mass acceleration z'' at each sample of a run [m/s^2].

    Evaluated from the model's right-hand side at the stored states, inputs
    and valve openings (exact, no numerical differentiation; one compiled
    pass, :func:`airsusp.analysis.sample_outputs.sample_outputs`).

    Parameters
    ----------
    result : SimulationResult
        Output of :func:`airsusp.simulate`.

    Returns
    -------
    ndarray
        z'' [m/s^2].
    """
    return sample_outputs(result)[0]


#: Unit of each field of :class:`ComfortMetrics`.
COMFORT_UNITS: dict[str, str] = {
    "weighting": "-",
    "duration": "s",
    "weighted_rms_acceleration": "m/s^2",
    "rms_acceleration": "m/s^2",
    "vibration_dose_value": "m/s^1.75",
    "maximum_transient_vibration_value": "m/s^2",
    "crest_factor": "-",
    "rms_suspension_travel": "m",
    "peak_suspension_travel": "m",
    "rms_dynamic_tyre_load": "N",
    "dynamic_load_coefficient": "-",
    "valve_switches": "-",
    "switch_rate": "1/s",
    "travel_limit": "m",
    "travel_exceedance": "-",
    "travel_exceedances": "-",
    "mean_orifice_power": "W",
    "peak_orifice_power": "W",
}


@dataclass(frozen=True)
class ComfortMetrics:
    """Ride-comfort and road-holding figures of one run (units in :data:`COMFORT_UNITS`).

    Attributes
    ----------
    weighting : str
        ISO 2631-1 weighting of the body acceleration (``Wk``).
    duration : float
        Evaluated time span [s].
    weighted_rms_acceleration : float
        a_w, frequency-weighted r.m.s. body acceleration [m/s^2].
    rms_acceleration : float
        Unweighted r.m.s. body acceleration [m/s^2].
    vibration_dose_value : float
        VDV of the weighted acceleration [m/s^1.75].
    maximum_transient_vibration_value : float
        MTVV (1 s running r.m.s.) [m/s^2].
    crest_factor : float
        Peak over r.m.s. of the weighted acceleration [-].
    rms_suspension_travel : float
        R.m.s. of the suspension deflection z - z_l [m].
    peak_suspension_travel : float
        Largest |z - z_l| [m].
    rms_dynamic_tyre_load : float or None
        R.m.s. dynamic tyre force [N] (2-DOF only, else None).
    dynamic_load_coefficient : float or None
        rms_dynamic_tyre_load / ((M + m_u) g) [-] (2-DOF only).
    valve_switches : int
        Number of valve switches in the evaluated span [-].
    switch_rate : float
        Valve switches per second [1/s].
    travel_limit : float or None
        Suspension-travel limit the exceedance is counted against [m]
        (None: not asked for).
    travel_exceedance : float or None
        Fraction of the evaluated time with ``|z - z_l| > travel_limit`` [-]
        (the fraction of the uniform samples; None without a limit).
    travel_exceedances : int or None
        Number of excursions beyond the limit: entries of ``|z - z_l|`` into
        ``> travel_limit`` (a span that starts beyond it counts once) [-].
    mean_orifice_power : float
        Time mean of the power the orifice flow dissipates,
        ``|m_dot| R T_e ln(P_u/P_d)`` [W]
        (:func:`airsusp.physics.dissipation.throttling_power`).
    peak_orifice_power : float
        Its largest value over the evaluated span [W].
    """

    weighting: str
    duration: float
    weighted_rms_acceleration: float
    rms_acceleration: float
    vibration_dose_value: float
    maximum_transient_vibration_value: float
    crest_factor: float
    rms_suspension_travel: float
    peak_suspension_travel: float
    rms_dynamic_tyre_load: float | None
    dynamic_load_coefficient: float | None
    valve_switches: int
    switch_rate: float
    travel_limit: float | None = None
    travel_exceedance: float | None = None
    travel_exceedances: int | None = None
    mean_orifice_power: float = 0.0
    peak_orifice_power: float = 0.0

    units = COMFORT_UNITS

    def as_dict(self) -> dict:
        """The metrics as a plain dict (JSON ready)."""
        return asdict(self)


def travel_exceedance(travel, limit: float) -> tuple[float, int]:
    """Fraction of samples and number of excursions with ``|travel| > limit``.

    Parameters
    ----------
    travel : array
        Suspension travel z - z_l at uniform samples [m].
    limit : float
        Travel limit [m], > 0.

    Returns
    -------
    (float, int)
        Fraction of the samples beyond the limit [-] (the fraction of time,
        to one sample interval), and the number of excursions: entries into
        ``|travel| > limit``, a record starting beyond it counting once [-].
    """
    beyond = np.abs(np.asarray(travel, dtype=float)) > float(limit)
    if beyond.size == 0:
        return 0.0, 0
    entries = int(np.count_nonzero(beyond[1:] & ~beyond[:-1])) + int(beyond[0])
    return float(np.count_nonzero(beyond)) / beyond.size, entries


def comfort_metrics(result, start: float = 0.0, curve: str = "Wk",
                    travel_limit: float | None = None) -> ComfortMetrics:
    """Comfort, suspension travel, tyre load and switching figures of a run.

    The body acceleration (from the model, :func:`body_acceleration`) is
    weighted over the whole run (the filter starts at rest with the run);
    every figure is then taken over ``time >= start``::

        a_w     = ( (1/T) int a_w(t)^2 dt )^(1/2)          ISO 2631-1 Eq. (1)
        VDV     = ( int a_w(t)^4 dt )^(1/4)                 ISO 2631-1 Eq. (8)
        travel  = z - z_l  (z_l: base in 1-DOF, wheel in 2-DOF)
        F_tyre  = k_t (z_r - z_u) + c_t (z_r' - z_u')       dynamic tyre force (2-DOF)
        DLC     = rms(F_tyre) / ((M + m_u) g)               Cebon (1999)
        P_orif  = |m_dot| R T_e ln(P_u / P_d)               orifice throttling power
        exceedance = fraction of samples with |z - z_l| > travel_limit

    Parameters
    ----------
    result : SimulationResult
        Output of :func:`airsusp.simulate` (uniform samples).
    start : float
        Start of the evaluated span [s], >= 0 (e.g. after a road's fade-in).
    curve : str
        ISO 2631-1 weighting of the body acceleration, ``"Wk"`` (vertical,
        default) or ``"Wd"``.
    travel_limit : float, optional
        Suspension-travel limit [m], > 0, for the exceedance figures.

    Returns
    -------
    ComfortMetrics
        An :class:`AxleComfortMetrics` for a model declaring its axles
        (``ModelSpec.channel_responses``, a half car): a_w of its
        ``seat_response`` (the seat point's vertical acceleration), We of its
        ``rotation_response``, travel, tyre load, DLC and exceedance per
        axle with the worst axle's as the headline, the valves' orifice
        power summed (with the model's other orifices, ``ModelSpec.conduit_power``).
    """
    spec = get_model(result.model)
    time = np.asarray(result.time, dtype=float)
    rate = _uniform_rate(time)
    t0 = float(start)
    if not (math.isfinite(t0) and 0 <= t0 < time[-1] - 1.0 / rate):
        raise ParameterError("start", start, f">= 0 and < the run's end {time[-1]:g} [s]")
    if travel_limit is not None and not (isinstance(travel_limit, int | float)
                                         and math.isfinite(travel_limit) and travel_limit > 0):
        raise ParameterError("travel_limit", travel_limit, "a finite travel > 0 [m]")
    if spec.channel_count > 1 or spec.seat_response is not None:
        return _axle_metrics(result, spec, time, rate, t0, curve, travel_limit)
    acceleration, mass_flow = sample_outputs(result)
    weighted = weighted_acceleration(acceleration, rate, curve)
    keep = time >= t0 - 1e-9 / rate
    t = time[keep]
    body = result.states[spec.state_names[spec.response_index]][keep]
    lower = (result.input_displacement[keep] if spec.base_excited
             else result.states[spec.state_names[spec.lower_displacement_index]][keep])
    travel = body - lower
    tyre_rms = load_coefficient = None
    if spec.tyre_load is not None:
        tyre, supported_mass = spec.tyre_load(result.states, result.input_displacement,
                                              result.input_velocity, result.parameters)
        tyre_rms = rms(tyre[keep], t)
        load_coefficient = tyre_rms / (supported_mass * STANDARD_GRAVITY)
    aw = weighted[keep]
    power = throttling_power(mass_flow[keep], result.states["spring_pressure"][keep],
                             result.states["reservoir_pressure"][keep],
                             result.parameters["gas_constant"], result.parameters["temperature"])
    exceedance = exceedances = None
    if travel_limit is not None:
        exceedance, exceedances = travel_exceedance(travel, travel_limit)
    return ComfortMetrics(
        **_shared_figures(result, curve, aw, acceleration[keep], t, power),
        rms_suspension_travel=rms(travel, t),
        peak_suspension_travel=float(np.max(np.abs(travel))),
        rms_dynamic_tyre_load=tyre_rms,
        dynamic_load_coefficient=load_coefficient,
        travel_limit=None if travel_limit is None else float(travel_limit),
        travel_exceedance=exceedance,
        travel_exceedances=exceedances,
    )


def _shared_figures(result, curve: str, aw: np.ndarray, acceleration: np.ndarray,
                    t: np.ndarray, power: np.ndarray) -> dict:
    """The figures every model's metrics share, over the evaluated samples ``t``.

    The weighted acceleration ``aw`` [m/s^2] (ISO 2631-1 r.m.s., VDV, MTVV,
    crest), the unweighted r.m.s., the valve switches in the span and the
    mean and peak orifice power [W].
    """
    switches = np.asarray(result.switch_times, dtype=float)
    count = int(np.count_nonzero((switches >= t[0]) & (switches <= t[-1])))
    span = float(t[-1] - t[0])
    return {
        "weighting": curve,
        "duration": span,
        "weighted_rms_acceleration": rms(aw, t),
        "rms_acceleration": rms(acceleration, t),
        "vibration_dose_value": vibration_dose_value(aw, t),
        "maximum_transient_vibration_value": maximum_transient_vibration_value(aw, t),
        "crest_factor": crest_factor(aw, t),
        "valve_switches": count,
        "switch_rate": count / span,
        "mean_orifice_power": _integral(power, t) / span,
        "peak_orifice_power": float(np.max(power)),
    }


@dataclass(frozen=True)
class AxleComfortMetrics(ComfortMetrics):
    """:class:`ComfortMetrics` of a multi-axle run, with each axle's figures.

    The inherited figures are the headline ones: the weighted acceleration
    at the model's seat point (``ModelSpec.seat_response``, a half car's
    ``seat_position``), and of the travel, tyre load, DLC and exceedance
    the worst axle's (largest value; the tyre load of the axle with the
    largest DLC); the orifice power summed over the valves and the interconnect.

    Attributes
    ----------
    weighted_rms_rotation : float or None
        ISO 2631-1 We-weighted r.m.s. of the body's angular acceleration
        (``ModelSpec.rotation_response``, a half car's pitch) [rad/s^2];
        times :data:`PITCH_COMFORT_FACTOR` for comfort (clause 8.2).
    axle_rms_suspension_travel, axle_peak_suspension_travel : tuple of float
        Per axle (valve channel order) [m].
    axle_rms_dynamic_tyre_load : tuple of float
        Per axle [N].
    axle_dynamic_load_coefficient : tuple of float
        Per axle: rms tyre load over that tyre's static load [-].
    axle_travel_exceedance : tuple of float or None
        Per axle, fraction of time beyond ``travel_limit`` [-].
    """

    weighted_rms_rotation: float | None = None
    axle_rms_suspension_travel: tuple[float, ...] = ()
    axle_peak_suspension_travel: tuple[float, ...] = ()
    axle_rms_dynamic_tyre_load: tuple[float, ...] = ()
    axle_dynamic_load_coefficient: tuple[float, ...] = ()
    axle_travel_exceedance: tuple[float, ...] | None = None

    units = {**COMFORT_UNITS, "weighted_rms_rotation": "rad/s^2",
             "axle_rms_suspension_travel": "m", "axle_peak_suspension_travel": "m",
             "axle_rms_dynamic_tyre_load": "N", "axle_dynamic_load_coefficient": "-",
             "axle_travel_exceedance": "-"}


def _axle_metrics(result, spec, time: np.ndarray, rate: float, t0: float, curve: str,
                  travel_limit: float | None) -> AxleComfortMetrics:
    """:func:`comfort_metrics` of a model declaring its axles (``channel_responses``)."""
    if len(spec.channel_responses) != spec.channel_count or spec.supported_masses is None:
        raise ParameterError("model", result.model, "a model declaring channel_responses "
                             "and supported_masses for the time-domain comfort_metrics")
    names = [spec.seat_response] + ([spec.rotation_response] if spec.rotation_response
                                    else [])
    for travel_name, tyre_name in spec.channel_responses:
        names += [travel_name] + ([tyre_name] if tyre_name else [])
    samples = sample_axles(result, tuple(names))
    keep = time >= t0 - 1e-9 / rate
    t = time[keep]
    acceleration = samples.responses[spec.seat_response]
    aw = weighted_acceleration(acceleration, rate, curve)[keep]
    rotation = None
    if spec.rotation_response:
        rotation = rms(weighted_acceleration(samples.responses[spec.rotation_response], rate,
                                             "We")[keep], t)
    masses = spec.supported_masses(run_parameters(result))
    travel_rms, travel_peak, tyre_rms, dlc, fractions, entries = [], [], [], [], [], []
    for (travel_name, tyre_name), mass in zip(spec.channel_responses, masses, strict=True):
        travel = samples.responses[travel_name][keep]
        travel_rms.append(rms(travel, t))
        travel_peak.append(float(np.max(np.abs(travel))))
        if tyre_name:
            tyre_rms.append(rms(samples.responses[tyre_name][keep], t))
            dlc.append(tyre_rms[-1] / (mass * STANDARD_GRAVITY))
        if travel_limit is not None:
            fraction, count = travel_exceedance(travel, travel_limit)
            fractions.append(fraction)
            entries.append(count)
    power = np.zeros(int(np.count_nonzero(keep)))
    for c, (_, _, pressure) in enumerate(spec.channels):
        axle = spec.channel_parameters(run_parameters(result))[c]
        power += throttling_power(samples.mass_flow[keep, c],
                                  result.states[spec.state_names[pressure]][keep],
                                  result.states[spec.state_names[pressure + 1]][keep],
                                  axle.gas_constant, axle.temperature)
    if spec.conduit_power is not None:
        power += spec.conduit_power(result.states, run_parameters(result))[keep]
    worst_tyre = int(np.argmax(dlc)) if dlc else None
    worst_exceedance = int(np.argmax(fractions)) if fractions else None
    return AxleComfortMetrics(
        **_shared_figures(result, curve, aw, acceleration[keep], t, power),
        rms_suspension_travel=max(travel_rms),
        peak_suspension_travel=max(travel_peak),
        rms_dynamic_tyre_load=None if worst_tyre is None else tyre_rms[worst_tyre],
        dynamic_load_coefficient=None if worst_tyre is None else dlc[worst_tyre],
        travel_limit=None if travel_limit is None else float(travel_limit),
        travel_exceedance=None if worst_exceedance is None else fractions[worst_exceedance],
        travel_exceedances=None if worst_exceedance is None else entries[worst_exceedance],
        weighted_rms_rotation=rotation,
        axle_rms_suspension_travel=tuple(travel_rms),
        axle_peak_suspension_travel=tuple(travel_peak),
        axle_rms_dynamic_tyre_load=tuple(tyre_rms),
        axle_dynamic_load_coefficient=tuple(dlc),
        axle_travel_exceedance=tuple(fractions) if travel_limit is not None else None,
    )


@dataclass(frozen=True)
class ComparisonRun:
    """One run of :func:`compare_controllers`.

    Attributes
    ----------
    label : str
        Row label: the law's name(s) (``direct/skyhook``) or ``fixed 10 mm``.
    controller : str
        Valve-law name simulated.
    valve_diameter : float or None
        Fixed-valve diameter [m] (None for a switching law).
    metrics : ComfortMetrics or None
        The run's figures; None when the run failed.
    error : str or None
        Why the run failed (it left the physical range, or the ideal valve
        chattered), else None.
    chattered : bool
        Whether the failure is the ideal valve's chattering
        (:class:`~airsusp.errors.ChatteringError`): the law slides on its
        switching surface and needs ``valve_min_dwell`` or ``valve_delay``.
    """

    label: str
    controller: str
    valve_diameter: float | None
    metrics: ComfortMetrics | None
    error: str | None = None
    chattered: bool = False


#: Passive fixed valves compared by default [m].
DEFAULT_VALVES = (0.0, 0.005, 0.010, 0.020, 0.040)


def switching_law_groups() -> list[tuple[str, ...]]:
    """Names of the switching valve laws, grouped by engine code (aliases together)."""
    from airsusp.control import CONTROLLERS

    groups: dict[int, list[str]] = {}
    for name, law in CONTROLLERS.items():
        if law.switching:
            groups.setdefault(law.code, []).append(name)
    return [tuple(names) for names in groups.values()]


def law_plan(model: str = DEFAULT_ROAD_MODEL, laws: list[str] | None = None,
             valve_diameters=DEFAULT_VALVES) -> list[tuple[str, str, float | None]]:
    """The runs of a controller comparison: (label, valve law, fixed diameter [m] or None).

    Parameters
    ----------
    model : str
        Model name, one of :data:`~airsusp.models.MODELS`.
    laws : list of str, optional
        Switching laws to run (default: all, aliases run once: ``direct/skyhook``;
        with a base-excited model groundhook is left out, since a base-excited body has
        no wheel to hook to the ground: its factor ``-z0'`` is the prescribed
        base velocity, identically zero on a flat stretch).
    valve_diameters : sequence of float
        Fixed-valve diameters [m] run as passive references (labels in mm:
        ``fixed 10 mm``).

    Returns
    -------
    list of (str, str, float or None)
        Switching laws first, then the fixed valves in the given order.
    """
    from airsusp.control import get_controller

    groups = switching_law_groups()
    if laws is None and get_model(model).base_excited:
        groups = [g for g in groups if "groundhook" not in g]
    if laws is not None:
        chosen = [get_controller(name).name for name in laws]
        groups = [tuple(n for n in g if n in chosen) or g for g in groups
                  if any(n in chosen for n in g)]
    plan: list[tuple[str, str, float | None]] = [("/".join(g), g[0], None) for g in groups]
    for diameter in valve_diameters:
        try:
            d = float(diameter)
        except (TypeError, ValueError):
            raise ParameterError("valve_diameters", diameter, "diameters >= 0 [m]") from None
        if not (math.isfinite(d) and d >= 0):
            raise ParameterError("valve_diameters", diameter, "diameters >= 0 [m]")
        plan.append((f"fixed {d * 1e3:g} mm", "fixed", d))
    labels = [label for label, _, _ in plan]
    if len(set(labels)) != len(labels):
        raise ParameterError("valve_diameters", list(valve_diameters), "distinct diameters")
    return plan


def _input_tracks(params, model: str, tracks, speed) -> tuple[tuple[float, float], ...]:
    """(delay [s], gain [-]) of the tracks after the first: given, from the speed, or a rig's."""
    from airsusp.engine.cases import axle_tracks
    from airsusp.models.registry import get_model

    if speed is None:
        return () if tracks is None else tuple(tracks)
    if tracks is not None:
        raise ParameterError("tracks", tracks, "not given together with speed (the speed "
                                               "sets the road tracks)")
    return axle_tracks(get_model(model).input_offsets(params), "road", speed)


def compare_controllers(params: Parameters, excitation, duration: float,
                        model: str = DEFAULT_ROAD_MODEL, laws: list[str] | None = None,
                        valve_diameters=DEFAULT_VALVES, start: float = 0.0,
                        sample_rate: float = 1000.0, rtol: float = 1e-6,
                        progress=None, engine: str = "batch",
                        travel_limit: float | None = None,
                        tracks: tuple[tuple[float, float], ...] | None = None,
                        speed: float | None = None) -> list[ComparisonRun]:
    """Run every valve law and a set of passive fixed valves on the same input.

    All runs go to :func:`airsusp.engine.timedomain.simulate_many` at once
    (any excitation; for roads, ``airsusp compare`` and the road studies,
    :mod:`airsusp.studies.road_runner`, do the same over grids).

    Parameters
    ----------
    params : Parameters
        Parameter set (valve_d_min/valve_d_max for the switching laws).
    excitation : Sampled or Sine or Multisine
        The common road (or base) input.
    duration : float
        Simulated time [s].
    model : str
        Model name, one of :data:`~airsusp.models.MODELS` (default the 2-DOF quarter car on a road).
    laws : list of str, optional
        Switching laws to run (:func:`law_plan`).
    valve_diameters : sequence of float
        Fixed-valve diameters [m] run as passive references.
    start : float
        Start of the evaluated span [s] (:func:`comfort_metrics`).
    sample_rate : float
        Output samples per second [Hz].
    rtol : float
        Relative tolerance of the integrator [-].
    progress : callable, optional
        Called with each finished run's label.
    engine : str
        Time-domain engine, ``batch`` or ``reference``.
    travel_limit : float, optional
        Suspension-travel limit for the exceedance figures [m].
    tracks : tuple of (float, float), optional
        (delay [s], gain [-]) of a multi-track model's other input tracks
        (:attr:`airsusp.engine.cases.Case.tracks`, e.g.
        :func:`airsusp.engine.cases.axle_tracks`). Default: from ``speed``
        when it is given, else every track repeats the first (a rig).
    speed : float, optional
        Forward speed v [m/s], > 0, of a road input: a multi-track model's
        track k is then the first delayed by its offset / v (a half car's
        rear axle meets the road wheelbase / v later), as in ``airsusp
        compare`` and the road studies. Not allowed together with ``tracks``.

    Returns
    -------
    list of ComparisonRun
        Switching laws first, then the fixed valves in the given order.
    """
    from airsusp.engine.cases import Case
    from airsusp.engine.timedomain import simulate_many
    from airsusp.errors import ChatteringError

    plan = law_plan(model, laws, valve_diameters)
    tracks = _input_tracks(params, model, tracks, speed)
    cases = [Case(params if d is None else params.replace(valve_diameter=d), excitation,
                  controller, model, tracks=tracks) for _, controller, d in plan]
    runs = []
    for index, result in simulate_many(cases, duration, sample_rate, engine=engine,
                                       rtol=rtol):
        label, controller, diameter = plan[index]
        if isinstance(result, Exception):
            runs.append(ComparisonRun(label, controller, diameter, None, str(result),
                                      isinstance(result, ChatteringError)))
        else:
            runs.append(ComparisonRun(label, controller, diameter,
                                      comfort_metrics(result, start=start,
                                                      travel_limit=travel_limit)))
        if progress is not None:
            progress(label)
    return runs


def spectral_weighted_rms(frequency, response, input_psd, curve: str | None = "Wk") -> float:
    """Weighted r.m.s. of a linear output on a random input, from its spectrum.

    ::

        a_w = ( int W(f)^2 |H(f)|^2 G(f) df )^(1/2)      (trapezoidal rule over f)

    the frequency-domain form of ISO 2631-1 Eq. (1) for a stationary
    Gaussian input of one-sided PSD ``G`` through a linear system (a
    linearised model's response ``H``, e.g. the seat-point acceleration per
    metre of road; the half car's page, section 6).

    Parameters
    ----------
    frequency : array
        Increasing frequencies f [Hz], > 0 (they bound the integral).
    response : array of complex
        H(f): output per unit input at each frequency [output unit / input unit].
    input_psd : array
        One-sided input PSD G(f) [input unit^2 / Hz], >= 0.
    curve : str or None
        ISO 2631-1 weighting (``"Wk"``, ``"Wd"``, ``"We"``) or None (unweighted).

    Returns
    -------
    float
        The (weighted) r.m.s. [output unit].
    """
    f = np.asarray(frequency, dtype=float)
    h = np.asarray(response)
    g = np.asarray(input_psd, dtype=float)
    if f.ndim != 1 or f.size < 2 or np.any(np.diff(f) <= 0) or np.any(f <= 0):
        raise ParameterError("frequency", "array", "at least two increasing frequencies > 0 "
                                                   "[Hz]")
    if h.shape != f.shape or g.shape != f.shape or np.any(g < 0) or not np.all(np.isfinite(g)):
        raise ParameterError("input_psd", "array", "finite values >= 0, one per frequency")
    weight = np.ones_like(f) if curve is None else iso2631_weighting(f, curve)
    return math.sqrt(_integral(weight**2 * np.abs(h) ** 2 * g, f))
