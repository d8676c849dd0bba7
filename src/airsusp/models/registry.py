"""Registry of the models by name: each declares what an engine or an analysis needs.

An engine or an analysis never names a model: it reads the declaration
(:class:`ModelSpec`) and, in compiled code, calls the model's functions
through :mod:`airsusp.models.compiled`, which selects them by the declared
``code``. A new model adds its module, one entry here and one branch in
:mod:`airsusp.models.compiled`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from airsusp.errors import ParameterError
from airsusp.models import quarter1, quarter2
from airsusp.params import Parameters

__all__ = ["DEFAULT_MODEL", "DEFAULT_ROAD_MODEL", "INPUT", "MAX_STATES", "MODELS",
           "ModelSpec", "OutputSpec", "get_model"]

#: A state index standing for the prescribed input (base or road) [-].
INPUT = -1


@dataclass(frozen=True)
class OutputSpec:
    """One output quantity of a model: a name, its unit and what it is.

    Attributes
    ----------
    name : str
        Glossary name (docs/glossary.md).
    unit : str
        SI unit.
    description : str
        One line.
    """

    name: str
    unit: str
    description: str


@dataclass(frozen=True)
class ModelSpec:
    """What an engine or an analysis needs of a model: its declaration.

    Attributes
    ----------
    name : str
        Registry name.
    code : int
        Integer the compiled engine selects the model's functions by (its
        position in :data:`MODELS`; :mod:`airsusp.models.compiled`).
    state_names : tuple of str
        Names of the state components, in order.
    rhs : callable
        Compiled right-hand side ``rhs(y, dy, p, heights, volumes, areas,
        extrapolate, valve_diameter, input_displacement, input_velocity) -> status``.
    lower_velocity : callable
        Compiled ``lower_velocity(y, input_velocity)`` [m/s] of the air spring's
        lower end, for the switching laws.
    body_velocity_index : int
        Index of the sprung-mass velocity in the state (the valve laws' z').
    pressure_index : int
        Index of the air-spring pressure (the reservoir pressure follows it).
    description : str
        One line for listings.
    state_units : tuple of str
        SI unit of each state component.
    outputs : tuple of OutputSpec
        Quantities the model's runs report besides the states.
    response_index : int
        Index of the state whose ratio to the input displacement is the
        transfer function H (the body displacement).
    lower_displacement_index, lower_velocity_index : int
        State indices of the air spring's lower end, or :data:`INPUT` for the
        prescribed input (a base-excited model).
    spring_deflection : callable
        Compiled ``spring_deflection(y, input_displacement)`` [m]: h - h_e of
        the air spring, for its air mass (the invariant).
    invariants : tuple of str
        Conserved quantities: the total air mass (spring + reservoir) of each
        air-spring circuit.
    road_tracks : int
        Number of input tracks (road profiles or base motions) the model takes.
    linear_response : callable
        Linearisation hook ``linear_response(params, frequency [Hz],
        air_stiffness [N/m]) -> (Z_body / Z_in, deflection / Z_in)`` (complex).
    body_mode_stiffness : callable
        ``body_mode_stiffness(params, suspension_stiffness [N/m]) -> [N/m]``:
        the stiffness the body mode sees, for its natural frequency.
    tyre_load : callable or None
        ``tyre_load(states, input_displacement, input_velocity, parameters)
        -> (F_tyre [N], supported mass [kg])`` of a run; None without a tyre.
    """

    name: str
    code: int
    state_names: tuple[str, ...]
    rhs: Callable
    lower_velocity: Callable
    body_velocity_index: int
    pressure_index: int
    description: str
    state_units: tuple[str, ...] = ()
    outputs: tuple[OutputSpec, ...] = ()
    response_index: int = 0
    lower_displacement_index: int = INPUT
    lower_velocity_index: int = INPUT
    spring_deflection: Callable | None = None
    invariants: tuple[str, ...] = ("air_mass",)
    road_tracks: int = 1
    linear_response: Callable | None = field(default=None, compare=False)
    body_mode_stiffness: Callable | None = field(default=None, compare=False)
    tyre_load: Callable | None = field(default=None, compare=False)

    @property
    def state_count(self) -> int:
        """Number of model states [-]."""
        return len(self.state_names)

    @property
    def base_excited(self) -> bool:
        """Whether the air spring's lower end is the prescribed input itself."""
        return self.lower_velocity_index == INPUT

    def initial_state(self, params: Parameters) -> np.ndarray:
        """Static equilibrium (Eq. (21)): displacements and velocities 0, pressures P_sp,e."""
        state = np.zeros(len(self.state_names))
        state[self.pressure_index] = params.pressure
        state[self.pressure_index + 1] = params.pressure
        return state


_TRAVEL = OutputSpec("suspension_travel", "m", "air-spring deflection h - h_e")
_ACCELERATION = OutputSpec("body_acceleration", "m/s^2", "sprung-mass acceleration z''")

MODELS: dict[str, ModelSpec] = {
    "quarter1": ModelSpec(
        "quarter1", 0, quarter1.STATE_NAMES, quarter1.quarter1_rhs,
        quarter1.quarter1_lower_velocity, 1, 2,
        "1-DOF sprung mass on a moving base (the paper's model)",
        state_units=quarter1.STATE_UNITS, outputs=(_TRAVEL, _ACCELERATION),
        spring_deflection=quarter1.quarter1_spring_deflection,
        linear_response=quarter1.quarter1_linear_response,
        body_mode_stiffness=quarter1.quarter1_body_mode_stiffness),
    "quarter2": ModelSpec(
        "quarter2", 1, quarter2.STATE_NAMES, quarter2.quarter2_rhs,
        quarter2.quarter2_lower_velocity, 1, 4,
        "2-DOF quarter car: sprung mass, unsprung mass, tyre, road input",
        state_units=quarter2.STATE_UNITS,
        outputs=(_TRAVEL, _ACCELERATION,
                 OutputSpec("tyre_load", "N", "dynamic tyre force k_t (z_r - z_u) "
                            "+ c_t (z_r' - z_u')")),
        lower_displacement_index=2, lower_velocity_index=3,
        spring_deflection=quarter2.quarter2_spring_deflection,
        linear_response=quarter2.quarter2_linear_response,
        body_mode_stiffness=quarter2.quarter2_body_mode_stiffness,
        tyre_load=quarter2.quarter2_tyre_load),
}

#: The default model of the frequency-domain commands: the paper's.
DEFAULT_MODEL = "quarter1"
#: The default model of road runs (a wheel on a road profile).
DEFAULT_ROAD_MODEL = "quarter2"
#: Most states any model integrates, plus a lagging valve's diameter [-].
MAX_STATES = max(spec.state_count for spec in MODELS.values()) + 1


def get_model(name: str | ModelSpec) -> ModelSpec:
    """Look a model up by name."""
    if isinstance(name, ModelSpec):
        return name
    if name not in MODELS:
        raise ParameterError("model", name, "one of " + ", ".join(MODELS))
    return MODELS[name]
