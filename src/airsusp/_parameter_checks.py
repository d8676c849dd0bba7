"""Checks a parameter set runs when it is built, installed from a layer above.

:class:`~airsusp.params.Parameters` and
:class:`~airsusp.vehicle_params.HalfCarParameters` refuse impossible values
themselves. The plausibility warnings (:mod:`airsusp.plausibility`: a unit
slip, legal but improbable) read the valve laws and the excitations, a layer
above the parameter sets, and import :mod:`airsusp.params` themselves; so a
parameter set does not import them (tests/test_layers.py: no import upwards,
no cycle) but calls :func:`run_checks`, and ``airsusp/__init__.py`` - which
Python runs before any submodule of the package - installs
:func:`airsusp.plausibility.warn_implausible` with :func:`install_check`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

__all__ = ["install_check", "run_checks"]

_CHECKS: list[Callable[..., Any]] = []


def install_check(check: Callable[..., Any]) -> Callable[..., Any]:
    """Run ``check(params, **options)`` on every new parameter set (usable as a decorator).

    Parameters
    ----------
    check : callable
        Called with the set and the keyword options of :func:`run_checks`;
        what it returns is ignored.
    """
    if check not in _CHECKS:
        _CHECKS.append(check)
    return check


def run_checks(params: Any, **options: Any) -> None:
    """Run the installed checks on ``params`` (a new, valid parameter set), in order.

    Parameters
    ----------
    params : Parameters or HalfCarParameters
        The set.
    **options
        Passed on to each check (``balance``, ``axles`` of
        :func:`airsusp.plausibility.warn_implausible`).
    """
    for check in _CHECKS:
        check(params, **options)
