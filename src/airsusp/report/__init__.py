"""The reproduction report: verdicts on the paper's claims computed from the data.

:func:`render_outputs` renders every output file of ``airsusp reproduce`` and
``airsusp sweep`` (figures, CSV, ``results.nc``, ``report.md``,
``report.html``) in memory; :func:`evaluate_claims` judges the paper's
claims on study Datasets. Modules: ``claims`` (the claims and their
evaluators), ``verdicts`` (measures and thresholds), ``grid`` (verdicts on
other grids), ``model_text`` (the model as the report states it), ``units``
(the report's engineering units), ``build`` and ``document`` (the report),
``outputs`` (every file).
"""

from airsusp.report.build import build_report
from airsusp.report.claims import CLAIMS, Assessment, Claim, Evidence, evaluate_claims
from airsusp.report.document import render_html, render_markdown
from airsusp.report.outputs import render_figures, render_outputs

__all__ = [
    "Assessment",
    "CLAIMS",
    "Claim",
    "Evidence",
    "build_report",
    "evaluate_claims",
    "render_figures",
    "render_html",
    "render_markdown",
    "render_outputs",
]
