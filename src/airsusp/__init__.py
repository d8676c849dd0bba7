"""airsusp - pneumatic semi-active vehicle suspension simulation.

Implements the model of Khettou et al. (2015), DOI 10.5937/vojtehg63-7744,
with its misprints corrected (see docs/model.md), and extends it.
"""

from typing import TYPE_CHECKING

# First: numba's kernel cache, keyed on what each kernel compiles (before any
# compiled function is defined).
from airsusp import _numba_cache  # noqa: F401, I001
from airsusp._lazy import lazy_exports
from airsusp._parameter_checks import install_check
from airsusp._version import __version__ as __version__

# The public API, imported on first use (PEP 562): ``import airsusp`` stays
# cheap, ``airsusp.simulate`` imports what it needs. The imports below are the
# list of public names (read by lazy_exports) and what type checkers see.
if TYPE_CHECKING:
    from airsusp.analysis.comfort import ComfortMetrics, comfort_metrics, iso2631_weighting
    from airsusp.analysis.frequency_response import frequency_response
    from airsusp.analysis.linear import (
        air_spring_complex_stiffness,
        linear_transfer_function,
        linearise_air_spring,
        orifice_describing_conductance,
        orifice_small_signal_conductance,
    )
    from airsusp.analysis.optimize import optimal_conductance, optimize_valve_diameter
    from airsusp.analysis.spring_rate import spring_rate, spring_rate_from_parameters
    from airsusp.control import CONTROLLERS, get_controller
    from airsusp.engine.cases import Case, SteadyOptions, SteadyState
    from airsusp.errors import (
        AirsuspError,
        ArgumentTypeError,
        ChatteringError,
        ParameterError,
        PhysicalRangeError,
    )
    from airsusp.excitation import Multisine, Sampled, Sine
    from airsusp.geometry import AffineGeometry, TabulatedGeometry
    from airsusp.models import MODELS, get_model
    from airsusp.params import Parameters, apply_overrides, load_config, load_preset
    from airsusp.result import SimulationResult
    from airsusp.roads import bump_road, iso8608_profile, iso8608_psd, parse_road, step_road
    from airsusp.simulation import simulate
    from airsusp.studies import RoadStudy, Study, SweepAxis, load_study, run_studies, sweep
    from airsusp.system import System
    from airsusp.vehicle_params import HalfCarParameters

__all__ = [
    "AffineGeometry",
    "AirsuspError",
    "ArgumentTypeError",
    "CONTROLLERS",
    "Case",
    "ChatteringError",
    "ComfortMetrics",
    "HalfCarParameters",
    "MODELS",
    "Multisine",
    "ParameterError",
    "Parameters",
    "PhysicalRangeError",
    "RoadStudy",
    "Sampled",
    "SimulationResult",
    "Sine",
    "Study",
    "SweepAxis",
    "System",
    "SteadyOptions",
    "SteadyState",
    "TabulatedGeometry",
    "air_spring_complex_stiffness",
    "apply_overrides",
    "bump_road",
    "comfort_metrics",
    "frequency_response",
    "get_controller",
    "get_model",
    "iso2631_weighting",
    "iso8608_profile",
    "iso8608_psd",
    "linear_transfer_function",
    "linearise_air_spring",
    "load_config",
    "load_preset",
    "load_study",
    "optimal_conductance",
    "optimize_valve_diameter",
    "orifice_describing_conductance",
    "orifice_small_signal_conductance",
    "parse_road",
    "run_studies",
    "simulate",
    "spring_rate",
    "spring_rate_from_parameters",
    "step_road",
    "sweep",
]

__getattr__, __dir__ = lazy_exports(__name__)


@install_check
def _warn_implausible(params, **options) -> None:
    """A new parameter set's plausibility warnings (airsusp._parameter_checks says why here)."""
    from airsusp.plausibility import warn_implausible

    warn_implausible(params, **options)
