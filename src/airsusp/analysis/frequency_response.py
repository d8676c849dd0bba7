"""Transfer function of vertical displacement H(f) = |Z(f)| / |Z0(f)| (docs/model.md section 6).

Two methods, labelled in every result:

* ``stepped``: one single-sine run per frequency, each to its periodic steady
  state; H from the DFT at the excitation frequency over whole response
  periods. Smooth curves.
* ``multisine``: the paper's ten-line poly-harmonic input; H at its ten lines
  from one run. For a nonlinear system the two differ.

Every H carries ``period_multiple``: the response period in input periods
(1, 2, 3 ...), or 0 where no periodic response was found (then H is the DFT
over the last input period, which depends on the window: flagged, never a
steady-state value).

The period multiple of a stepped-sine point is decided by the stability of
a converged orbit where the window test is not conclusive (``floquet``,
default ``decide``: :func:`~airsusp.analysis.steady_orbits.decide_period_multiples`):
a point left not periodic gets the period, H and phase of the stable orbit
(period <= 12 T) the run is heading to, found by shooting, and its Floquet
multipliers; a period-k point (k > 1) is checked for a stable orbit of a
divisor of k. Without such an orbit it stays not periodic (quasi-periodic or
chaotic: ``airsusp atlas`` tells which). A fixed valve costs nothing extra
(its window test is conclusive); an undecided switching-law point 0.03-0.3 s,
screened by the batch engine's own shooting and decided in parallel
(docs/nonlinear-dynamics.md section 2). ``floquet="full"`` (or True;
``airsusp tf --floquet``) adds the multipliers of every periodic point
(coordinate ``spectral_radius``); ``floquet="off"`` (or False; ``airsusp tf
--no-floquet``) keeps the window test alone.

Every H also carries ``phase`` [deg]: the phase of the body displacement's
fundamental relative to the input's, ``angle(Z / Z0)`` in [-180, 180], with
``z ~ Re(Z e^{i 2 pi f t})``. Negative: the body lags the input (0 at low
frequency, about -90 deg past the resonance of a spring-damper body).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from airsusp.analysis import steady_orbits
from airsusp.control import get_controller
from airsusp.engine import dispatch
from airsusp.engine.cases import Case, SteadyOptions, SteadyState
from airsusp.errors import ParameterError, require_type
from airsusp.excitation import Multisine, Sine
from airsusp.models import get_model
from airsusp.models.linearisation import validate_frequencies
from airsusp.models.registry import DEFAULT_MODEL
from airsusp.params import Parameters

if TYPE_CHECKING:
    import xarray as xr

# Not listed: frequency_response_values, the same computation without xarray
# (for the CLI), whose parameters are those documented on frequency_response.
__all__ = ["FrequencyResponse", "frequency_response", "validate_frequencies"]

METHODS = ("stepped", "multisine")


def frequency_response(params: Parameters, frequency: float | Sequence[float] | np.ndarray
                       | None = None, controller: str = "fixed", amplitude: float = 0.012,
                       method: str = "stepped", model: str = DEFAULT_MODEL,
                       engine: str | None = None, options: SteadyOptions | None = None,
                       multisine: Multisine | None = None,
                       progress: Callable[[int], None] | None = None,
                       output: str | None = None,
                       tracks: tuple[tuple[float, float], ...] = (),
                       floquet: bool | str | None = "decide") -> xr.DataArray:
    """Transfer function of vertical displacement H(f) = |Z(f)|/|Z0(f)| [-].

    Parameters
    ----------
    params : Parameters
        Model parameters.
    frequency : float or array of float, optional
        Excitation frequencies [Hz] for ``stepped`` (required there). For
        ``multisine`` the lines come from ``multisine`` (default: the paper's
        ten lines 0.5-30 Hz); if given, its min/max set the line range.
    controller : str
        Valve law name from :data:`airsusp.control.CONTROLLERS` (``fixed``,
        ``direct``, ``inverted``, ``skyhook``, ``groundhook`` ...).
    amplitude : float
        Input amplitude [m] (per line for the multisine), > 0. Default 0.012.
    method : str
        ``stepped`` or ``multisine``.
    model : str
        Model name, one of :data:`~airsusp.models.MODELS` (default the paper's
        base-excited 1-DOF model).
    engine : str, optional
        Engine name (``reference`` or ``batch``); default the fastest.
    options : SteadyOptions, optional
        Steady-state search and integrator options.
    multisine : Multisine, optional
        The multisine to use with ``method="multisine"``.
    progress : callable, optional
        Called with the number of runs finished, for progress bars.
    output : str, optional
        A response the model declares (``ModelSpec.responses``, e.g. a half
        car's ``pitch`` or ``front_tyre_load``); H is its amplitude over the
        input's (track 0) [output unit / m]. Default the model's first (the
        body displacement).
    tracks : tuple of (float, float)
        (delay [s], gain [-]) of input tracks 1, 2 ... of a multi-track
        model (:class:`~airsusp.engine.cases.Case`).
    floquet : str or bool
        ``decide`` (default; None too): period multiples the window test
        leaves open decided by orbit stability (module docstring);
        ``full`` (True): also the Floquet multipliers of every periodic
        point (coordinate ``spectral_radius``); ``off`` (False): the window
        test alone (docs/nonlinear-dynamics.md section 2). Stepped sine only.

    Returns
    -------
    xarray.DataArray
        ``H`` against ``frequency`` [Hz], with coordinates ``period_multiple``
        (0: not periodic) and ``phase`` [deg] (of Z relative to Z0, negative
        when the body lags; module docstring), and attributes naming method,
        controller, model, amplitude [m] and the parameter set (JSON).
    """
    return frequency_response_values(
        params, frequency, controller=controller, amplitude=amplitude, method=method,
        model=model, engine=engine, options=options, multisine=multisine,
        progress=progress, output=output, tracks=tracks, floquet=floquet).to_dataarray()


@dataclass(frozen=True)
class FrequencyResponse:
    """H(f) as plain arrays: what :func:`frequency_response` returns as a DataArray.

    ``frequency`` [Hz], ``H`` [-], ``phase`` [deg] (of Z relative to Z0,
    negative when the body lags) and ``period_multiple`` (0: not periodic)
    are arrays of one length; the rest labels the computation (``parameters``
    is the parameter set as JSON). ``multipliers`` (one array of complex
    Floquet multipliers per frequency, None where not computed: by default
    the points decided by shooting, with ``floquet="full"`` every periodic
    one) and ``spectral_radius`` (NaN there) are None with ``floquet="off"``
    and for a multisine.
    """

    frequency: np.ndarray
    H: np.ndarray
    phase: np.ndarray
    period_multiple: np.ndarray
    method: str
    controller: str
    model: str
    amplitude_m: float
    engine: str
    parameters: str
    output: str = "body_displacement"
    output_unit: str = "m"
    multipliers: tuple | None = None
    spectral_radius: np.ndarray | None = None

    def to_dataarray(self) -> xr.DataArray:
        """The :func:`frequency_response` DataArray (imports xarray)."""
        import xarray as xr

        return xr.DataArray(
            self.H, dims=("frequency",),
            coords={"frequency": ("frequency", self.frequency, {"units": "Hz"}),
                    "period_multiple": ("frequency", self.period_multiple,
                                        {"description": "response period in input periods; "
                                                        "0 = not periodic "
                                                        "(H window-dependent)"}),
                    "phase": ("frequency", self.phase,
                              {"units": "degree", "long_name": "phase of Z relative to Z0 "
                               "(fundamental; negative: the body lags the input)"}),
                    **({} if self.spectral_radius is None else {
                        "spectral_radius": ("frequency", self.spectral_radius,
                                            {"units": "1", "long_name": "largest |Floquet "
                                             "multiplier| of the orbit (NaN: not computed)"})})},
            name="H",
            attrs={"long_name": f"transfer function of {self.output} over the input "
                                "displacement |Z|/|Z0|",
                   "units": "1" if self.output_unit == "m" else f"{self.output_unit}/m",
                   "output": self.output, "method": self.method, "controller": self.controller,
                   "model": self.model, "amplitude_m": self.amplitude_m,
                   "engine": self.engine, "parameters": self.parameters})


def frequency_response_values(params: Parameters, frequency: float | Sequence[float]
                              | np.ndarray | None = None, controller: str = "fixed",
                              amplitude: float = 0.012, method: str = "stepped",
                              model: str = DEFAULT_MODEL, engine: str | None = None,
                              options: SteadyOptions | None = None,
                              multisine: Multisine | None = None,
                              progress: Callable[[int], None] | None = None,
                              output: str | None = None,
                              tracks: tuple[tuple[float, float], ...] = (),
                              floquet: bool | str | None = "decide") -> FrequencyResponse:
    """:func:`frequency_response` without xarray: the same H(f) as plain arrays.

    Takes the parameters of :func:`frequency_response` (same meaning, units
    and checks) and returns a :class:`FrequencyResponse`; for callers that do
    not need the DataArray (``airsusp tf`` without ``--out``/``--plot``), it
    saves importing xarray.
    """
    if method not in METHODS:
        raise ParameterError("method", method, "'stepped' or 'multisine'")
    mode = steady_orbits.floquet_mode(floquet)
    engine = engine or dispatch.DEFAULT_ENGINE
    law = get_controller(controller)
    spec = get_model(model)
    response = spec.responses[spec.response_number(output)]

    def case(excitation) -> Case:
        return Case(params, excitation, law, spec, tracks=tracks, output=output)

    if not (np.isfinite(amplitude) and amplitude > 0):
        raise ParameterError("amplitude", amplitude, "> 0 [m]")
    if method == "stepped":
        if frequency is None:
            raise ParameterError("frequency", None, "one or more frequencies > 0 [Hz]")
        lines = validate_frequencies(frequency)
        cases = [case(Sine(float(f), amplitude)) for f in lines]
        states, forced_radius = _steady_states(cases, options, engine, progress)
        if mode != "off":
            states = steady_orbits.decide_period_multiples(
                cases, states, engine, max((options or SteadyOptions()).max_multiple,
                                           steady_orbits.DECISION_MAX_MULTIPLE),
                forced_radius)
        if mode == "full":
            states = steady_orbits.orbit_multipliers(cases, states, engine)
        values = np.array([s.transmissibility[0] for s in states])
        phases = np.array([_phase(s)[0] for s in states])
        multiples = np.array([s.period_multiple or 0 for s in states], dtype=int)
    else:
        if multisine is None:
            if frequency is not None:
                lines = validate_frequencies(frequency)
                multisine = Multisine(amplitude=amplitude, f_min=float(lines.min()),
                                      f_max=float(lines.max()))
            else:
                multisine = Multisine(amplitude=amplitude)
        states = dispatch.run_steady_states([case(multisine)], options, engine, progress)
        lines = np.asarray(multisine.lines)
        values = states[0].transmissibility
        phases = _phase(states[0])
        multiples = np.full(lines.size, states[0].period_multiple or 0, dtype=int)
    found = (tuple(s.multipliers for s in states) if method == "stepped" and mode != "off"
             else None)
    return FrequencyResponse(
        frequency=lines, H=values, phase=phases, period_multiple=multiples, method=method,
        controller=law.name, model=spec.name, amplitude_m=float(amplitude), engine=engine,
        parameters=json.dumps(spec.parameters_mapping(params)), output=response.name,
        output_unit=response.unit, multipliers=found,
        spectral_radius=None if found is None else np.array(
            [np.nan if m is None else float(np.max(np.abs(m), initial=0.0)) for m in found]))


def _steady_states(cases: list[Case], options: SteadyOptions | None, engine: object,
                   progress: Callable[[int], None] | None
                   ) -> tuple[list[SteadyState], np.ndarray | None]:
    """The steady states, and on the batch engine its shooting's spectral radius per case.

    The radius (of the forced orbit where the engine found it unstable)
    screens the period decision (:func:`~airsusp.analysis.steady_orbits.decide_period_multiples`).
    """
    if engine == "batch" and dispatch.ENGINES.data.get("batch") in (
            "airsusp.engine.batch:run_batch", _batch_runner()):
        from airsusp.engine.batch import solve_batch

        if options is not None:
            require_type("options", options, SteadyOptions, "a SteadyOptions or None")
        run = solve_batch(cases, options or SteadyOptions(), progress)
        return run.states, run.spectral_radius
    return dispatch.run_steady_states(cases, options, engine, progress), None


def _batch_runner() -> object:
    from airsusp.engine.batch import run_batch

    return run_batch


def _phase(state: SteadyState) -> np.ndarray:
    """Phase of the response relative to the input at each line [deg], in [-180, 180]."""
    return np.degrees(np.angle(state.response / state.input))
