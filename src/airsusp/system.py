"""A suspension system as one object: parameters, model, valve law and input tracks.

:class:`System` carries what every analysis of one suspension shares, as a
python-control system does, so that a study reads
``system.frequency_response(f)`` instead of passing the same four pieces to
each call. Its methods are the module functions
(:func:`airsusp.frequency_response`, :func:`airsusp.simulate`,
:func:`airsusp.linear_transfer_function`, the steady-state engines), with
the system's pieces filled in: the functional form stays, and gives the
same numbers.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from airsusp.errors import ParameterError

__all__ = ["System"]


@dataclass(frozen=True)
class System:
    """One suspension: a parameter set, a model, a valve law and its input tracks.

    Parameters
    ----------
    params : Parameters or HalfCarParameters
        The parameter set (SI units; docs/parameters.md).
    model : str
        Model name (:data:`airsusp.MODELS`): ``quarter1`` (the paper's,
        docs/model.md section 1), ``quarter2``, ``halfcar``.
    controller : str
        Valve law (:data:`airsusp.CONTROLLERS`, docs/valve-laws.md).
    tracks : tuple of (float, float)
        (delay [s], gain [-]) of input tracks 1, 2, ... of a multi-track
        model (the half car's rear axle); empty for one track.

    Examples
    --------
    >>> import airsusp
    >>> car = airsusp.System(airsusp.load_preset(), controller="direct")
    >>> H = car.frequency_response([1.0, 1.3])          # doctest: +SKIP
    >>> run = car.simulate(airsusp.Sine(1.3), 10.0)      # doctest: +SKIP
    """

    params: Any
    model: str = "quarter1"
    controller: str = "fixed"
    tracks: tuple[tuple[float, float], ...] = field(default=())

    def __post_init__(self) -> None:
        from airsusp.control import get_controller
        from airsusp.models import get_model

        spec = get_model(self.model)        # a named error for an unknown model
        get_controller(self.controller)     # ... and for an unknown law
        if not isinstance(self.params, spec.parameters_type):
            raise ParameterError("params", type(self.params).__name__,
                                 f"a {spec.parameters_type.__name__} set for model "
                                 f"{spec.name}")

    def with_controller(self, controller: str) -> System:
        """The same system with another valve law."""
        return replace(self, controller=controller)

    def with_parameters(self, **changes: Any) -> System:
        """The same system with parameters changed (``dataclasses.replace``)."""
        return replace(self, params=self.params.replace(**changes))

    def frequency_response(self, frequency: float | Sequence[float] | np.ndarray | None = None,
                           *, amplitude: float = 0.012, method: str = "stepped",
                           engine: str | None = None, options=None, output: str | None = None,
                           floquet: bool | str | None = "decide"):
        """H(f) = |Z|/|Z0| at ``frequency`` [Hz] (:func:`airsusp.frequency_response`).

        ``amplitude`` [m] of the input; returns the labelled ``xarray.DataArray``.
        """
        from airsusp.analysis.frequency_response import frequency_response

        return frequency_response(self.params, frequency, controller=self.controller,
                                  amplitude=amplitude, method=method, model=self.model,
                                  engine=engine, options=options, output=output,
                                  tracks=self.tracks, floquet=floquet)

    def simulate(self, excitation, duration: float, *, sample_rate: float = 1000.0,
                 rtol: float | None = None, initial_state: np.ndarray | None = None,
                 engine: str = "batch"):
        """A time history of ``duration`` [s] under ``excitation`` (:func:`airsusp.simulate`).

        ``sample_rate`` [Hz] of the output; returns a :class:`SimulationResult`.
        """
        from airsusp.simulation import simulate

        return simulate(self.params, excitation, duration, controller=self.controller,
                        model=self.model, sample_rate=sample_rate, rtol=rtol,
                        initial_state=initial_state, engine=engine, tracks=self.tracks)

    def linear(self, frequency: float | Sequence[float] | np.ndarray, *,
               conductance: float | str | None = None, amplitude: float = 0.012):
        """The linearised model's transfer function at ``frequency`` [Hz].

        :func:`airsusp.linear_transfer_function` (docs/linear-model.md):
        ``conductance`` None for the small-signal orifice, ``"describing"``
        for the describing function at ``amplitude`` [m], or a value
        [kg/(s Pa)].
        """
        from airsusp.analysis.linear import linear_transfer_function

        return linear_transfer_function(self.params, frequency, conductance,
                                        amplitude=amplitude, model=self.model)

    def steady_state(self, excitation, *, engine: str | None = None, options=None):
        """The steady state under a periodic ``excitation`` (Sine or Multisine).

        Returns a :class:`SteadyState`: the Fourier coefficients of the
        response and the input at the excitation's lines, the period
        multiple, the final state (docs/frequency-response.md).
        """
        from airsusp.engine.cases import Case
        from airsusp.engine.dispatch import run_steady_states

        case = Case(self.params, excitation, self.controller, self.model, self.tracks)
        return run_steady_states([case], options, engine)[0]
