"""Studies: grids of runs (parameters x frequencies x valve laws), the paper's included,
and road studies (roads x speeds x seeds x valve laws, in the time domain).

The paper's parametric studies and control comparison (Khettou et al. 2015,
Figures 4-9) are study TOML files shipped here; :func:`sweep` runs any study,
:func:`run_studies` runs several in one engine call.
"""

from typing import TYPE_CHECKING

from airsusp._lazy import lazy_exports

# Imported on first use (airsusp._lazy): the study specifications
# (airsusp.studies.spec) do not need xarray or the engines.
if TYPE_CHECKING:
    from airsusp.studies.output import combine_results, study_csv, study_variable
    from airsusp.studies.road_runner import run_road_study
    from airsusp.studies.road_spec import RoadStudy
    from airsusp.studies.runner import count_runs, run_studies, study_cases, sweep
    from airsusp.studies.spec import (
        DISPLAY_UNITS,
        PAPER_STUDIES,
        Study,
        SweepAxis,
        available_studies,
        load_study,
        paper_studies,
        shipped_study_text,
        study_from_mapping,
    )

__all__ = [
    "DISPLAY_UNITS",
    "PAPER_STUDIES",
    "RoadStudy",
    "Study",
    "SweepAxis",
    "available_studies",
    "combine_results",
    "count_runs",
    "load_study",
    "paper_studies",
    "run_road_study",
    "run_studies",
    "shipped_study_text",
    "study_cases",
    "study_csv",
    "study_from_mapping",
    "study_variable",
    "sweep",
]

__getattr__, __dir__ = lazy_exports(__name__)
