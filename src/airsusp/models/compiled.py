"""The compiled functions of every registered model, selected by the declared code.

A compiled kernel takes the model as an integer (its ``code``,
:class:`~airsusp.models.ModelSpec`); each function here branches once on it
and calls that model's own compiled function, inlined as the engines always
called it (a first-class function pointer would not inline). The branches
are the only place that lists the models for compiled code: a new model
adds one branch to each function below, in registry order.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from airsusp.models.registry import MODELS

__all__ = ["model_lower_velocity", "model_response_index", "model_rhs",
           "model_spring_deflection"]

_SPECS = tuple(MODELS.values())
if tuple(spec.code for spec in _SPECS) != tuple(range(len(_SPECS))):
    raise RuntimeError("model codes must be their positions in MODELS")
_RHS_0, _RHS_1 = (spec.rhs for spec in _SPECS)
_LOWER_0, _LOWER_1 = (spec.lower_velocity for spec in _SPECS)
_DEFLECTION_0, _DEFLECTION_1 = (spec.spring_deflection for spec in _SPECS)
_RESPONSE_INDEX = np.array([spec.response_index for spec in _SPECS], dtype=np.int64)


@njit(cache=True, inline="always")
def model_rhs(code, y, dy, p, heights, volumes, areas, extrapolate, valve_diameter,
              input_displacement, input_velocity):
    """The right-hand side of model ``code``: writes ``dy``, returns its status.

    Arguments as :attr:`~airsusp.models.ModelSpec.rhs`, after the model code.
    """
    if code == 1:
        return _RHS_1(y, dy, p, heights, volumes, areas, extrapolate, valve_diameter,
                      input_displacement, input_velocity)
    return _RHS_0(y, dy, p, heights, volumes, areas, extrapolate, valve_diameter,
                  input_displacement, input_velocity)


@njit(cache=True, inline="always")
def model_lower_velocity(code, y, input_velocity):
    """Velocity of the air spring's lower end in model ``code`` [m/s]."""
    if code == 1:
        return _LOWER_1(y, input_velocity)
    return _LOWER_0(y, input_velocity)


@njit(cache=True, inline="always")
def model_spring_deflection(code, y, input_displacement):
    """Air-spring deflection h - h_e in model ``code`` [m]."""
    if code == 1:
        return _DEFLECTION_1(y, input_displacement)
    return _DEFLECTION_0(y, input_displacement)


@njit(cache=True, inline="always")
def model_response_index(code):
    """Index of the state the transfer function is taken of, in model ``code``."""
    return _RESPONSE_INDEX[code]
