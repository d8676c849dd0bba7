"""``airsusp linear`` for a model with a state-space linearisation: modes, H, comfort.

Prints the modes (natural frequency, damping ratio, shape), the pneumatic
relaxation times and the conserved air masses, then H of one output against
the first road input, and optionally the ISO 2631-1 weighted comfort on an
ISO 8608 road (docs/halfcar.md section 4).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from airsusp.cli.common import atomic_write, dump_json
from airsusp.params import parameters_to_mapping

__all__ = ["modes_payload", "state_space_command"]


def _shape_text(shape: dict[str, complex]) -> str:
    parts = []
    for name, value in shape.items():
        sign = "-" if abs(np.angle(value)) > math.pi / 2 else ""
        parts.append(f"{name} {sign}{abs(value):.3g}")
    return ", ".join(parts)


def modes_payload(system) -> dict:
    """Modes, relaxation times and conserved count of a linear system, JSON ready.

    Parameters
    ----------
    system : LinearSystem
        The model's linearisation.

    Returns
    -------
    dict
        ``modes`` (label, frequency_hz, damped_frequency_hz, damping_ratio,
        shape as {coordinate: [re, im]}, energy_shares), ``relaxation_times_s``
        [s], ``conserved`` (the zero eigenvalues: the rank deficiency of A,
        :func:`~airsusp.analysis.modal.relaxation_times`) [-] and
        ``conductances_kg_per_s_pa`` (null: wide open).
    """
    from airsusp.analysis.modal import modal_analysis, relaxation_times

    times, zeros = relaxation_times(system)
    return {
        "modes": [{"label": m.label, "frequency_hz": m.frequency,
                   "damped_frequency_hz": m.damped_frequency,
                   "damping_ratio": m.damping_ratio,
                   "shape": {k: [v.real, v.imag] for k, v in m.shape.items()},
                   "energy_shares": m.energy_shares}
                  for m in modal_analysis(system)],
        "relaxation_times_s": times,
        "conserved": zeros,
        "conductances_kg_per_s_pa": {k: (v if math.isfinite(v) else None)
                                     for k, v in system.conductances.items()},
    }


def state_space_command(params, model: str, frequency: np.ndarray, conductance: float | None,
                        output: str | None, axle_input: str, speed: float | None,
                        road_class: str | None, json_output: bool, plot: Path | None) -> None:
    """Run ``airsusp linear`` on a state-space model and print its result.

    Parameters
    ----------
    params : Parameters or HalfCarParameters
        The model's parameter set.
    model : str
        Model name.
    frequency : ndarray
        Frequencies [Hz].
    conductance : float or None
        Valve conductance [kg/(s Pa)], None for the small-signal slopes.
    output : str or None
        Output whose H is printed.
    axle_input : str
        ``heave``, ``pitch`` or ``road``.
    speed : float or None
        Forward speed [m/s].
    road_class : str or None
        ISO 8608 class for the comfort figures (needs ``speed``).
    json_output : bool
        One JSON object on stdout instead of the text.
    plot : Path or None
        PNG of |H| and its phase.
    """
    from airsusp.analysis.modal import linear_comfort, linear_output_response, model_linear_system
    from airsusp.errors import ParameterError

    system = model_linear_system(params, model, conductance)
    response = linear_output_response(params, frequency, model, output, axle_input, speed,
                                      conductance)
    comfort = None
    if road_class is not None:
        if speed is None:
            raise ParameterError("speed", None, "a speed > 0 [m/s] with --road-class")
        comfort = linear_comfort(params, model, speed, road_class, conductance)
    payload = {"model": model, **modes_payload(system), "output": response.attrs["output"],
               "unit": response.attrs["units"], "axle_input": axle_input,
               "speed_m_per_s": speed, "frequency_hz": response["frequency"].values,
               "H": response.values, "phase": response["phase"].values,
               "comfort": comfort, "road_class": road_class,
               "parameters": parameters_to_mapping(params)}
    if plot is not None:
        from airsusp.plotting import plot_transfer_functions

        def _save(path: Path) -> None:
            fig, _ = plot_transfer_functions(
                [response], labels=[f"{payload['output']} [{payload['unit']}], {axle_input}"],
                title=f"linearised {model}")
            fig.savefig(path, format="png", dpi=120)

        atomic_write(plot, _save)
    if json_output:
        sys.stdout.write(dump_json(payload) + "\n")
        return
    lines = [f"modes of the linearised {model}:"]
    for mode in payload["modes"]:
        shape = {k: complex(*v) for k, v in mode["shape"].items()}
        lines.append(f"  {mode['label']:<16} f_n = {mode['frequency_hz']:8.4f} Hz   "
                     f"zeta = {mode['damping_ratio']:.4f}   shape: {_shape_text(shape)}")
    times = ", ".join(f"{t:.4g}" for t in payload["relaxation_times_s"]) or "none"
    lines.append(f"relaxation times [s]: {times}; conserved quantities (zero "
                 f"eigenvalues): {payload['conserved']}")
    lines.append(f"H of {payload['output']} [{payload['unit']}] to the first road input, "
                 f"axle input {axle_input}:")
    for f, h, p in zip(payload["frequency_hz"], payload["H"], payload["phase"], strict=True):
        lines.append(f"f = {f:9.4f} Hz   H = {h:.6g}   phase = {p:8.3f} deg")
    if comfort is not None:
        lines.append(f"comfort on an ISO 8608 class {road_class} road at {speed:g} m/s "
                     "(ISO 2631-1 weighted r.m.s.):")
        lines += [f"  {name} = {value:.6g}" for name, value in comfort.items()]
    sys.stdout.write("\n".join(lines) + "\n")
