"""The compiled batch engine: many steady-state runs at once, on all cores.

:func:`run_batch` takes the same cases and options as the scipy reference
engine (:func:`~airsusp.engine.dispatch.run_steady_states` with
``engine="reference"``) and returns the same
:class:`~airsusp.engine.cases.SteadyState` objects. Every run is packed into
flat arrays (parameters by :func:`~airsusp.models.layout.pack_parameters`,
geometry tables concatenated with offsets, excitation arrays padded per
run but passed to the kernel sliced to their own length) and integrated by
one compiled kernel, ``numba.prange`` over the runs. Each run is computed by
one thread from its own data only, so the numbers do not depend on the
thread count, on the other runs in the batch or on their order.

The method (details in :mod:`airsusp.engine.batch_integrator`,
:mod:`airsusp.engine.batch_radau` and :mod:`airsusp.engine.batch_steady`;
figures in docs/performance.md): Dormand-Prince 5(4) with PI step-size
control (:mod:`airsusp.engine.tableau`), or Radau IIA of order 5 where a run
measures stiff; valve switches located on the step's interpolant and the
step cut there; steady state by the reference's own period test,
accelerated by extrapolation of the boundary states and by Newton shooting
on the period map, with subharmonic and non-periodic responses reported as
such.

The compiled pieces call one another through first-class function pointers
(the integrator, the per-run search, the per-run unpacking): each is
compiled, and cached, once, instead of being linked and re-optimised into
every caller.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields

import numba
import numpy as np
from numba import prange, types

from airsusp.control import commanded_diameter
from airsusp.engine import batch_steady as S
from airsusp.engine.batch_integrator import ADVANCE_TYPE, advance, make_problem
from airsusp.engine.batch_radau import advance_radau
from airsusp.engine.cases import Case, SteadyOptions, SteadyState
from airsusp.engine.chains import warm_start_chains
from airsusp.engine.reference import input_scales, scales_from_terms, state_scale_terms
from airsusp.engine.specialise import for_model
from airsusp.errors import ParameterError, PhysicalRangeError
from airsusp.models.registry import MAX_PACKED, MAX_STATES, MAX_TRACKS, MODELS

__all__ = ["BatchOptions", "BatchRun", "run_batch", "solve_batch", "valve_has_memory"]

_MAX_STATES = MAX_STATES  # the largest model plus a lagging valve's diameter
#: ``BatchRun.method`` of a run handed to the reference engine.
METHOD_REFERENCE = 5


@dataclass(frozen=True)
class BatchOptions(SteadyOptions):
    """Options of the batch engine: the steady-state options plus its own.

    The fields of :class:`~airsusp.engine.cases.SteadyOptions` keep their
    meaning (``rtol`` and ``method`` are the reference engine's and are not
    used here). A steady state is declared when the estimated distance from
    the periodic orbit is below ``max(tolerance, noise_factor * integrator_tolerance)``.

    Attributes
    ----------
    integrator_tolerance : float
        Local error allowed per step, relative to each state's characteristic
        amplitude (input amplitude, input velocity amplitude, adiabatic
        pressure swing for that stroke) [-]. The default keeps H within 1e-4
        relative of its converged value (docs/performance.md).
    shooting : bool
        Use Newton shooting on the period map where it is cheaper than
        settling.
    early_exit : bool
        Report a response as not periodic before ``max_time`` when the
        forced orbit is unstable and no lag contracts fast enough to settle
        within ``max_time``.
    settle_guess : float
        Typical settling time of a stable response [s], used to choose
        between settling and shooting before any contraction is measured.
    fd_step : float
        Finite-difference step of the period-map Jacobian, relative to each
        state's oscillation scale [-].
    max_steps : int
        Step budget of each integration call [-].
    noise_factor : float
        Ratio of the period map's integration noise to the integrator
        tolerance [-]; steady state is declared at
        ``max(tolerance, noise_factor * integrator_tolerance)``.
    stiff_trial : int
        When Dormand-Prince, tried on the first eighth of the first input
        period, needs more right-hand-side evaluations than this per period
        and per cycle of the highest line (the orifice makes the run stiff;
        a sine has one cycle per period), the first period is integrated
        with Radau IIA instead, and the cheaper of the two per unit time
        integrates the rest of the run [-].
    warm_start : bool
        Run the stepped-sine lines of a batch as chains
        (:func:`~airsusp.engine.chains.warm_start_chains`): each case first
        tries Newton shooting from its lower neighbour's orbit and Jacobian,
        and falls back to the cold start (from the static equilibrium) when
        that finds no stable period-1 orbit. False: every case starts cold.
        The engine's default for plain :class:`SteadyOptions` (every study
        and command) is on unless the environment sets
        ``AIRSUSP_WARM_START=0``.
    """

    integrator_tolerance: float = 1e-7
    shooting: bool = True
    early_exit: bool = True
    settle_guess: float = 10.0
    fd_step: float = 1e-3
    max_steps: int = 5_000_000
    noise_factor: float = 100.0
    stiff_trial: int = 3000
    warm_start: bool = True

    def __post_init__(self) -> None:
        super().__post_init__()
        checks = [
            ("integrator_tolerance", 1e-13 <= self.integrator_tolerance <= 1e-3,
             "1e-13 <= integrator_tolerance <= 1e-3"),
            ("settle_guess", self.settle_guess > 0, "> 0 [s]"),
            ("fd_step", 1e-8 <= self.fd_step <= 1e-1, "1e-8 <= fd_step <= 0.1"),
            ("max_steps", self.max_steps >= 100, ">= 100"),
            ("noise_factor", 1.0 <= self.noise_factor <= 1e4, "1 <= noise_factor <= 1e4"),
            ("stiff_trial", self.stiff_trial >= 0, ">= 0"),
        ]
        for name, ok, allowed in checks:
            if not ok:
                raise ParameterError(name, getattr(self, name), allowed)

    @classmethod
    def from_options(cls, options: SteadyOptions | None) -> BatchOptions:
        """The batch options for any steady-state options (engine defaults added).

        ``warm_start`` is off for plain steady-state options when the
        environment sets ``AIRSUSP_WARM_START=0``.
        """
        if isinstance(options, BatchOptions):
            return options
        setting = os.environ.get("AIRSUSP_WARM_START", "1").strip()
        if setting not in ("0", "1"):
            raise ParameterError("AIRSUSP_WARM_START", setting,
                                 "0 (every run starts from rest) or 1 (the default)")
        warm = setting == "1"
        if options is None:
            return cls(warm_start=warm)
        return cls(**{f.name: getattr(options, f.name) for f in fields(SteadyOptions)},
                   warm_start=warm)

    def settings(self) -> np.ndarray:
        """The options as the kernel's float vector."""
        vector = np.zeros(S.SETTINGS)
        vector[S.TOLERANCE] = self.tolerance
        vector[S.MAX_MULTIPLE] = self.max_multiple
        vector[S.MIN_PERIODS] = self.min_periods
        vector[S.SETTLE_WINDOW] = self.settle_window
        vector[S.MAX_TIME] = self.max_time
        vector[S.MAX_PERIODS] = self.max_periods
        vector[S.INTEGRATOR_TOLERANCE] = self.integrator_tolerance
        vector[S.SHOOTING] = 1.0 if self.shooting else 0.0
        vector[S.EARLY_EXIT] = 1.0 if self.early_exit else 0.0
        vector[S.SETTLE_GUESS] = self.settle_guess
        vector[S.FD_STEP] = self.fd_step
        vector[S.MAX_STEPS] = self.max_steps
        vector[S.NOISE_FACTOR] = self.noise_factor
        vector[S.STIFF_TRIAL] = self.stiff_trial
        return vector


@dataclass(frozen=True)
class BatchRun:
    """Steady states of a batch with the engine's diagnostics per run.

    Attributes
    ----------
    states : list of SteadyState
        One per case, in order.
    method : ndarray of int
        How each was found: 0 not periodic at max_time, 1 settled, 2 Newton
        shooting, 3 not periodic (early exit), 4 extrapolated boundary states,
        5 solved by the reference engine (an on/off valve with delay or dwell:
        :func:`valve_has_memory`), 6 Newton shooting warm-started from the
        previous case of its chain (``BatchOptions.warm_start``).
    evaluations : ndarray of int
        Right-hand-side evaluations of each run [-].
    spectral_radius : ndarray
        Largest |Floquet multiplier| of the shooting solution (0 if none) [-].
    """

    states: list[SteadyState]
    method: np.ndarray
    evaluations: np.ndarray
    spectral_radius: np.ndarray


def _error_scale(case: Case) -> np.ndarray:
    """Characteristic amplitude of each state for the error control [SI]."""
    stroke, speed = input_scales(case.excitation)
    return _error_scale_from(_error_scale_terms(case), stroke, speed)


def _error_scale_terms(case: Case) -> tuple:
    """What :func:`_error_scale` takes from a case besides its input (per channel
    ``(P_e, n P_e |dV/dh|, V_e)``, the state units, the lagging valves' scale)."""
    channels = []
    for p in case.channel_parameters:
        volume, slope, _ = p.geometry.evaluate(p.design_height)
        channels.append((p.pressure, p.polytropic_index * p.pressure * abs(slope), volume))
    return (tuple(channels), case.model.state_units,
            (case.valve_diameter_scale,) * case.lag_states)


def _error_scale_from(terms: tuple, stroke: float, speed: float) -> np.ndarray:
    """:func:`_error_scale` from :func:`_error_scale_terms`, the input's stroke [m]
    and speed [m/s]."""
    channels, units, extra = terms
    swing = 0.0
    for pressure, factor, volume in channels:
        own = min(pressure, factor * stroke / volume)
        swing = max(swing, max(own, 1e-6 * pressure))
    by_unit = {"Pa": swing, "m/s": speed}  # a pressure, a velocity; else a displacement
    scales = [by_unit.get(unit, stroke) for unit in units]
    scales.extend(extra)
    return np.array(scales)


def _state_count(case: Case) -> int:
    """The model's states, plus the diameters of lagging valves."""
    return len(case.model.state_names) + case.lag_states


def _initial_state(case: Case) -> np.ndarray:
    """Static equilibrium (Eq. (21)); lagging valves at their mode-0 openings.

    (The reference engine starts them at the first command; the steady state
    does not depend on it.)
    """
    state = case.model.initial_state(case.params)
    if case.lag_states == 0:
        return state
    openings = [commanded_diameter(case.controller.code, 0, 1.0, 1.0, p.valve_diameter,
                                   p.valve_d_min, p.valve_d_max)
                for p in case.channel_parameters]
    return np.append(state, openings)


def invariant_kind(case: Case) -> int:
    """Which quantities the period map of this case conserves.

    The pressures without air springs; every chamber's air mass when every
    valve is closed; else each circuit's total air mass
    (:mod:`airsusp.models.invariants`; the model's hook gives the values).
    """
    channels = case.channel_parameters
    if all(p.air_spring == "none" for p in channels):
        return S.INVARIANT_PRESSURES
    if case.controller.switching:
        closed = all(p.valve_d_max == 0.0 for p in channels)
    else:
        closed = all(p.valve_diameter == 0.0 for p in channels)
    return S.INVARIANT_CHAMBER_MASSES if closed else S.INVARIANT_TOTAL_MASS


@dataclass
class _Packed:
    """All cases of a batch as flat arrays (the kernel's arguments)."""

    models: np.ndarray
    laws: np.ndarray
    switching: np.ndarray
    n_states: np.ndarray
    velocity_index: np.ndarray
    pressure_index: np.ndarray
    params: np.ndarray
    geometry_offsets: np.ndarray
    heights: np.ndarray
    volumes: np.ndarray
    areas: np.ndarray
    extrapolate: np.ndarray
    kinds: np.ndarray
    excitation_counts: np.ndarray
    excitation: np.ndarray
    periods: np.ndarray
    line_counts: np.ndarray
    lines: np.ndarray
    samples_per_period: np.ndarray
    initial: np.ndarray
    error_scales: np.ndarray
    reference_scales: np.ndarray
    invariant_kinds: np.ndarray
    tracks: np.ndarray
    outputs: np.ndarray
    rates: np.ndarray


@dataclass
class _Group:
    """What the cases of one parameter set share (a sweep's cases differ in their
    input only): packed once per set by :func:`_pack`."""

    geometry: tuple
    n: int
    initial: np.ndarray
    invariant_kind: int
    tracks: np.ndarray
    error_terms: tuple
    scale_terms: tuple


def _group_of(case: Case) -> _Group:
    return _Group(geometry=case.model.pack(case.params), n=_state_count(case),
                  initial=_initial_state(case), invariant_kind=invariant_kind(case),
                  tracks=case.track_table(), error_terms=_error_scale_terms(case),
                  scale_terms=state_scale_terms(case))


def _pack(cases: Sequence[Case], options: SteadyOptions) -> _Packed:
    """The batch's arrays; what only the parameter set decides is computed once per
    set (the cases, alive during the call, are grouped by the identity of their
    model, parameters and law objects and by their tracks and output)."""
    count = len(cases)
    excitation_arrays = []
    groups: dict = {}
    group_of = []
    for i, case in enumerate(cases):
        excitation = case.excitation
        if getattr(excitation, "period", None) is None or int(excitation.kind) != 0:
            raise ParameterError(f"cases[{i}].excitation", type(excitation).__name__,
                                 "a periodic harmonic input (Sine or Multisine)")
        if MODELS.get(case.model.name) != case.model:
            raise ParameterError(f"cases[{i}].model", case.model.name,
                                 f"a model the batch engine knows ({', '.join(MODELS)})")
        excitation_arrays.append([np.ascontiguousarray(a, dtype=np.float64)
                                  for a in excitation.arrays()])
        key = (id(case.model), id(case.params), id(case.controller), case.tracks, case.output)
        group = groups.get(key)
        if group is None:
            group = groups[key] = _group_of(case)
        group_of.append(group)
    geometries = [g.geometry for g in group_of]
    lines_of = [np.asarray(c.excitation.lines, dtype=float) for c in cases]
    max_harmonics = max(a[0].size for a in excitation_arrays)
    max_lines = max(lines.size for lines in lines_of)
    offsets = np.zeros(count + 1, dtype=np.int64)
    offsets[1:] = np.cumsum([g[1].size for g in geometries])
    packed = _Packed(
        models=np.array([c.model.code for c in cases], dtype=np.int64),
        laws=np.array([c.controller.code for c in cases], dtype=np.int64),
        switching=np.array([c.controller.switching for c in cases], dtype=np.bool_),
        n_states=np.array([g.n for g in group_of], dtype=np.int64),
        velocity_index=np.array([c.model.body_velocity_index for c in cases],
                                dtype=np.int64),
        pressure_index=np.array([c.model.pressure_index for c in cases], dtype=np.int64),
        params=np.zeros((count, MAX_PACKED)),
        geometry_offsets=offsets,
        heights=np.concatenate([g[1] for g in geometries]),
        volumes=np.concatenate([g[2] for g in geometries]),
        areas=np.concatenate([g[3] for g in geometries]),
        extrapolate=np.array([g[4] for g in geometries], dtype=np.bool_),
        kinds=np.array([int(c.excitation.kind) for c in cases], dtype=np.int64),
        excitation_counts=np.array([a[0].size for a in excitation_arrays], dtype=np.int64),
        excitation=np.zeros((count, 3, max_harmonics)),
        periods=np.array([float(c.excitation.period) for c in cases]),
        line_counts=np.array([lines.size for lines in lines_of], dtype=np.int64),
        lines=np.zeros((count, max_lines)),
        samples_per_period=np.array([options.samples_for(c.excitation) for c in cases],
                                    dtype=np.int64),
        initial=np.zeros((count, _MAX_STATES)),
        error_scales=np.ones((count, _MAX_STATES)),
        reference_scales=np.ones((count, _MAX_STATES)),
        invariant_kinds=np.array([g.invariant_kind for g in group_of], dtype=np.int64),
        tracks=np.zeros((count, 2 * MAX_TRACKS)),
        outputs=np.array([c.output_number for c in cases], dtype=np.int64),
        rates=np.array([c.model.responses[c.output_number].rate for c in cases],
                       dtype=np.bool_),
    )
    for i, case in enumerate(cases):
        group = group_of[i]
        n = group.n
        vector = group.geometry[0]
        packed.params[i, :vector.size] = vector
        packed.tracks[i, :group.tracks.size] = group.tracks
        for r in range(3):
            packed.excitation[i, r, :excitation_arrays[i][r].size] = excitation_arrays[i][r]
        packed.lines[i, :lines_of[i].size] = lines_of[i]
        packed.initial[i, :n] = group.initial
        stroke, speed = input_scales(case.excitation)
        packed.error_scales[i, :n] = _error_scale_from(group.error_terms, stroke, speed)
        packed.reference_scales[i, :n] = scales_from_terms(group.scale_terms, stroke, speed)
    return packed


def _solve_one(i, previous, explicit, stiff, steady_state_function, models, laws, switching,
               n_states, velocity_index, pressure_index, params, geometry_offsets, heights,
               volumes, areas, extrapolate, kinds, excitation_counts, excitation, periods,
               line_counts, lines, samples_per_period, initial, error_scales, reference_scales,
               invariant_kinds, tracks, outputs, rates, settings, response, forcing, final_state,
               result_floats, result_ints, violation, seeds):
    """Unpack run ``i`` from the batch arrays and find its steady state (compiled).

    ``previous``: the run before it in its chain, whose seed row it starts
    from (-1: none, a cold start).
    """
    n = n_states[i]
    g0 = geometry_offsets[i]
    g1 = geometry_offsets[i + 1]
    count = excitation_counts[i]
    problem = make_problem(models[i], laws[i], params[i], heights[g0:g1], volumes[g0:g1],
                           areas[g0:g1], extrapolate[i], kinds[i],
                           np.ascontiguousarray(excitation[i, 0, :count]),
                           np.ascontiguousarray(excitation[i, 1, :count]),
                           np.ascontiguousarray(excitation[i, 2, :count]),
                           velocity_index[i], pressure_index[i], tracks[i], outputs[i],
                           rates[i])
    lines_i = line_counts[i]
    seed_in = seeds[previous].copy() if previous >= 0 else np.zeros(seeds.shape[1])
    steady_state_function(problem, switching[i], explicit, stiff, initial[i, :n].copy(),
                          periods[i], lines[i, :lines_i], samples_per_period[i],
                          error_scales[i, :n], reference_scales[i, :n], invariant_kinds[i],
                          settings, response[i, :lines_i], forcing[i, :lines_i],
                          final_state[i, :n], result_floats[i], result_ints[i],
                          violation[i, :n + 1], seed_in, seeds[i])


def _kernel(starts, indices, solve, explicit, stiff, steady_state_function, models, laws,
            switching, n_states, velocity_index, pressure_index, params, geometry_offsets, heights,
            volumes, areas, extrapolate, kinds, excitation_counts, excitation, periods,
            line_counts, lines, samples_per_period, initial, error_scales, reference_scales,
            invariant_kinds, tracks, outputs, rates, settings, response, forcing, final_state,
            result_floats, result_ints, violation, seeds):
    """Every chain ``indices[starts[q]:starts[q + 1]]`` on its own thread (numba prange),
    its runs in order."""
    for q in prange(starts.shape[0] - 1):
        for r in range(starts[q], starts[q + 1]):
            previous = indices[r - 1] if r > starts[q] else -1
            solve(indices[r], previous, explicit, stiff, steady_state_function, models, laws,
                  switching, n_states, velocity_index, pressure_index, params, geometry_offsets,
                  heights, volumes, areas, extrapolate, kinds, excitation_counts, excitation,
                  periods, line_counts, lines, samples_per_period, initial, error_scales,
                  reference_scales, invariant_kinds, tracks, outputs, rates, settings, response,
                  forcing, final_state, result_floats, result_ints, violation, seeds)


def _array_types() -> tuple:
    """numba types of the batch arrays, in the argument order of ``_solve_one``."""
    i1 = types.int64[::1]
    f1 = types.float64[::1]
    b1 = types.boolean[::1]
    f2 = types.float64[:, ::1]
    return (i1, i1, b1, i1, i1, i1, f2, i1, f1, f1, f1, b1, i1, i1, types.float64[:, :, ::1],
            f1, i1, f2, i1, f2, f2, f2, i1, f2, i1, b1, f1, types.complex128[:, ::1],
            types.complex128[:, ::1], f2, f2, types.int64[:, ::1], f2, f2)


_COMPILED: dict[str, tuple] = {}


def _compiled(model) -> tuple:
    """The model's per-run solver and parallel kernel, compiled (or loaded) on first use.

    Both are the model's own copies (:func:`airsusp.engine.specialise.for_model`).
    The kernel calls the solver through a first-class function pointer, so
    the parallel kernel does not link (and re-optimise and re-generate
    machine code for) the whole solver: both compile, and cache, separately.
    """
    if model.name not in _COMPILED:
        # An empty kernel cache: compile the independent parts in parallel
        # processes first (about half the wall time on two cores).
        from airsusp.engine.warmup import warm_up

        warm_up(model.name)
        arrays = _array_types()
        solve_signature = types.void(types.int64, types.int64, ADVANCE_TYPE, ADVANCE_TYPE,
                                     S.STEADY_STATE_TYPE, *arrays)
        solve = for_model(_solve_one, model, {"cache": True}, solve_signature)
        kernel_signature = types.void(types.int64[::1], types.int64[::1],
                                      types.FunctionType(solve_signature),
                                      ADVANCE_TYPE, ADVANCE_TYPE, S.STEADY_STATE_TYPE,
                                      *arrays)
        kernel = for_model(_kernel, model, {"parallel": True, "cache": True, "nogil": True},
                           kernel_signature)
        _COMPILED[model.name] = (solve, kernel)
    return _COMPILED[model.name]


def model_functions(model) -> tuple:
    """The model's copies of the steady-state search and the two integrators."""
    return (for_model(advance, model), for_model(advance_radau, model),
            for_model(S.steady_state_case, model))


def _run_with_progress(run_kernel: Callable[[], None], result_ints: np.ndarray,
                       progress: Callable[[int], None]) -> None:
    """Run the kernel (it releases the GIL) in a thread; report runs as they finish.

    A run has finished when it has recorded its evaluations or a status.
    One kernel call for the whole batch: blocks of runs, one call each, left
    a thread idle at the end of every block (measured: ``reproduce``'s 2582
    runs in 6.0 s in 20 blocks, 3.8-4.2 s in one call).
    """
    failure: list[BaseException] = []

    def work() -> None:
        try:
            run_kernel()
        except BaseException as exc:  # re-raised in the calling thread
            failure.append(exc)

    worker = threading.Thread(target=work, name="airsusp-batch", daemon=True)
    worker.start()
    reported = 0
    while worker.is_alive():
        worker.join(0.1)
        finished = int(np.count_nonzero((result_ints[:, S.EVALUATIONS] != 0)
                                        | (result_ints[:, S.STATUS] != 0)))
        if finished > reported:
            progress(finished - reported)
            reported = finished
    if failure:
        raise failure[0]
    if reported < result_ints.shape[0]:
        progress(result_ints.shape[0] - reported)


def _schedule(cases: list[Case], chains: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The kernel's chain table: (starts, indices), the costliest chains first.

    The threads take chains one at a time in this order (dynamic schedule),
    so long chains start first and short ones fill the end. The cost
    estimate is the chain's length, three times over for a switching law
    (their runs integrate more periods: non-periodic responses, subharmonics).
    The order does not change any result (a chain's runs depend on that
    chain only).
    """
    def cost(chain: np.ndarray) -> int:
        return -chain.size * (3 if cases[int(chain[0])].controller.switching else 1)

    ranked = sorted(chains, key=cost)
    starts = np.zeros(len(ranked) + 1, dtype=np.int64)
    starts[1:] = np.cumsum([chain.size for chain in ranked])
    indices = (np.concatenate(ranked).astype(np.int64) if ranked
               else np.zeros(0, dtype=np.int64))
    return starts, indices


def solve_batch(cases: Sequence[Case], options: SteadyOptions | None = None,
                progress: Callable[[int], None] | None = None) -> BatchRun:
    """Steady states of many cases with the engine's per-run diagnostics.

    Parameters
    ----------
    cases : sequence of Case
        Runs (periodic harmonic excitations: Sine or Multisine).
    options : SteadyOptions or BatchOptions, optional
        Steady-state options; engine options take their defaults unless a
        :class:`BatchOptions` is given.
    progress : callable, optional
        Called with the number of runs finished since its last call, about
        every 0.1 s while the batch runs (the kernel then runs in a thread).

    Returns
    -------
    BatchRun
    """
    cases = list(cases)
    batch_options = BatchOptions.from_options(options)
    if not cases:
        return BatchRun([], np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0))
    with_memory = [i for i, case in enumerate(cases) if valve_has_memory(case)]
    if with_memory:
        return _with_reference_runs(cases, with_memory, batch_options, progress)
    models = list(dict.fromkeys(case.model.name for case in cases))
    if len(models) > 1:
        # A kernel is one model's own: one sub-batch per model.
        return _merged(cases, [[i for i, case in enumerate(cases) if case.model.name == name]
                               for name in models], batch_options, progress)
    model = cases[0].model
    packed = _pack(cases, batch_options)
    count = len(cases)
    max_lines = packed.lines.shape[1]
    response = np.zeros((count, max_lines), dtype=np.complex128)
    forcing = np.zeros((count, max_lines), dtype=np.complex128)
    final_state = np.zeros((count, _MAX_STATES))
    result_floats = np.zeros((count, S.RESULT_FLOATS))
    result_ints = np.zeros((count, S.RESULT_INTS), dtype=np.int64)
    violation = np.zeros((count, _MAX_STATES + 1))
    seeds = np.zeros((count, S.SEED_SIZE))
    settings = batch_options.settings()
    starts, order = _schedule(cases, warm_start_chains(cases, batch_options.warm_start))
    solve, kernel = _compiled(model)
    explicit, stiff, steady_state_function = model_functions(model)
    arrays = (*(getattr(packed, f.name) for f in fields(_Packed)), settings, response,
              forcing, final_state, result_floats, result_ints, violation, seeds)
    threads = numba.get_num_threads()

    def run_kernel() -> None:
        # numba's thread count and chunk size are per calling thread.
        numba.set_num_threads(threads)
        with numba.parallel_chunksize(1):
            kernel(starts, order, solve, explicit, stiff, steady_state_function, *arrays)

    if progress is None:
        run_kernel()
    else:
        _run_with_progress(run_kernel, result_ints, progress)
    states = []
    for i, case in enumerate(cases):
        n = _state_count(case)
        status = int(result_ints[i, S.STATUS])
        if status != 0:
            names = case.state_names()
            raise PhysicalRangeError.from_status(
                status, float(violation[i, 0]),
                dict(zip(names, violation[i, 1:n + 1].tolist(), strict=True)))
        lines_i = int(packed.line_counts[i])
        multiple = int(result_ints[i, S.PERIOD_MULTIPLE])
        states.append(SteadyState(
            frequency=packed.lines[i, :lines_i].copy(),
            response=response[i, :lines_i].copy(),
            input=forcing[i, :lines_i].copy(),
            period_multiple=multiple if multiple > 0 else None,
            simulated_time=float(result_floats[i, S.SIMULATED_TIME]),
            final_state=final_state[i, :n].copy(),
            switches_per_period=float(result_floats[i, S.SWITCHES_PER_PERIOD])))
    return BatchRun(states, result_ints[:, S.METHOD].copy(),
                    result_ints[:, S.EVALUATIONS].copy(),
                    result_floats[:, S.SPECTRAL_RADIUS].copy())


def valve_has_memory(case: Case) -> bool:
    """Whether the case's on/off valve has a delay or a minimum dwell.

    Such a valve carries state across a period boundary that the period map
    of this engine does not hold (commands in flight, a dwell timer), so
    these runs go to the reference engine. (A lagging diameter is a state
    of its own, integrated here.)
    """
    return any(value > 0.0 for value in case.valve_timing)


def _with_reference_runs(cases: list[Case], with_memory: list[int], options: BatchOptions,
                         progress: Callable[[int], None] | None) -> BatchRun:
    """Solve the runs with valve dynamics on the reference engine, the rest here."""

    memory = set(with_memory)
    rest = [i for i in range(len(cases)) if i not in memory]
    return _merged(cases, [rest, with_memory], options, progress,
                   [solve_batch, _reference_runs])


def _reference_runs(cases: list[Case], options: BatchOptions,
                    progress: Callable[[int], None] | None) -> BatchRun:
    """Steady states of runs on the reference engine, as a :class:`BatchRun`."""
    from airsusp.engine.reference import steady_state_reference

    states = []
    for case in cases:
        states.append(steady_state_reference(case, options))
        if progress is not None:
            progress(1)
    count = len(cases)
    return BatchRun(states, np.full(count, METHOD_REFERENCE, dtype=np.int64),
                    np.zeros(count, dtype=np.int64), np.zeros(count))


def _merged(cases: list[Case], subsets: list[list[int]], options: BatchOptions,
            progress: Callable[[int], None] | None, solvers: list | None = None) -> BatchRun:
    """Solve each subset of the cases (with its solver, default :func:`solve_batch`)
    and put the runs back in the cases' order."""
    count = len(cases)
    states: list = [None] * count
    method = np.full(count, METHOD_REFERENCE, dtype=np.int64)
    evaluations = np.zeros(count, dtype=np.int64)
    radius = np.zeros(count)
    for k, subset in enumerate(subsets):
        solver = solve_batch if solvers is None else solvers[k]
        run = solver([cases[i] for i in subset], options, progress)
        for j, i in enumerate(subset):
            states[i] = run.states[j]
            method[i] = run.method[j]
            evaluations[i] = run.evaluations[j]
            radius[i] = run.spectral_radius[j]
    return BatchRun(states, method, evaluations, radius)


def run_batch(cases: Sequence[Case], options: SteadyOptions | None = None,
              progress: Callable[[int], None] | None = None) -> list[SteadyState]:
    """Steady states of many cases on the compiled batch engine.

    Same signature and results as the reference engine's runner
    (:data:`airsusp.engine.dispatch.ENGINES` ``["reference"]``).

    Parameters
    ----------
    cases : sequence of Case
        Runs (periodic harmonic excitations: Sine or Multisine).
    options : SteadyOptions or BatchOptions, optional
        Steady-state options.
    progress : callable, optional
        Called with the number of runs finished since its last call, about
        every 0.1 s while the batch runs (the kernel then runs in a thread).

    Returns
    -------
    list of SteadyState
        One per case, in order.

    Raises
    ------
    PhysicalRangeError
        For the first case (in order) whose run left the physical range.
    """
    return solve_batch(cases, options, progress).states
