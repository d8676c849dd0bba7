"""Warm-start chains of a batch: the stepped-sine lines the batch engine runs in order.

A stepped-sine sweep is many cases that differ only in the frequency of
their sine input. The batch engine (:mod:`airsusp.engine.batch`) starts each
case of such a line from the converged orbit of its lower neighbour in
frequency (the state at the period boundary and the period map's
Jacobian, docs/performance.md "Warm start"), so the cases of one line are
computed in order, one after the other, by one thread: a *chain*.

The chains are a function of the case list alone (never of thread counts or
of chunk boundaries), so any engine that cuts a batch into parts (the dask
engine, :mod:`airsusp.engine.distributed`) gives the same numbers bit for bit
as long as every part holds whole chains: :func:`warm_start_chains` on a part
made of whole chains returns those chains again.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from airsusp.engine.cases import Case
from airsusp.excitation import Sine

__all__ = ["chain_key", "warm_start_chains"]


def chain_key(case: Case) -> tuple | None:
    """What a case shares with the others of its chain; None if it chains with none.

    Cases of one chain have the same model, parameters, valve law, input
    tracks and response, and a sine input of the same amplitude and phase:
    they differ by the frequency only. Any other excitation (a multisine)
    runs on its own.

    Parameters
    ----------
    case : Case
        A run.

    Returns
    -------
    tuple or None
        A hashable key (the repr of those fields: parameter sets hold
        arrays), or None.
    """
    return _chain_key(case, {})


def _chain_key(case: Case, reprs: dict) -> tuple | None:
    """:func:`chain_key`, the reprs of parameter sets and laws memoised in ``reprs`` by
    object identity (for a case list alive while it is used)."""
    excitation = case.excitation
    if type(excitation) is not Sine:
        return None
    names = []
    for part in (case.controller, case.params):
        text = reprs.get(id(part))
        if text is None:
            text = reprs[id(part)] = repr(part)
        names.append(text)
    return (case.model.name, names[0], names[1], case.tracks, case.output,
            float(excitation.amplitude), float(excitation.phase))


def warm_start_chains(cases: Sequence[Case], warm_start: bool = True) -> list[np.ndarray]:
    """The chains of a batch: indices into ``cases``, each chain in the order it is run.

    Contract (for anything that splits a batch into parts): the chains
    partition ``range(len(cases))``; each chain's cases are run one after
    the other, by increasing frequency (ties in case order), each started
    from its predecessor's orbit; a part that holds whole chains, in any
    order and with any other whole chains, gives every case the same result
    to the last bit as the whole batch (and as any thread count). Chains
    are listed by their first case's index.

    Parameters
    ----------
    cases : sequence of Case
        The batch.
    warm_start : bool
        False: every case is a chain of its own (cold starts only).

    Returns
    -------
    list of ndarray of int64
        One array of case indices per chain.
    """
    cases = list(cases)
    if not warm_start:
        return [np.array([i], dtype=np.int64) for i in range(len(cases))]
    groups: dict = {}
    reprs: dict = {}
    chains: list[list[int]] = []
    for i, case in enumerate(cases):
        key = _chain_key(case, reprs)
        if key is None:
            chains.append([i])
            continue
        if key not in groups:
            groups[key] = len(chains)
            chains.append([])
        chains[groups[key]].append(i)
    result = []
    for chain in chains:
        ordered = np.asarray(chain, dtype=np.int64)
        if ordered.size > 1:  # sines only
            frequencies = np.array([float(cases[i].excitation.frequency) for i in chain])
            ordered = ordered[np.argsort(frequencies, kind="stable")]
        result.append(ordered)
    return result
