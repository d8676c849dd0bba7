"""Road-study TOML kind (airsusp.studies.road_spec): shipped study, layout, bad input."""

import pytest

from airsusp.errors import ParameterError
from airsusp.studies import RoadStudy, load_study
from airsusp.studies.spec import study_from_mapping

TINY = """
[study]
kind = "road"
name = "tiny"
model = "quarter2"

[[sweep]]
parameter = "valve_d_max"
values = [0.02, 0.03]

[road]
classes = ["B", "C"]
speeds = [10.0, 20.0, 30.0]
seeds = 3
first_seed = 7
duration = 2.0
start = 1.0

[control]
laws = ["direct", "groundhook"]
valves = [0.0, 0.02]
"""


def test_shipped_road_controllers_study():
    study = load_study("road_controllers")
    assert isinstance(study, RoadStudy)
    assert study.roads == ("iso8608:B", "iso8608:C", "iso8608:D")
    assert study.speeds == (10.0, 20.0, 30.0) and study.seeds == 20
    assert study.duration == 60.0 and study.model == "quarter2"
    labels = [label for label, _, _ in study.plan()]
    assert labels[0] == "direct/skyhook" and "add" in labels
    assert labels[-5:] == ["fixed 0 mm", "fixed 5 mm", "fixed 10 mm", "fixed 20 mm",
                           "fixed 40 mm"]
    assert study.dims == ("road", "speed", "law", "seed")
    assert study.shape == (3, 3, 13, 20) and study.runs == 2340
    assert "kind = \"road\"" in study.source


def test_toml_layout(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    study = load_study(path)
    assert study.dims == ("road", "speed", "valve_d_max", "law", "seed")
    assert study.shape == (2, 3, 2, 4, 3)
    assert study.seed_values == (7, 8, 9)
    assert [(label, law, d) for label, law, d in study.plan()] == [
        ("direct", "direct", None), ("groundhook", "groundhook", None),
        ("fixed 0 mm", "fixed", 0.0), ("fixed 20 mm", "fixed", 0.02)]
    assert study.travel_limit == 0.05 and study.sample_rate == 1000.0


def _document(edit):
    import tomllib

    document = tomllib.loads(TINY)
    edit(document)
    return document


@pytest.mark.parametrize("edit, name", [
    (lambda d: d["road"].update(classes=["B", "Q"]), "road.classes"),
    (lambda d: d["road"].update(speeds=[10.0, 0.0]), "road.speeds"),
    (lambda d: d["road"].update(speeds=[-5.0]), "road.speeds"),
    (lambda d: d["road"].update(duration=1.0), "road.duration"),      # = start
    (lambda d: d["road"].update(duration=0.5, start=0.0), "road.duration"),  # fade-in
    (lambda d: d["road"].update(seeds=0), "road.seeds"),
    (lambda d: d["road"].update(seeds=1.5), "road.seeds"),
    (lambda d: d["road"].update(sample_rate=150.0), "road.sample_rate"),  # < 2 x 30 x 2.83
    (lambda d: d["road"].update(travel_limit=0.0), "road.travel_limit"),
    (lambda d: d["road"].update(profiles=["bump:half-sine:0.05"]), "road"),
    (lambda d: d["road"].update(wind=3), "road.wind"),
    (lambda d: d["road"].pop("seeds"), "road.seeds"),
    (lambda d: d["control"].update(valves=[0.0, 20.0]), "control.valves"),  # mm by mistake
    (lambda d: d["control"].update(laws=["direct", "nope"]), "control.laws"),
    (lambda d: d["control"].update(laws=["fixed"]), "control.laws"),  # use valves = [...]
    (lambda d: d["study"].update(kind="other"), "study.kind"),
    (lambda d: d["sweep"][0].update(parameter="mas"), "sweep.parameter"),
])
def test_bad_input_names_the_parameter(edit, name):
    with pytest.raises(ParameterError) as info:
        study_from_mapping(_document(edit))
    assert info.value.name == name or info.value.name.startswith(name)


def test_sample_rate_limit_is_twice_the_highest_road_frequency():
    # 20 m/s x 2.83 cycles/m = 56.6 Hz: 113.2 Hz is enough, 113 is not.
    RoadStudy("ok", speeds=(20.0,), duration=2.0, sample_rate=113.2)
    with pytest.raises(ParameterError, match="113.2") as info:
        RoadStudy("low", speeds=(20.0,), duration=2.0, sample_rate=113.0)
    assert info.value.name == "sample_rate"
