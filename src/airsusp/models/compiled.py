"""The model hooks of compiled code: one template per hook, bound to one model per kernel.

A compiled kernel calls a model through these functions (``model_rhs``,
``model_response``, ...). Each takes the model's ``code`` first, as the
engines pass it, but no longer branches on it: a template calls the names
``_RHS``, ``_RESPONSE``, ... which are bound to *one* model's compiled
functions and declared data when :mod:`airsusp.engine.specialise` makes the
model's copy of a kernel. So a kernel compiles the one model it runs, and a
new model adds nothing to another model's kernels (docs/performance.md,
"Kernels per model").

Unbound (a kernel compiled without specialising it) the names are plain
Python functions that numba cannot type: such a compile fails at once,
naming ``_RHS``, instead of running a wrong model. :func:`model_bindings`
gives the values of the names for a model declaration.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["HOOKS", "model_bindings", "model_channel_table", "model_invariants",
           "model_lower_velocity", "model_response", "model_response_index", "model_rhs",
           "model_spring_deflection", "model_state_count", "model_track_count"]


def _unbound(*args):
    """Placeholder of a model hook: kernels must be made per model (engine.specialise)."""
    raise RuntimeError("a model hook was called unbound: make the kernel per model with "
                       "airsusp.engine.specialise.for_model")


_RHS = _LOWER = _DEFLECTION = _INVARIANTS = _RESPONSE = _unbound
_RESPONSE_INDEX = _STATE_COUNT = _TRACK_COUNT = _unbound
_CHANNELS = _unbound


@njit(cache=True, inline="always")
def model_rhs(code, y, dy, p, heights, volumes, areas, extrapolate, diameters, inputs):
    """The model's right-hand side: writes ``dy``, returns its status.

    Arguments as :attr:`~airsusp.models.ModelSpec.rhs`, after the model code
    (not read: the kernel is the model's own): ``diameters`` the orifice
    diameter of each valve channel [m], ``inputs`` (displacement [m],
    velocity [m/s]) of each input track, interleaved.
    """
    return _RHS(y, dy, p, heights, volumes, areas, extrapolate, diameters, inputs)


@njit(cache=True, inline="always")
def model_lower_velocity(code, y, input_velocity):
    """Velocity of the air spring's lower end [m/s] (channel 0)."""
    return _LOWER(y, input_velocity)


@njit(cache=True, inline="always")
def model_spring_deflection(code, y, input_displacement):
    """Air-spring deflection h - h_e [m] (channel 0)."""
    return _DEFLECTION(y, input_displacement)


@njit(cache=True, inline="always")
def model_invariants(code, kind, p, heights, volumes, areas, x, inputs, out):
    """Conserved quantities of ``kind`` into ``out``; returns how many.

    ``kind`` as :mod:`airsusp.models.invariants`; ``inputs`` as :func:`model_rhs`.
    """
    return _INVARIANTS(kind, p, heights, volumes, areas, x, inputs, out)


@njit(cache=True, inline="always")
def model_response(code, k, y, inputs, p):
    """Value of declared response ``k`` at state y (:attr:`ModelSpec.responses`)."""
    return _RESPONSE(k, y, inputs, p)


@njit(cache=True, inline="always")
def model_response_index(code):
    """Index of the state the transfer function is taken of [-]."""
    return _RESPONSE_INDEX


@njit(cache=True, inline="always")
def model_state_count(code):
    """Number of the model's states (a lagging valve's diameters follow) [-]."""
    return _STATE_COUNT


@njit(cache=True, inline="always")
def model_track_count(code):
    """Number of input tracks the model takes [-]."""
    return _TRACK_COUNT


@njit(cache=True)
def model_channel_table(code):
    """(body velocity index, lower-end velocity index) of each valve channel, flat.

    A lower-end index ``-1 - k`` stands for input track k's velocity.
    """
    return _CHANNELS.copy()


#: The templates a kernel is specialised through (:mod:`airsusp.engine.specialise`).
HOOKS = (model_rhs, model_lower_velocity, model_spring_deflection, model_invariants,
         model_response, model_response_index, model_state_count, model_track_count,
         model_channel_table)


def model_bindings(spec) -> dict[str, object]:
    """The values of the hook names for one model declaration (a ``ModelSpec``)."""
    channels = np.zeros(2 * spec.channel_count, dtype=np.int64)
    for c, (body, lower, _) in enumerate(spec.channels):
        channels[2 * c] = body
        channels[2 * c + 1] = lower
    return {"_RHS": spec.rhs, "_LOWER": spec.lower_velocity,
            "_DEFLECTION": spec.spring_deflection, "_INVARIANTS": spec.invariants_function,
            "_RESPONSE": spec.response, "_RESPONSE_INDEX": int(spec.response_index),
            "_STATE_COUNT": int(spec.state_count), "_TRACK_COUNT": int(spec.road_tracks),
            "_CHANNELS": channels}
