"""The grid runner: one engine call for all studies, results split back and labelled
(airsusp.studies.runner, airsusp.studies.output). Orchestration behaviour, checked
with a recording engine whose answer encodes the case it was given; one small real
run checks that sweep() agrees with frequency_response() on the same cases."""

import numpy as np
import pytest
import xarray as xr

import airsusp
from airsusp.engine import dispatch
from airsusp.engine.cases import SteadyState
from airsusp.studies import (
    Study,
    SweepAxis,
    combine_results,
    count_runs,
    load_study,
    run_studies,
    study_csv,
    study_variable,
)


def encoded_h(case, f):
    """H the recording engine returns: encodes stiffness, law and frequency."""
    law = {"fixed": 0.0, "direct": 0.1, "inverted": 0.2}[case.controller.name]
    return case.params.spring_stiffness * 1e-5 + law + f


@pytest.fixture
def recording_engine(monkeypatch):
    calls = []

    def run(cases, options, progress=None):
        calls.append(len(cases))
        states = []
        for case in cases:
            lines = np.asarray(case.excitation.lines, dtype=float)
            h = np.array([encoded_h(case, f) for f in lines])
            periodic = case.controller.name != "direct" or lines[0] < 10
            states.append(SteadyState(lines, h * 0.012 + 0j, np.full(lines.size, 0.012 + 0j),
                                      1 if periodic else None, 1.0, np.zeros(4)))
            if progress is not None:
                progress(1)
        return states

    monkeypatch.setitem(dispatch.ENGINES, "recording", run)
    return calls


def small_studies():
    k = Study("k", axes=(SweepAxis("spring_stiffness", (45e3, 90e3), "kN/m"),),
              frequency=(0.5, 1.0, 2.0))
    laws = Study("laws", controller=("fixed", "direct", "inverted"), frequency=(1.0, 20.0),
                 multisine=False, fixed_valve_at_d_max=True)
    return [k, laws]


def test_all_studies_go_to_the_engine_in_one_call(recording_engine):
    studies = small_studies()
    finished = []
    results = run_studies(studies, engine="recording", progress=finished.append)
    assert recording_engine == [count_runs(studies)] == [2 * 3 + 2 + 3 * 2]
    assert sum(finished) == count_runs(studies)
    assert set(results) == {"k", "laws"}


def test_results_are_labelled_with_the_case_that_produced_them(recording_engine):
    results = run_studies(small_studies(), engine="recording")
    k = results["k"]
    assert k["H"].dims == ("spring_stiffness", "frequency")
    for stiffness in (45e3, 90e3):
        for f in (0.5, 1.0, 2.0):
            assert float(k["H"].sel(spring_stiffness=stiffness, frequency=f)) == \
                pytest.approx(stiffness * 1e-5 + f)
        lines = k["multisine_frequency"].values
        np.testing.assert_allclose(k["H_multisine"].sel(spring_stiffness=stiffness),
                                   stiffness * 1e-5 + lines)
    laws = results["laws"]
    assert list(laws["controller"].values) == ["fixed", "direct", "inverted"]
    assert float(laws["H"].sel(controller="inverted", frequency=20.0)) == \
        pytest.approx(0.9 + 0.2 + 20.0)
    # the direct law "did not settle" above 10 Hz in the recording engine
    assert laws["period_multiple"].sel(controller="direct").values.tolist() == [1, 0]
    assert k["spring_stiffness"].attrs["units"] == "N/m"
    assert "parameters" in k.attrs and "study_toml" in k.attrs


def test_combined_dataset_and_netcdf_round_trip(recording_engine, tmp_path):
    results = run_studies(small_studies(), engine="recording")
    combined = combine_results(results, {"engine": "recording"})
    assert combined[study_variable("k", "H")].dims == ("spring_stiffness", "frequency")
    # the two studies use different frequency grids: the second one's is renamed
    assert combined["laws"].dims == ("controller", "laws_frequency")
    assert combined["k"].attrs["controller"] == "fixed"
    path = tmp_path / "r.nc"
    combined.to_netcdf(path, engine="h5netcdf")
    with xr.open_dataset(path, engine="h5netcdf") as back:
        xr.testing.assert_allclose(back["k"], combined["k"])
        assert list(back["laws_resonance_status"].values) == \
            list(combined["laws_resonance_status"].values)


def test_csv_has_a_row_per_point(recording_engine):
    results = run_studies(small_studies(), engine="recording")
    rows = study_csv(results["k"]).strip().splitlines()
    assert rows[0] == ("spring_stiffness [N/m],controller,method,frequency [Hz],H [-],"
                       "period_multiple")
    assert len(rows) == 1 + 2 * (3 + 10)
    assert rows[1].split(",")[:4] == ["45000.0", "fixed", "stepped", "0.5"]


def test_sweep_agrees_with_frequency_response(paper):
    """Same cases through sweep() and frequency_response() on the reference engine."""
    study = Study("d", axes=(SweepAxis("damping", (2.5e3, 10e3)),), frequency=(1.0, 1.6),
                  multisine=False)
    swept = airsusp.sweep(study, engine="reference")
    for c in (2.5e3, 10e3):
        direct = airsusp.frequency_response(paper.replace(damping=c), [1.0, 1.6],
                                            engine="reference")
        np.testing.assert_allclose(swept["H"].sel(damping=c).values, direct.values,
                                   rtol=1e-12)


def test_sweep_accepts_a_shipped_name_and_points(recording_engine):
    ds = airsusp.sweep("fig7_process", points=4, engine="recording")
    assert ds.sizes["frequency"] == 4
    assert ds.attrs["study"] == "fig7_process"
    assert load_study("fig7_process").name == "fig7_process"


def test_compile_and_simulation_time_are_attributes(recording_engine):
    # Issue 11: results.nc gives the compile time and the simulation time apart.
    starts = []
    datasets = run_studies(small_studies(), engine="recording",
                           progress=lambda n: starts.append(n))
    assert starts[0] == 0  # the runs start after the (here empty) compile
    for dataset in datasets.values():
        assert dataset.attrs["compile_time"] == 0.0  # no kernels to compile
        assert dataset.attrs["simulation_time"] > 0.0
    combined = combine_results(datasets)
    assert combined.attrs["compile_time"] == 0.0
    assert combined.attrs["simulation_time"] == datasets["k"].attrs["simulation_time"]
