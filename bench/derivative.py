"""Micro benchmark of one evaluation of the compiled engine's derivative.

Usage::

    python bench/derivative.py [--calls 2000000] [--only "quarter2 road"]

Prints one JSON object on stdout (progress on stderr)::

    {"quarter1 sine fixed": {"derivative_ns": ..., "rhs_ns": ..., "ratio": ...,
                             "input_ns": ..., "orifice_ns": ..., "gas_ns": ...,
                             "geometry_ns": ..., "blend_share": ...,
                             "no_flow_share": ...}, ...}

Each case is evaluated at the states of a real run, not at one state: the
samples (time, state, valve mode) of a short time history on the compiled
engine (a sine of 0.012 m on quarter1 at 2 Hz, 5 s; 10 s of ISO 8608 class-C
road at 20 m/s on quarter2; the half car on a sine), so that the branches
an evaluation takes (the orifice's regularised band, the closed valve of
an off mode, the choked regime) come in the proportions a run has them.
Every timed loop is compiled without reference counting, as the engines'
integration path is (``_nrt=False``).

``derivative_ns`` is one :func:`airsusp.engine.batch_integrator.derivative`
call (inputs of every track, each channel's valve command and lag, the
model's right-hand side); ``rhs_ns`` the model's own right-hand side alone
(the inputs and diameters computed beforehand), in the same process (the
baseline); ``ratio`` their quotient, the cost of the engine's layer.
``input_ns`` is :func:`~airsusp.excitation.excitation_input` alone,
``orifice_ns`` :func:`~airsusp.physics.orifice.orifice_mass_flow`,
``gas_ns`` :func:`~airsusp.physics.gas.pressure_rates` (with the two
logarithms it takes) and ``geometry_ns``
:func:`~airsusp.physics.geometry.interpolate_geometry`, each at the same
samples (quarter cars only). ``blend_share`` is the share of samples in the
orifice's regularised band, ``no_flow_share`` of those with no flow (a
closed valve). Best of five repetitions each.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np
from numba import njit

from airsusp.engine.batch_integrator import derivative, make_problem, raw_factors
from airsusp.engine.cases import Case
from airsusp.excitation import Sine, excitation_input
from airsusp.models import layout as L
from airsusp.models.compiled import model_rhs
from airsusp.params import load_preset
from airsusp.physics.gas import pressure_rates
from airsusp.physics.geometry import interpolate_geometry
from airsusp.physics.orifice import orifice_mass_flow
from airsusp.roads import parse_road
from airsusp.simulation import simulate

#: (name, model, law, excitation kind, duration [s]).
WORKLOAD = [("quarter1 sine fixed", "quarter1", "fixed", "sine", 5.0),
            ("quarter1 sine direct", "quarter1", "direct", "sine", 5.0),
            ("quarter1 sine skyhook-continuous", "quarter1", "skyhook-continuous", "sine", 5.0),
            ("quarter2 road fixed", "quarter2", "fixed", "road", 10.0),
            ("quarter2 road direct", "quarter2", "direct", "road", 10.0),
            ("quarter2 road skyhook-continuous", "quarter2", "skyhook-continuous", "road",
             10.0),
            ("halfcar sine fixed", "halfcar", "fixed", "sine", 5.0),
            ("halfcar sine direct", "halfcar", "direct", "sine", 5.0)]


@njit(cache=False, _nrt=False)
def _derivative_loop(problem, times, states, modes, dy, calls):
    total = 0.0
    count = times.shape[0]
    k = 0
    for _ in range(calls):
        derivative(problem, times[k], states[k], dy, modes[k])
        total += dy[1]
        k = k + 1 if k + 1 < count else 0
    return total


@njit(cache=False, _nrt=False)
def _rhs_loop(problem, inputs, diameters, states, dy, calls):
    total = 0.0
    count = states.shape[0]
    k = 0
    for _ in range(calls):
        model_rhs(problem[0], states[k], dy, problem[2], problem[3], problem[4], problem[5],
                  problem[6], diameters[k], inputs[k])
        total += dy[1]
        k = k + 1 if k + 1 < count else 0
    return total


@njit(cache=False, _nrt=False)
def _input_loop(problem, times, calls):
    total = 0.0
    count = times.shape[0]
    k = 0
    for _ in range(calls):
        displacement, velocity = excitation_input(problem[7], times[k], problem[8],
                                                  problem[9], problem[10])
        total += displacement + velocity
        k = k + 1 if k + 1 < count else 0
    return total


@njit(cache=False, _nrt=False)
def _orifice_loop(p, springs, reservoirs, diameters, calls):
    total = 0.0
    count = springs.shape[0]
    k = 0
    for _ in range(calls):
        total += orifice_mass_flow(springs[k], reservoirs[k], diameters[k],
                                   p[L.DISCHARGE_COEFFICIENT], p[L.GAS_CONSTANT],
                                   p[L.TEMPERATURE], p[L.ORIFICE_EPS])
        k = k + 1 if k + 1 < count else 0
    return total


@njit(cache=False, _nrt=False)
def _gas_loop(p, springs, reservoirs, volumes, rates, flows, calls):
    total = 0.0
    count = springs.shape[0]
    k = 0
    for _ in range(calls):
        spring_log = math.log(springs[k] / p[L.PRESSURE])
        reservoir_log = math.log(reservoirs[k] / p[L.PRESSURE])
        a, b = pressure_rates(springs[k], volumes[k], rates[k], reservoirs[k],
                              p[L.RESERVOIR_VOLUME], flows[k], p[L.PRESSURE],
                              p[L.POLYTROPIC_INDEX], p[L.GAS_CONSTANT], p[L.TEMPERATURE],
                              spring_log, reservoir_log)
        total += a + b
        k = k + 1 if k + 1 < count else 0
    return total


@njit(cache=False, _nrt=False)
def _geometry_loop(heights, volumes, areas, extrapolate, h, calls):
    total = 0.0
    count = h.shape[0]
    k = 0
    for _ in range(calls):
        volume, slope, area, inside = interpolate_geometry(h[k], heights, volumes, areas,
                                                           extrapolate)
        total += volume + slope + area
        k = k + 1 if k + 1 < count else 0
    return total


@njit(cache=False)
def _modes(problem, times, states, out, channels, modes):
    """Valve mode bit mask of each sample (factor products > 0 per channel)."""
    for k in range(times.shape[0]):
        raw_factors(problem, times[k], states[k], out)
        mode = 0
        for c in range(channels):
            if out[2 * c] * out[2 * c + 1] > 0.0:
                mode |= 1 << c
        modes[k] = mode


@njit(cache=False)
def _prepared(problem, times, states, modes, inputs, diameters, dy):
    """Each sample's inputs and valve diameters, as derivative computes them."""
    for k in range(times.shape[0]):
        derivative(problem, times[k], states[k], dy, modes[k])
        inputs[k, :] = problem[16]
        diameters[k, :] = problem[15]


def _case(name: str, model: str, law: str, kind: str, duration: float):
    params = load_preset("halfcar-passenger-car" if model == "halfcar" else "paper-default")
    excitation = (Sine(2.0, 0.012) if kind == "sine"
                  else parse_road("iso8608:C", 20.0, duration, seed=1))
    case = Case(params, excitation, law, model)
    result = simulate(params, excitation, duration, controller=law, model=model,
                      sample_rate=2000.0)
    names = case.state_names()
    states = np.ascontiguousarray(np.column_stack([result.states[n] for n in names]))
    times = np.ascontiguousarray(result.time, dtype=np.float64)
    vector, heights, volumes, areas, extrapolate = case.model.pack(case.params)
    arrays = [np.ascontiguousarray(a, dtype=np.float64) for a in case.excitation.arrays()]
    problem = make_problem(case.model.code, case.controller.code, vector, heights, volumes,
                           areas, extrapolate, int(case.excitation.kind), *arrays,
                           case.model.body_velocity_index, case.model.pressure_index,
                           case.track_table(), 0, False)
    channels = len(case.model.channels)
    modes = np.zeros(times.size, dtype=np.int64)
    _modes(problem, times, states, np.zeros(2 * channels), channels, modes)
    inputs = np.zeros((times.size, problem[16].size))
    diameters = np.zeros((times.size, problem[15].size))
    _prepared(problem, times, states, modes, inputs, diameters, np.empty(states.shape[1]))
    return case, problem, times, states, modes, inputs, diameters


def _best(loop, arguments: tuple, calls: int) -> float:
    """Best of five, in CPU time of this thread [ns per call] (the machine is shared)."""
    loop(*arguments, 10)
    best = np.inf
    for _ in range(5):
        start = time.thread_time()
        loop(*arguments, calls)
        best = min(best, time.thread_time() - start)
    return best / calls * 1e9


def _pieces(case, problem, times, states, diameters, calls: int) -> dict:
    """The physics pieces alone, at the samples (a quarter car's one channel)."""
    p = problem[2]
    pressure = case.model.pressure_index
    springs = np.ascontiguousarray(states[:, pressure])
    reservoirs = np.ascontiguousarray(states[:, pressure + 1])
    d = np.ascontiguousarray(diameters[:, 0])
    lower = states[:, 2] if case.model.name == "quarter2" else np.zeros(times.size)
    height = p[L.DESIGN_HEIGHT] + states[:, 0] - lower
    geometry = [interpolate_geometry(h, *problem[3:7]) for h in height]
    volumes = np.array([g[0] for g in geometry])
    relative_velocity = states[:, 1] - (states[:, 3] if case.model.name == "quarter2"
                                        else np.array([excitation_input(problem[7], t,
                                                                        *problem[8:11])[1]
                                                       for t in times]))
    rates = np.array([g[1] for g in geometry]) * relative_velocity
    flows = np.array([orifice_mass_flow(s, r, dd, p[L.DISCHARGE_COEFFICIENT],
                                        p[L.GAS_CONSTANT], p[L.TEMPERATURE], p[L.ORIFICE_EPS])
                      for s, r, dd in zip(springs, reservoirs, d, strict=True)])
    deficit = 1.0 - np.minimum(springs, reservoirs) / np.maximum(springs, reservoirs)
    return {
        "input_ns": round(_best(_input_loop, (problem, times), calls), 1),
        "orifice_ns": round(_best(_orifice_loop, (p, springs, reservoirs, d), calls), 1),
        "gas_ns": round(_best(_gas_loop, (p, springs, reservoirs, volumes, rates, flows),
                              calls), 1),
        "geometry_ns": round(_best(_geometry_loop, (*problem[3:7], height), calls), 1),
        "blend_share": round(float(np.mean((deficit < p[L.ORIFICE_EPS]) & (d > 0))), 4),
        "no_flow_share": round(float(np.mean(flows == 0.0)), 4),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=2_000_000)
    parser.add_argument("--only", default="", help="run the cases whose name contains this")
    args = parser.parse_args()
    out = {}
    for name, model, law, kind, duration in WORKLOAD:
        if args.only not in name:
            continue
        print(f"{name} ...", file=sys.stderr, flush=True)
        case, problem, times, states, modes, inputs, diameters = _case(name, model, law, kind,
                                                                       duration)
        dy = np.empty(states.shape[1])
        engine = _best(_derivative_loop, (problem, times, states, modes, dy), args.calls)
        bare = _best(_rhs_loop, (problem, inputs, diameters, states, dy), args.calls)
        figures = {"samples": int(times.size), "derivative_ns": round(engine, 1),
                   "rhs_ns": round(bare, 1), "ratio": round(engine / bare, 3)}
        if model != "halfcar":
            figures.update(_pieces(case, problem, times, states, diameters, args.calls))
        out[name] = figures
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
