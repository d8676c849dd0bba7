"""Packing a batch: what a parameter set decides is computed once per set, bit for bit
what packing each case alone gives."""

from __future__ import annotations

from dataclasses import fields

import numpy as np

from airsusp.engine import Case
from airsusp.engine.batch import BatchOptions, _pack
from airsusp.engine.chains import chain_key, warm_start_chains
from airsusp.excitation import Multisine, Sine
from airsusp.params import load_preset


def _cases(paper):
    stiff = paper.replace(spring_stiffness=60e3)
    lagging = paper.replace(valve_time_constant=0.01)
    car = load_preset("halfcar-passenger-car")
    cases = []
    for f in (0.7, 2.0, 11.0):
        cases += [Case(paper, Sine(f)), Case(paper, Sine(f, 0.005), "direct"),
                  Case(stiff, Sine(f), "inverted"), Case(lagging, Sine(f), "direct"),
                  Case(paper, Sine(f), "groundhook", "quarter2"),
                  Case(car, Sine(f), "fixed", "halfcar", tracks=((0.1, 1.0),), output="pitch"),
                  Case(car, Sine(f), "direct", "halfcar")]
    # a parameter set equal to another but its own object; a multisine
    cases += [Case(paper.replace(), Sine(3.0)), Case(paper, Multisine(count=4))]
    return cases


def test_grouped_packing_equals_packing_each_case_alone(paper):
    cases = _cases(paper)
    options = BatchOptions()
    whole = _pack(cases, options)
    for i, case in enumerate(cases):
        alone = _pack([case], options)
        for field in fields(alone):
            name = field.name
            got, want = getattr(whole, name), getattr(alone, name)
            if name == "geometry_offsets":
                got = got[i:i + 2] - got[i]
            elif name in ("heights", "volumes", "areas"):
                got = got[whole.geometry_offsets[i]:whole.geometry_offsets[i + 1]]
            else:
                got = got[i]
                want = want[0]
            if np.ndim(want) >= 1 and np.ndim(got) >= 1:
                # padded to the batch's widest row
                got = got[tuple(slice(0, s) for s in np.shape(want))]
            assert np.asarray(got).tobytes() == np.asarray(want).tobytes(), (i, name)


def test_chains_group_by_value_not_by_object(paper):
    # equal parameter sets in distinct objects share a chain; the memoised
    # keys are the public chain_key's
    cases = [Case(paper, Sine(2.0)), Case(paper.replace(), Sine(1.0)),
             Case(paper.replace(damping=2e3), Sine(1.5)), Case(paper, Sine(3.0), "direct")]
    chains = warm_start_chains(cases)
    assert [c.tolist() for c in chains] == [[1, 0], [2], [3]]
    assert chain_key(cases[0]) == chain_key(cases[1]) != chain_key(cases[2])
