"""Frequency responses and modes of a model's linear state space (the half car's page, section 4).

Reads a :class:`~airsusp.models.state_space.LinearSystem` (a model's
linearisation hook returns it) and knows nothing of the model::

    Y(w) = [C (i w I - A)^-1 (B_r + i w B_v) + D_r + i w D_v] U(w)

for input phasors ``U`` (one per road track). The modes are the eigenvalues
of A: a complex pair ``lambda = -zeta w_n +- i w_n sqrt(1 - zeta^2)`` per
oscillatory mode (natural frequency ``w_n = |lambda|``, damping ratio
``zeta = -Re lambda / |lambda|``), real eigenvalues for relaxations
(time constant ``-1 / lambda``) and zeros for conserved quantities. The
zeros are set apart first, from the structure: their number is the rank
deficiency of A (the dimension of its null space, one per conserved
quantity, e.g. a closed air circuit's mass), the rank taken of A balanced by
a diagonal similarity (:func:`scipy.linalg.matrix_balance`: the same
eigenvalues, rows and columns of like size whatever the states' units) with
the tolerance ``1e-9 ||A_bal||_2``; that many eigenvalues of least modulus,
and any below ``1e-9 ||A_bal||_2`` [1/s], are zeros. Only the others are
split into real ones and complex pairs: a multiple zero eigenvalue comes out
of LAPACK as a cluster of size ~1e-14 ||A_bal||, often a complex pair, that
would otherwise pass for an oscillatory mode of ~0 Hz. A mode
is named by the mechanical coordinate holding most of its kinetic energy
``I_j |q_j|^2`` (:attr:`LinearSystem.coordinate_labels`), each coordinate
naming one mode (an assignment maximising the summed shares: near a
crossing two modes may both be mostly pitch); its shape is the
eigenvector's coordinates divided by that coordinate's.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
import xarray as xr

from airsusp.errors import ParameterError
from airsusp.models import get_model
from airsusp.models.linearisation import validate_frequencies
from airsusp.models.state_space import LinearSystem
from airsusp.params import parameters_to_mapping

__all__ = ["Mode", "linear_comfort", "linear_output_response", "modal_analysis",
           "model_linear_system", "relaxation_times", "state_space_response"]

# |Im lambda| / |lambda| below which a non-zero eigenvalue counts as real (a relaxation).
_REAL_TOLERANCE = 1e-9
# Singular values of the balanced A, and |lambda| [1/s], below this times its
# 2-norm count as zero (module docstring).
_ZERO_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Mode:
    """One oscillatory mode of a linear system.

    Attributes
    ----------
    label : str
        Name from its coordinate (``bounce``, ``pitch`` ...; module docstring).
    frequency : float
        Undamped natural frequency f_n = |lambda| / (2 pi) [Hz].
    damped_frequency : float
        Im lambda / (2 pi) [Hz].
    damping_ratio : float
        zeta = -Re lambda / |lambda| [-].
    shape : dict of str to complex
        Coordinate amplitudes divided by the named coordinate's [unit / unit].
    energy_shares : dict of str to float
        Kinetic-energy share I_j |q_j|^2 / sum of each coordinate [-].
    eigenvalue : complex
        lambda [1/s].
    """

    label: str
    frequency: float
    damped_frequency: float
    damping_ratio: float
    shape: dict[str, complex]
    energy_shares: dict[str, float]
    eigenvalue: complex


def state_space_response(system: LinearSystem, frequency: np.ndarray,
                         input_weights: np.ndarray) -> dict[str, np.ndarray]:
    """Complex response of every output to the inputs ``input_weights`` [unit per input unit].

    Parameters
    ----------
    system : LinearSystem
        The linear model.
    frequency : ndarray
        Frequencies f [Hz], > 0.
    input_weights : ndarray, shape (len(f), k)
        Input phasors U(f) of the k inputs.

    Returns
    -------
    dict of str to ndarray of complex
        Output name -> Y(f).
    """
    frequency = np.asarray(frequency, dtype=float)
    weights = np.asarray(input_weights, dtype=complex)
    if weights.shape != (frequency.size, len(system.input_names)):
        raise ParameterError("input_weights", weights.shape,
                             f"shape ({frequency.size}, {len(system.input_names)})")
    n = system.state_count
    outputs = np.empty((len(system.output_names), frequency.size), dtype=complex)
    identity = np.eye(n)
    for index, f in enumerate(frequency):
        s = 2j * np.pi * f
        u = weights[index]
        forcing = (system.b_displacement + s * system.b_velocity) @ u
        state = np.linalg.solve(s * identity - system.a, forcing)
        outputs[:, index] = (system.c @ state
                             + (system.d_displacement + s * system.d_velocity) @ u)
    return {name: outputs[i] for i, name in enumerate(system.output_names)}


def _eigen(system: LinearSystem) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Eigenvalues [1/s] and eigenvectors of A, which are zero, and how many A conserves.

    Returns
    -------
    values : ndarray of complex, shape (n,)
        The eigenvalues lambda of A [1/s].
    vectors : ndarray of complex, shape (n, n)
        The eigenvectors (columns; each state in its unit, arbitrary scale).
    zero : ndarray of bool, shape (n,)
        Which eigenvalues are zero: the ``conserved`` of least modulus and
        any with |lambda| <= 1e-9 ||A_bal||_2 (module docstring).
    conserved : int
        Rank deficiency of A, n - rank(A_bal) at the tolerance
        1e-9 ||A_bal||_2: the number of conserved quantities [-].
    """
    from scipy.linalg import matrix_balance

    a = np.asarray(system.a, dtype=float)
    values, vectors = np.linalg.eig(a)
    if not a.size:
        return values, vectors, np.zeros(0, dtype=bool), 0
    balanced, _ = matrix_balance(a, permute=False, separate=True)
    tolerance = _ZERO_TOLERANCE * np.linalg.norm(balanced, 2)
    conserved = a.shape[0] - int(np.linalg.matrix_rank(balanced, tol=tolerance))
    zero = np.abs(values) <= tolerance
    zero[np.argsort(np.abs(values), kind="stable")[:conserved]] = True
    return values, vectors, zero, conserved


def modal_analysis(system: LinearSystem) -> list[Mode]:
    """The oscillatory modes of a linear system, lowest natural frequency first.

    Parameters
    ----------
    system : LinearSystem
        The linear model.

    Returns
    -------
    list of Mode
        One per complex-conjugate eigenvalue pair (the one with Im > 0),
        the zero eigenvalues (conserved quantities, module docstring) left
        out before the pairs are told from the real ones.
    """
    values, vectors, zero, _ = _eigen(system)
    indices = system.coordinate_indices()
    inertias = np.asarray(system.coordinate_inertias)
    found = []
    for value, vector, is_zero in zip(values, vectors.T, zero, strict=True):
        if is_zero or value.imag <= _REAL_TOLERANCE * abs(value):
            continue
        q = vector[indices]
        energy = inertias * np.abs(q) ** 2
        found.append((value, q, energy / energy.sum()))
    labels = _assign_labels(np.array([shares for _, _, shares in found]).reshape(
        len(found), len(indices)))
    modes = []
    for (value, q, shares), dominant in zip(found, labels, strict=True):
        size = abs(value)
        shape = q / q[dominant]
        modes.append(Mode(
            label=system.coordinate_labels[dominant],
            frequency=float(size / (2 * np.pi)),
            damped_frequency=float(value.imag / (2 * np.pi)),
            damping_ratio=float(-value.real / size),
            shape={name: complex(v) for name, v in zip(system.coordinates, shape, strict=True)},
            energy_shares={name: float(v) for name, v in zip(system.coordinates, shares,
                                                             strict=True)},
            eigenvalue=complex(value)))
    return sorted(modes, key=lambda mode: mode.frequency)


def _assign_labels(shares: np.ndarray) -> list[int]:
    """Each mode's coordinate: distinct ones maximising the summed energy shares.

    Near a crossing two modes can hold most of their energy in the same
    coordinate (veering); the assignment then still names each coordinate
    once. Modes beyond the number of coordinates take their dominant one.
    """
    from scipy.optimize import linear_sum_assignment

    labels = [int(np.argmax(row)) for row in shares]
    if shares.size:
        rows, columns = linear_sum_assignment(-shares)
        for row, column in zip(rows, columns, strict=True):
            labels[row] = int(column)
    return labels


def relaxation_times(system: LinearSystem) -> tuple[np.ndarray, int]:
    """Time constants of the real (non-oscillatory) modes and the count of zero modes.

    Parameters
    ----------
    system : LinearSystem
        The linear model.

    Returns
    -------
    times : ndarray
        -1 / lambda of each real, non-zero eigenvalue [s], ascending.
    zeros : int
        Number of zero eigenvalues: the rank deficiency of A (balanced, at
        the tolerance 1e-9 ||A_bal||_2; module docstring), one per conserved
        quantity (e.g. a closed circuit's air mass) [-]. Counted from the
        structure, not from how LAPACK happens to round the multiple zero.
    """
    values, _, zero, conserved = _eigen(system)
    real = [v.real for v, is_zero in zip(values, zero, strict=True)
            if not is_zero and abs(v.imag) <= _REAL_TOLERANCE * abs(v)]
    times = np.sort([-1.0 / v for v in real])
    return times, conserved


def model_linear_system(params, model, conductance: float | None = None) -> LinearSystem:
    """A model's state-space linearisation, through its declared hook.

    Parameters
    ----------
    params : Parameters or HalfCarParameters
        The model's parameter set.
    model : str or ModelSpec
        A model whose declaration has a ``linear_system(params, conductance)``
        hook returning a :class:`LinearSystem`.
    conductance : float, optional
        Linear conductance of the valves [kg/(s Pa)] (``inf``: wide open);
        default the model's small-signal orifice slopes.

    Returns
    -------
    LinearSystem
    """
    spec = get_model(model)
    hook = getattr(spec, "linear_system", None)
    if hook is None:
        raise ParameterError("model", spec.name, "a model declaring a state-space "
                                                 "linearisation (a linear_system hook)")
    return hook(params, conductance)


def linear_output_response(params, frequency, model, output: str | None = None,
                           axle_input: str = "heave", speed: float | None = None,
                           conductance: float | None = None) -> xr.DataArray:
    """|Y / Z_r,first| of one output of a model's state-space linearisation.

    Parameters
    ----------
    params : Parameters or HalfCarParameters
        The model's parameter set.
    frequency : float or array of float
        Frequencies f [Hz], > 0.
    model : str or ModelSpec
        The model (:func:`model_linear_system`).
    output : str, optional
        A declared output name; default the first (the body displacement).
    axle_input : str
        ``heave``, ``pitch`` or ``road`` (:meth:`LinearSystem.input_weights`).
    speed : float, optional
        Forward speed [m/s] for ``road``.
    conductance : float, optional
        Valve conductance [kg/(s Pa)]; default the small-signal slopes.

    Returns
    -------
    xarray.DataArray
        ``H`` (magnitude, in the output's unit per metre of the first road
        input) against ``frequency`` [Hz], coordinates ``phase`` [deg] and
        ``period_multiple`` (1); attributes name the model, output, unit,
        axle input, speed, method ``linear``, the conductances and the
        parameters (JSON).
    """
    frequencies = validate_frequencies(frequency)
    system = model_linear_system(params, model, conductance)
    name = system.output_names[0] if output is None else output
    if name not in system.output_names:
        from airsusp.errors import unknown_name

        raise unknown_name(name, name, system.output_names, "the model's outputs")
    response = state_space_response(system, frequencies,
                                    system.input_weights(frequencies, axle_input, speed))[name]
    unit = system.output_units[system.output_index(name)]
    return xr.DataArray(
        np.abs(response), dims=("frequency",),
        coords={"frequency": ("frequency", frequencies, {"units": "Hz"}),
                "period_multiple": ("frequency", np.ones(frequencies.size, dtype=int)),
                "phase": ("frequency", np.degrees(np.angle(response)), {"units": "degree"})},
        name="H",
        attrs={"long_name": f"|{name}| per unit first road input (linearised)",
               "units": f"{unit}/m", "method": "linear", "model": get_model(model).name,
               "output": name, "axle_input": axle_input,
               "speed_m_per_s": float("nan") if speed is None else float(speed),
               "conductances": json.dumps(system.conductances),
               "parameters": json.dumps(parameters_to_mapping(params))})


def linear_comfort(params, model, speed: float, road_class: str = "C",
                   conductance: float | None = None, fmin: float = 0.1, fmax: float = 80.0,
                   points: int = 2000) -> dict[str, float]:
    """Weighted r.m.s. of the model's declared comfort outputs on an ISO 8608 road.

    The road under the first track has the temporal one-sided PSD
    ``G(f) = G_d(f / v) / v`` (ISO 8608, :func:`airsusp.roads.iso8608_psd`);
    every other track sees the same road delayed by its offset / v (the
    ``road`` input phasors). Each output in
    :attr:`LinearSystem.comfort_outputs` is weighted by its ISO 2631-1 curve
    (:func:`airsusp.analysis.comfort.spectral_weighted_rms`).

    Parameters
    ----------
    params : Parameters or HalfCarParameters
        The model's parameter set.
    model : str or ModelSpec
        The model (:func:`model_linear_system`).
    speed : float
        Forward speed v [m/s], > 0.
    road_class : str
        ISO 8608 class ``A`` .. ``H``.
    conductance : float, optional
        Valve conductance [kg/(s Pa)]; default the small-signal slopes.
    fmin, fmax : float
        Integration band [Hz], 0 < fmin < fmax (ISO 2631-1: 0.5-80 Hz for comfort).
    points : int
        Log-spaced frequencies in the band [-].

    Returns
    -------
    dict of str to float
        ``<output>_<curve>`` -> weighted r.m.s. [output unit], and
        ``<output>_rms`` -> unweighted r.m.s.
    """
    from airsusp.analysis.comfort import spectral_weighted_rms
    from airsusp.roads import iso8608_psd

    if not (np.isfinite(speed) and speed > 0):
        raise ParameterError("speed", speed, "> 0 [m/s]")
    if not (0 < fmin < fmax):
        raise ParameterError("fmin", fmin, f"0 < fmin < fmax = {fmax} [Hz]")
    system = model_linear_system(params, model, conductance)
    if not system.comfort_outputs:
        raise ParameterError("model", get_model(model).name, "a linear model declaring "
                                                             "comfort outputs")
    frequency = np.geomspace(fmin, fmax, int(points))
    psd = iso8608_psd(frequency / speed, road_class) / speed
    responses = state_space_response(system, frequency,
                                     system.input_weights(frequency, "road", speed))
    values = {}
    for name, curve in system.comfort_outputs:
        values[f"{name}_{curve}"] = spectral_weighted_rms(frequency, responses[name], psd, curve)
        values[f"{name}_rms"] = spectral_weighted_rms(frequency, responses[name], psd, None)
    return values
