"""Linearised (small-signal) model of the pneumatic suspension (docs/model.md section 9).

About static equilibrium, with a *linear* orifice ``m_dot = G (P_r - P_sp)``
(conductance ``G`` [kg/(s Pa)]), the air spring + reservoir is a
standard-linear-solid (Zener) element whose complex stiffness follows in
closed form from the linearised Eqs. (14), (19) and (1) of [1]. The
square-root orifice law (Eqs. (22), (23), docs/model.md section 4) is replaced by
its describing function: the conductance whose flow has the same first
harmonic, at a given pressure-difference amplitude. A self-consistent
iteration finds the amplitude that the motion itself produces.

Derivation (``x = h - h_e`` the deflection, extension positive; ``p_s``,
``p_r`` the pressure deviations from ``P_sp,e``; ``e^{i w t}`` phasors)::

    i w p_s = a_s G (p_r - p_s) - Pi i w x        a_s = n R T_e / V_sp,e,  Pi = n P_sp,e V'/V_sp,e
    i w p_r = -a_r G (p_r - p_s)                  a_r = n R T_e / V_r
    F_sp    = A_e p_s  [+ (P_sp,e - P_atm) A' x  gauge law]

which gives, with the relaxation time ``tau = 1 / (G (a_s + a_r))``::

    K_air(w) = K_A + A_e Pi (i w + a_r G) / (i w + (a_s + a_r) G)
             = (K_open + K_closed i w tau) / (1 + i w tau)
    K_closed = A_e Pi + K_A = n P_sp,e A_e V' / V_sp,e + K_A
    K_open   = n P_sp,e A_e V' / (V_sp,e + V_r) + K_A
    K_A      = -(P_sp,e - P_atm) dA_eff/dh   (gauge law; 0 for the paper's law (1))
    P_r - P_sp = i w Pi x / (i w + (a_s + a_r) G)

a spring ``K_open`` in parallel with a spring ``K_closed - K_open`` in series
with a dashpot ``(K_closed - K_open) tau``.

References
----------
[1] Khettou et al. (2015), DOI 10.5937/vojtehg63-7744
[2] J. E. Ruzicka, T. F. Derby, Influence of Damping in Vibration Isolation,
    Shock and Vibration Monograph SVM-7, Shock and Vibration Information
    Center, Washington DC, 1971 (relaxation-type isolators).
[3] A. Gelb, W. E. Vander Velde, Multiple-Input Describing Functions and
    Nonlinear System Design, McGraw-Hill, 1968 (first-harmonic describing
    functions of odd static nonlinearities).
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Sequence

import numpy as np
import xarray as xr
from scipy.integrate import IntegrationWarning, quad
from scipy.optimize import brentq
from scipy.special import gamma as gamma_function

from airsusp.errors import ParameterError
from airsusp.models import get_model
from airsusp.models.linearisation import (
    LinearAirSpring,
    linearise_air_spring,
    orifice_diameter,
    orifice_flow_at_difference,
    orifice_small_signal_conductance,
    validate_frequencies,
)
from airsusp.models.registry import DEFAULT_MODEL
from airsusp.params import Parameters, parameters_to_mapping
from airsusp.physics.constants import critical_pressure_ratio

__all__ = [
    "SQUARE_ROOT_DESCRIBING_COEFFICIENT",
    "LinearAirSpring",
    "air_spring_complex_stiffness",
    "linear_transfer_function",
    "linearise_air_spring",
    "orifice_describing_conductance",
    "orifice_small_signal_conductance",
    "square_root_describing_conductance",
    "zener_minimum_peak_transmissibility",
    "zener_optimal_relaxation_time",
]

#: First-harmonic gain of ``sign(u) |u|^(1/2)`` at ``u = A sin(wt)``, times ``A^(1/2)`` [-]:
#: ``(4/pi) int_0^{pi/2} sin^(3/2) = 2 Gamma(5/4) / (sqrt(pi) Gamma(7/4)) = 1.11284``.
#: (The often-quoted ``8/(3 pi)`` is the coefficient of the *quadratic* law ``|u| u``.)
SQUARE_ROOT_DESCRIBING_COEFFICIENT = float(2.0 * gamma_function(1.25)
                                           / (math.sqrt(math.pi) * gamma_function(1.75)))


def air_spring_complex_stiffness(params: Parameters,
                                 frequency: float | Sequence[float] | np.ndarray,
                                 conductance: float) -> np.ndarray:
    """Complex stiffness of air spring + reservoir + linear orifice [N/m].

    ::

        K_air(f) = (K_open + K_closed i w tau) / (1 + i w tau),
        tau = 1 / (G (n R T_e) (1/V_sp,e + 1/V_r)),  w = 2 pi f

    (module docstring; docs/model.md section 9 for the two limits).

    Parameters
    ----------
    params : Parameters
        Parameter set.
    frequency : float or array of float
        Frequencies f [Hz], > 0.
    conductance : float
        Linear orifice conductance G [kg/(s Pa)], >= 0 (``inf``: wide open).

    Returns
    -------
    ndarray of complex
        K_air at each frequency [N/m]; real part storage, imaginary part loss stiffness.
    """
    frequencies = validate_frequencies(frequency)
    conductance = _validate_conductance(conductance)
    return linearise_air_spring(params).complex_stiffness(frequencies, conductance)


def _validate_conductance(conductance: float) -> float:
    try:
        value = float(conductance)
    except (TypeError, ValueError):
        raise ParameterError("conductance", conductance,
                             "a number >= 0 [kg/(s Pa)] (inf: wide open)") from None
    if math.isnan(value) or value < 0:
        raise ParameterError("conductance", conductance, ">= 0 [kg/(s Pa)] (inf: wide open)")
    return value


def orifice_describing_conductance(params: Parameters, pressure_amplitude: float,
                                   valve_diameter: float | None = None) -> float:
    """Describing-function (equivalent linear) conductance of the orifice [kg/(s Pa)].

    First-harmonic balance of the regularised orifice law (Eqs. (22), (23) in
    [1], docs/model.md section 4) for a sinusoidal pressure difference
    ``P_r - P_sp = A sin(theta)`` centred on P_sp,e (``P_sp = P_e - dP/2``,
    ``P_r = P_e + dP/2``, an odd flow law)::

        G_eq(A) = (1 / (pi A)) int_0^{2 pi} m_dot(A sin theta) sin theta d theta
                = (4 / (pi A)) int_0^{pi/2} m_dot(A sin theta) sin theta d theta

    computed by adaptive quadrature (scipy ``quad``) with break points where
    the law changes regime (1 - r = eps, 1 - r = 1 - r_c).

    Parameters
    ----------
    params : Parameters
        Parameter set.
    pressure_amplitude : float
        Amplitude A of the pressure difference [Pa], 0 < A < 2 P_sp,e.
    valve_diameter : float, optional
        Orifice diameter d [m]; default ``params.valve_diameter``.

    Returns
    -------
    float
        G_eq(A) [kg/(s Pa)]: tends to :func:`orifice_small_signal_conductance`
        as A -> 0 and to :func:`square_root_describing_conductance` for
        eps P_e << A << P_e.

    Notes
    -----
    The mean pressure is held at P_sp,e; a change of the mean level only
    changes the upstream density, a relative correction of order A / P_sp,e.
    """
    pressure = params.pressure
    amplitude = float(pressure_amplitude)
    if not (math.isfinite(amplitude) and 0 < amplitude < 2.0 * pressure):
        raise ParameterError("pressure_amplitude", pressure_amplitude,
                             f"0 < A < 2 P_sp,e = {2 * pressure:.6g} [Pa]")
    diameter = orifice_diameter(params, valve_diameter)
    if diameter == 0:
        return 0.0
    breaks = []
    for deficit in (params.orifice_eps, 1.0 - critical_pressure_ratio()):
        # 1 - r = A s / (P_e + A s / 2) = deficit  ->  s = deficit P_e / (A (1 - deficit / 2))
        s = deficit * pressure / (amplitude * (1.0 - 0.5 * deficit))
        if s < 1.0:
            breaks.append(math.asin(s))

    def integrand(theta: float) -> float:
        sine = math.sin(theta)
        return orifice_flow_at_difference(params, diameter, amplitude * sine) * sine

    # The integral is about (pi/4) G A with G <= the laminar slope; below
    # A ~ 1e-6 P_e the flow itself carries float round-off (1 - P_d/P_u of
    # nearly equal numbers), which bounds the attainable accuracy.
    scale = 0.25 * math.pi * amplitude * orifice_small_signal_conductance(params, diameter)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IntegrationWarning)
        value, _ = quad(integrand, 0.0, 0.5 * math.pi, points=breaks or None, limit=200,
                        epsabs=1e-10 * scale, epsrel=1e-9)
    return 4.0 * value / (math.pi * amplitude)


def square_root_describing_conductance(pressure_amplitude: float, orifice_area: float,
                                       discharge_coefficient: float, density: float) -> float:
    """Describing-function conductance of the pure square-root orifice law [kg/(s Pa)].

    For small relative pressure drops, Eq. (22) of [1] tends to the
    incompressible law ``m_dot = C_d S sqrt(2 rho |dP|) sign(dP)``
    (``r^(2/gamma) - r^((gamma+1)/gamma) ~ ((gamma-1)/gamma)(1-r)``). Its first
    harmonic at ``dP = A sin(theta)`` gives ([3], odd static nonlinearity)::

        G_eq(A) = kappa C_d S sqrt(2 rho / A),
        kappa = (4/pi) int_0^{pi/2} sin^(3/2) = 2 Gamma(5/4)/(sqrt(pi) Gamma(7/4)) = 1.11284

    Parameters
    ----------
    pressure_amplitude : float
        Amplitude A of the pressure difference [Pa], > 0.
    orifice_area : float
        Orifice area S = pi d^2 / 4 [m^2], >= 0.
    discharge_coefficient : float
        C_d [-].
    density : float
        Upstream air density rho = P_sp,e / (R T_e) [kg/m^3].

    Returns
    -------
    float
        G_eq [kg/(s Pa)].

    Notes
    -----
    Valid for eps P_sp,e << A << P_sp,e (regularisation and compressibility
    negligible); it diverges as A -> 0, where the regularised law's laminar
    slope takes over.
    """
    if not (math.isfinite(pressure_amplitude) and pressure_amplitude > 0):
        raise ParameterError("pressure_amplitude", pressure_amplitude, "> 0 [Pa]")
    return (SQUARE_ROOT_DESCRIBING_COEFFICIENT * discharge_coefficient * orifice_area
            * math.sqrt(2.0 * density / pressure_amplitude))


def zener_minimum_peak_transmissibility(stiffness_ratio: float) -> float:
    """Least peak transmissibility of a mass on a Zener (relaxation) element [-].

    Mass M on ``K(w) = K_o (1 + i N w tau)/(1 + i w tau)`` (a spring K_o in
    parallel with a spring (N-1) K_o in series with a dashpot), base-excited.
    Every curve ``|H(w)|``, whatever tau, passes through the fixed point
    ``w^2 = 2 N/(N+1) K_o/M`` where ``|H| = (N+1)/(N-1)`` (Den Hartog's
    fixed-point argument); the optimal tau makes it the peak::

        H_peak,min = (N + 1) / (N - 1)  ( = 1 + 2/N_R with Ruzicka's N_R = N - 1 [2])

    Parameters
    ----------
    stiffness_ratio : float
        N = K_closed / K_open [-], > 1.

    Returns
    -------
    float
        Least achievable peak of |Z/Z0| [-].
    """
    if not (math.isfinite(stiffness_ratio) and stiffness_ratio > 1):
        raise ParameterError("stiffness_ratio", stiffness_ratio, "> 1 [-]")
    return (stiffness_ratio + 1.0) / (stiffness_ratio - 1.0)


def zener_optimal_relaxation_time(stiffness_ratio: float, open_stiffness: float,
                                  mass: float) -> float:
    """Relaxation time tau [s] that minimises the peak of a mass on a Zener element.

    Setting ``d|H|^2/dw^2 = 0`` at the fixed point of
    :func:`zener_minimum_peak_transmissibility` gives
    ``w_o tau = sqrt(2 (N + 1)) / (2 N)``, ``w_o = sqrt(K_o / M)`` (cf. [2]).

    Parameters
    ----------
    stiffness_ratio : float
        N = K_closed / K_open [-], > 1.
    open_stiffness : float
        K_o [N/m], > 0.
    mass : float
        M [kg], > 0.

    Returns
    -------
    float
        tau_opt [s].
    """
    zener_minimum_peak_transmissibility(stiffness_ratio)
    if not (open_stiffness > 0 and mass > 0):
        raise ParameterError("open_stiffness", open_stiffness, "> 0 [N/m] with mass > 0")
    natural = math.sqrt(open_stiffness / mass)
    return math.sqrt(2.0 * (stiffness_ratio + 1.0)) / (2.0 * stiffness_ratio) / natural


# -- transfer functions -------------------------------------------------------------

def _response_ratios(params: Parameters, model: str, frequency: np.ndarray,
                     air_stiffness: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Body displacement / input and suspension deflection / input (complex) [-].

    The model's linearisation hook (:attr:`~airsusp.models.ModelSpec.linear_response`).
    """
    return get_model(model).linear_response(params, frequency, air_stiffness)


def _consistent_pressure_amplitude(params: Parameters, spring: LinearAirSpring, model: str,
                                   frequency: float, amplitude: float,
                                   diameter: float) -> tuple[float, float]:
    """Self-consistent (pressure amplitude [Pa], conductance [kg/(s Pa)]) at one frequency.

    Solves ``A = |dP(G_eq(A))|`` for the smallest consistent A: a log scan for
    the first sign change of ``log|dP(G_eq(A))| - log A``, then Brent's method.
    """
    f = np.array([frequency])

    def difference_for(conductance: float) -> float:
        stiffness = spring.complex_stiffness(f, conductance)
        _, deflection = _response_ratios(params, model, f, stiffness)
        difference = spring.pressure_difference_per_extension(f, conductance)
        return float(np.abs(difference * deflection)[0] * amplitude)

    def mismatch(log_amplitude: float) -> float:
        conductance = orifice_describing_conductance(params, math.exp(log_amplitude), diameter)
        return math.log(difference_for(conductance)) - log_amplitude

    lower = math.log(1e-4 * params.orifice_eps * params.pressure)
    if mismatch(lower) <= 0.0:
        # Deep in the laminar range: G_eq = G_lam (1 + O(A / (eps P_e))).
        laminar = orifice_small_signal_conductance(params, diameter)
        return difference_for(laminar), laminar
    grid = np.linspace(lower, math.log(1.9 * params.pressure), 40)
    for a, b in zip(grid[:-1], grid[1:], strict=True):
        if mismatch(b) <= 0.0:
            root = brentq(mismatch, a, b, xtol=1e-12, rtol=1e-12)
            break
    else:
        raise ParameterError("amplitude", amplitude,
                             f"small enough that the orifice pressure difference stays below "
                             f"1.9 P_sp,e at f = {frequency:.6g} Hz (linearisation invalid)")
    pressure_amplitude = math.exp(root)
    return pressure_amplitude, orifice_describing_conductance(params, pressure_amplitude,
                                                              diameter)


def linear_transfer_function(params: Parameters,
                             frequency: float | Sequence[float] | np.ndarray,
                             conductance: float | str | None = None, amplitude: float = 0.012,
                             model: str = DEFAULT_MODEL, valve_diameter: float | None = None
                             ) -> xr.DataArray:
    """Transfer function H(f) = |Z/Z0| of the linearised model [-].

    Mass M (and, with a wheel, unsprung mass + tyre) on ``k``, ``c`` and the
    air spring's complex stiffness :func:`air_spring_complex_stiffness`, by
    the model's linearisation hook (:attr:`~airsusp.models.ModelSpec.linear_response`)::

        1-DOF on a base: H = K_s / (K_s - M w^2),  K_s = k + i w c + K_air(w; G)
        2-DOF on a tyre: H = K_s K_t / ((K_s - M w^2)(K_s + K_t - m_u w^2) - K_s^2),
                         K_t = k_t + i w c_t

    Parameters
    ----------
    params : Parameters
        Parameter set (``air_spring = "none"`` drops the air spring).
    frequency : float or array of float
        Frequencies [Hz], > 0.
    conductance : float, "describing" or None
        Linear orifice conductance G [kg/(s Pa)] (``inf``: wide open; 0:
        closed); ``None`` (default): the orifice's small-signal slope
        :func:`orifice_small_signal_conductance` (tiny amplitudes);
        ``"describing"``: at each frequency the describing-function
        conductance :func:`orifice_describing_conductance` consistent with the
        pressure difference the motion of input amplitude ``amplitude`` produces.
    amplitude : float
        Input displacement amplitude [m], > 0; used by ``"describing"`` (and to
        report the pressure-difference amplitude otherwise). Default 0.012.
    model : str
        Model name, one of :data:`~airsusp.models.MODELS` (default the paper's
        base-excited 1-DOF model).
    valve_diameter : float, optional
        Orifice diameter d [m] for ``None``/``"describing"``; default
        ``params.valve_diameter``.

    Returns
    -------
    xarray.DataArray
        ``H`` against ``frequency`` [Hz], with coordinates ``period_multiple``
        (always 1: a linear response has the input's period), ``conductance``
        [kg/(s Pa)], ``pressure_difference_amplitude`` [Pa] (of P_r - P_sp at
        the given input amplitude) and ``phase`` [deg] of Z/Z0 (negative: the
        body lags the input); attributes name
        the method (``linear``), the conductance mode, the closed/open air
        stiffness [N/m] and the parameter set (JSON).
    """
    spec = get_model(model)
    frequencies = validate_frequencies(frequency)
    if not (np.isfinite(amplitude) and amplitude > 0):
        raise ParameterError("amplitude", amplitude, "> 0 [m]")
    diameter = orifice_diameter(params, valve_diameter)
    air = params.air_spring == "on"
    spring = linearise_air_spring(params)
    pressure_amplitude = np.zeros(frequencies.size)
    if isinstance(conductance, str):
        if conductance != "describing":
            raise ParameterError("conductance", conductance,
                                 "a number >= 0 [kg/(s Pa)], 'describing' or None")
        mode = "describing"
        values = np.zeros(frequencies.size)
        if air and diameter > 0:
            for i, f in enumerate(frequencies):
                pressure_amplitude[i], values[i] = _consistent_pressure_amplitude(
                    params, spring, spec.name, float(f), float(amplitude), diameter)
    else:
        if conductance is None:
            mode = "small-signal"
            value = orifice_small_signal_conductance(params, diameter)
        else:
            mode = "fixed"
            value = _validate_conductance(conductance)
        values = np.full(frequencies.size, value)
    if air:
        stiffness = spring.complex_stiffness(frequencies, values)
    else:
        stiffness = np.zeros(frequencies.size, dtype=complex)
    body, deflection = _response_ratios(params, spec.name, frequencies, stiffness)
    if air and mode != "describing":
        pressure_amplitude = np.abs(spring.pressure_difference_per_extension(
            frequencies, values) * deflection) * amplitude
    return xr.DataArray(
        np.abs(body), dims=("frequency",),
        coords={"frequency": ("frequency", frequencies, {"units": "Hz"}),
                "period_multiple": ("frequency", np.ones(frequencies.size, dtype=int),
                                    {"description": "linear model: always 1"}),
                "conductance": ("frequency", values, {"units": "kg/(s Pa)"}),
                "pressure_difference_amplitude": ("frequency", pressure_amplitude,
                                                  {"units": "Pa"}),
                "phase": ("frequency", np.degrees(np.angle(body)),
                          {"units": "degree",
                           "long_name": "phase of Z relative to Z0 (negative: lags)"})},
        name="H",
        attrs={"long_name": "transfer function of vertical displacement |Z|/|Z0| (linearised)",
               "units": "1", "method": "linear", "conductance_mode": mode,
               "controller": "fixed", "model": spec.name, "amplitude_m": float(amplitude),
               "valve_diameter_m": diameter,
               "closed_stiffness_n_per_m": spring.closed_stiffness if air else 0.0,
               "open_stiffness_n_per_m": spring.open_stiffness if air else 0.0,
               "parameters": json.dumps(parameters_to_mapping(params))})
