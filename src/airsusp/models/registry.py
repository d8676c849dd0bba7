"""Registry of the models by name: each declares what an engine or an analysis needs.

An engine or an analysis never names a model: it reads the declaration
(:class:`ModelSpec`) and, in compiled code, calls the model's functions
through the hook templates of :mod:`airsusp.models.compiled`, which each
kernel's copy for the model binds to them (:mod:`airsusp.engine.specialise`).
A new model adds its module and one entry here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from airsusp.errors import ParameterError
from airsusp.models import halfcar, halfcar_linear, layout, quarter1, quarter2
from airsusp.params import Parameters, parameters_to_mapping
from airsusp.vehicle_params import HalfCarParameters, halfcar_to_mapping

__all__ = ["DEFAULT_MODEL", "DEFAULT_ROAD_MODEL", "INPUT", "MAX_CHANNELS", "MAX_INVARIANTS",
           "MAX_PACKED", "MAX_STATES", "MAX_TRACKS", "MODELS",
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
    rate : bool
        For a response (:attr:`ModelSpec.responses`): the compiled response
        hook gives this quantity's time integral (a velocity for an
        acceleration), so its Fourier coefficient is that of the hook's
        value times ``i 2 pi f`` (exact for a periodic response).
    """

    name: str
    unit: str
    description: str
    rate: bool = False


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
    channels : tuple of (int, int, int)
        One entry per valve channel (air-spring circuit with its own
        valve): the state indices of the body velocity at that air spring
        (the valve law's z'), of its lower end's velocity (z_l'; ``-1 - k``
        for input track k's velocity) and of its spring pressure (its
        reservoir pressure follows). Channel c's valve parameters are the
        c-th quarter-car block of the packed vector
        (:data:`~airsusp.models.layout.PACKED_SIZE` floats each); a lagging
        valve's diameter of channel c is state ``state_count + c``.
    responses : tuple of OutputSpec
        What a steady-state run can give the transfer function H of, against
        input track 0 (``tf --output NAME``); the first is the default. The
        compiled hook ``response(code, k, y, inputs, p)``
        (:mod:`airsusp.models.compiled`) evaluates response k.
    invariant_count : int
        Most conserved quantities the compiled invariant hook gives (one
        per chamber with every valve closed) [-].
    packed_size : int
        Length of the model's packed parameter vector [-].
    pack : callable
        ``pack(params) -> (p, heights, volumes, areas, extrapolate)``: the
        model packs its own parameters and geometry tables for compiled
        code (engines never read a parameter set's fields for the model).
    channel_parameters : callable
        ``channel_parameters(params) -> tuple of Parameters``: each valve
        channel's quarter-car set (valve, air spring, reservoir), in channel
        order; what engines read for valve timing, tolerances and the
        conserved quantities.
    parameters_type : type
        The parameter set class the model takes.
    parameters_mapping : callable
        ``parameters_mapping(params) -> dict``: the set as a TOML/JSON-ready
        mapping (a result's ``parameters``).
    invariants_function : callable
        Compiled ``invariants(kind, p, heights, volumes, areas, x, inputs,
        out) -> count``: the conserved quantities of ``kind``
        (:mod:`airsusp.models.invariants`) at state x, for the steady-state
        engine's conserved-quantity equations.
    response : callable
        Compiled ``response(k, y, inputs, p)``: the value of response k.
    input_offsets : callable
        ``input_offsets(params) -> tuple of float``: how far behind the first
        each input track is [m] (a half car's rear wheel: the wheelbase),
        what a road delays by (:func:`~airsusp.engine.cases.axle_tracks`).
    default_preset : str or None
        The preset the commands load for this model when none is named
        (None: the quarter cars' ``paper-default``).
    linear_system : callable or None
        State-space linearisation hook ``linear_system(params, conductance)
        -> LinearSystem`` (:mod:`airsusp.models.state_space`; the valves'
        conductance [kg/(s Pa)], None for their small-signal slopes), read
        by :mod:`airsusp.analysis.modal` (``airsusp linear``: modes, H of any
        output, comfort); None: not declared.
    seat_response, rotation_response : str or None
        Names of the responses a road run's comfort figures weight: the
        seat point's vertical acceleration (Wk) and the body's angular
        acceleration (We).
    channel_responses : tuple of (str, str or None)
        Per valve channel: its travel response and its tyre-load response.
    supported_masses : callable or None
        ``supported_masses(params) -> tuple of float``: static mass on each
        tyre [kg], for the dynamic load coefficient.
    conduit_power : callable or None
        ``conduit_power(states, params) -> ndarray``: power [W] dissipated by
        the model's orifices that are not valve channels (a half car's
        interconnect), added to the valves' in the road metrics; None: none.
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
    channels: tuple[tuple[int, int, int], ...] = ()
    responses: tuple[OutputSpec, ...] = ()
    invariant_count: int = 2
    packed_size: int = layout.PACKED_SIZE
    pack: Callable = field(default=layout.pack_quarter, compare=False)
    channel_parameters: Callable = field(default=layout.single_channel, compare=False)
    parameters_type: type = Parameters
    parameters_mapping: Callable = field(default=parameters_to_mapping, compare=False)
    invariants_function: Callable | None = field(default=None, compare=False)
    response: Callable | None = field(default=None, compare=False)
    input_offsets: Callable = field(default=lambda params: (0.0,), compare=False)
    default_preset: str | None = None
    linear_system: Callable | None = field(default=None, compare=False)
    seat_response: str | None = None
    rotation_response: str | None = None
    channel_responses: tuple[tuple[str, str | None], ...] = ()
    supported_masses: Callable | None = field(default=None, compare=False)
    conduit_power: Callable | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if not self.channels:
            object.__setattr__(self, "channels", ((self.body_velocity_index,
                                                   self.lower_velocity_index,
                                                   self.pressure_index),))
        if not self.responses:
            object.__setattr__(self, "responses", (OutputSpec(
                self.state_names[self.response_index], self.state_units[self.response_index]
                if self.state_units else "m", "body displacement"),))

    @property
    def state_count(self) -> int:
        """Number of model states [-]."""
        return len(self.state_names)

    @property
    def channel_count(self) -> int:
        """Number of valve channels (air-spring circuits with a valve) [-]."""
        return len(self.channels)

    def response_number(self, name: str | None) -> int:
        """Index of the named response in :attr:`responses` (None: the default, 0)."""
        if name is None:
            return 0
        names = [r.name for r in self.responses]
        if name not in names:
            raise ParameterError("output", name, f"one of {', '.join(names)} (model "
                                                 f"{self.name})")
        return names.index(name)

    @property
    def base_excited(self) -> bool:
        """Whether the air spring's lower end is the prescribed input itself."""
        return self.lower_velocity_index == INPUT

    def initial_state(self, params) -> np.ndarray:
        """Static equilibrium (Eq. (21)): displacements and velocities 0, pressures P_sp,e."""
        state = np.zeros(len(self.state_names))
        for (_, _, pressure), axle in zip(self.channels, self.channel_parameters(params),
                                          strict=True):
            state[pressure] = axle.pressure
            state[pressure + 1] = axle.pressure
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
        invariants_function=quarter1.quarter1_invariants, response=quarter1.quarter1_response,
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
        invariants_function=quarter2.quarter2_invariants, response=quarter2.quarter2_response,
        linear_response=quarter2.quarter2_linear_response,
        body_mode_stiffness=quarter2.quarter2_body_mode_stiffness,
        tyre_load=quarter2.quarter2_tyre_load),
}

_HALFCAR_RESPONSES = tuple(OutputSpec(name, unit, text, rate)
                           for name, unit, text, rate in halfcar.RESPONSES)
MODELS["halfcar"] = ModelSpec(
    "halfcar", 2, halfcar.STATE_NAMES, halfcar.halfcar_rhs, halfcar.halfcar_lower_velocity, 1,
    8, "half car (pitch plane): body bounce and pitch on two axles, each with its air spring, "
    "reservoir and valve; a front-rear interconnect orifice",
    state_units=halfcar.STATE_UNITS, outputs=_HALFCAR_RESPONSES,
    lower_displacement_index=4, lower_velocity_index=5,
    spring_deflection=halfcar.halfcar_spring_deflection,
    invariants=("air_mass_front", "air_mass_rear"), road_tracks=2,
    channels=((1, 5, 8), (3, 7, 10)), responses=_HALFCAR_RESPONSES, invariant_count=4,
    packed_size=halfcar.PACKED_SIZE, pack=halfcar.halfcar_pack,
    channel_parameters=halfcar.halfcar_channels, parameters_type=HalfCarParameters,
    parameters_mapping=halfcar_to_mapping, invariants_function=halfcar.halfcar_invariants,
    response=halfcar.halfcar_response,
    input_offsets=lambda params: (0.0, params.wheelbase),
    default_preset="halfcar-passenger-car",
    linear_system=halfcar_linear.halfcar_linear_system,
    seat_response="seat_acceleration", rotation_response="pitch_acceleration",
    channel_responses=(("front_travel", "front_tyre_load"), ("rear_travel", "rear_tyre_load")),
    supported_masses=halfcar.halfcar_supported_masses,
    conduit_power=halfcar.halfcar_conduit_power)

#: The default model of the frequency-domain commands: the paper's.
DEFAULT_MODEL = "quarter1"
#: The default model of road runs (a wheel on a road profile).
DEFAULT_ROAD_MODEL = "quarter2"
#: Most states any model integrates, plus its lagging valves' diameters [-].
MAX_STATES = max(spec.state_count + spec.channel_count for spec in MODELS.values())
#: Most valve channels, input tracks, conserved quantities and packed
#: parameters of any model [-].
MAX_CHANNELS = max(spec.channel_count for spec in MODELS.values())
MAX_TRACKS = max(spec.road_tracks for spec in MODELS.values())
MAX_INVARIANTS = max(spec.invariant_count for spec in MODELS.values())
MAX_PACKED = max(spec.packed_size for spec in MODELS.values())


def get_model(name: str | ModelSpec) -> ModelSpec:
    """Look a model up by name."""
    if isinstance(name, ModelSpec):
        return name
    if name not in MODELS:
        raise ParameterError("model", name, "one of " + ", ".join(MODELS))
    return MODELS[name]
