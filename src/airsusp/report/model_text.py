"""The model as the report states it: the equations it relies on, numbered as in
``docs/model.md`` (which pip users do not have), and the paper's corrections.

The equation lines are copied from ``docs/model.md``; a test checks that each
one still appears there word for word. A run on another air-spring geometry
or static state gets its own section 3 and equilibrium statement
(:func:`model_equations`, :func:`corrections`, :func:`static_state_text`),
from the run's parameter set (the ``parameters`` JSON of its Datasets).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

__all__ = ["CORRECTIONS", "EQUATIONS", "MULTISINE_NOTE", "corrections", "equation_tags",
           "geometry_section", "model_equations", "static_state_text"]

#: (docs/model.md section, its title, the equation lines of it the report uses).
EQUATIONS: tuple[tuple[int, str, tuple[str, ...]], ...] = (
    (1, "Mechanical part (1-DOF, base excited)", (
        "[1.1]  h(t)  = h_e + z - z0",
        "[1.2]  M z'' = -k (z - z0) - c (z' - z0') + F_sp",
        "[1.3]  paper (default): F_sp = (P_sp - P_sp,e) A_eff(h)",
        "[1.4]  gauge:           F_sp = (P_sp - P_atm) A_eff(h) - (P_sp,e - P_atm) A_eff(h_e)",
    )),
    (2, "Air spring and reservoir (polytropic gas)", (
        "[2.1]  P_sp' = n R T_e / V_sp (P_sp/P_sp,e)^((n-1)/n) m_dot - n P_sp / V_sp V_sp'",
        "[2.2]  P_r'  = -n R T_e / V_r (P_r/P_sp,e)^((n-1)/n) m_dot",
        "[2.3]  V_sp' = (dV_sp/dh) h'",
    )),
    (3, "Geometry of the air spring (Firestone 1T15M-2)", (
        "[3.1]  V_sp(h)  =  0.05 h - 0.00156   [m^3]",
        "[3.2]  A_eff(h) = -0.05 h + 0.0573    [m^2]",
    )),
    (4, "The valve (orifice between spring and reservoir), gamma = 1.4", (
        "[4.1]  r_c = (2/(γ+1))^(γ/(γ-1)) = 0.5283",
        "[4.2]  r >  r_c: q = C_d S P_u sqrt(2γ/((γ-1) R T_e) (r^(2/γ) - r^((γ+1)/γ)))",
        "[4.3]  r <= r_c: q = C_d S P_u sqrt(γ/(R T_e)) (2/(γ+1))^((γ+1)/(2(γ-1)))",
        "[4.4]  m_dot = sign(P_r - P_sp) q",
    )),
    (5, "Excitation", (
        "[5.1]  z0(t) = sum_i a_i sin(2 π f_i t + φ_i)",
    )),
    (6, "Transfer function of vertical displacement", (
        "[6.1]  H(f) = |Z(f)| / |Z0(f)|",
    )),
    (7, "Semi-active valve control", (
        "[7.1]  direct:   z' (z' - z_l') > 0  ->  d = valve_d_max,  otherwise valve_d_min",
        "[7.2]  inverted: z' (z' - z_l') > 0  ->  d = valve_d_min,  otherwise valve_d_max",
    )),
    (9, "Beyond the paper: the 2-DOF quarter car (F_susp: the right-hand side of [1.2] "
        "with z_l = z_u) and the small-signal air-spring stiffness in the two valve limits", (
        "[9.1]  M   z_s'' = F_susp(z_s - z_u, z_s' - z_u', P_sp)",
        "[9.2]  m_u z_u'' = -F_susp - k_t (z_u - z_r) - c_t (z_u' - z_r')",
        "[9.3]  closed:     k_air = n P_sp,e A_e (dV/dh) / V_sp,e",
        "[9.4]  wide open:  k_air = n P_sp,e A_e (dV/dh) / (V_sp,e + V_r)",
    )),
)

#: The paper's misprints corrected in the model, each with the equation it concerns.
CORRECTIONS: tuple[str, ...] = (
    "the air-spring force pushes the body up when compressed: `+F_sp` in [1.2] (paper "
    "(2), (4): `-F_sp`)",
    "compression raises the chamber pressure: `- n P_sp/V_sp V_sp'` in [2.1] (paper (14), "
    "(16): `+`)",
    "the reservoir loses what the spring gains: the sign of [2.2] (paper (19)); the "
    "isothermal form is [2.2] with n = 1 (paper (20) keeps a stray n)",
    "the orifice flow uses gamma = 1.4 and the critical ratio 0.5283 [4.1] (paper: 0.518), "
    "with the choked exponent of [4.3], so the flow is continuous at r_c, and it runs "
    "from high to low pressure [4.4]",
    "the equilibrium volume and area come from [3.1], [3.2] at h_e = 0.24 m: 0.01044 m^3 "
    "and 0.0453 m^2 (the paper's Table 1 gives 0.011 and 0.0485)",
)

#: Why the multisine markers differ from the stepped-sine curve (said once in the report).
MULTISINE_NOTE = (
    "The model is nonlinear: the air spring's stiffness depends on the pressure [2.1] and "
    "on the height through V_sp(h) and A_eff(h) [3.1], [3.2], and the orifice's flow [4.2] "
    "is not proportional to the pressure difference, so its equivalent damping depends on "
    "the amplitude. A stepped sine excites one line of 0.012 m at a time; the multisine "
    "excites all ten lines together, so the spring and the valve work at the amplitude "
    "of the summed motion, several times larger. Each line then sees another equivalent "
    "stiffness and damping than the single sine, and the distortion of the lower lines "
    "(their harmonics and intermodulation products, which fall on the multisine's common "
    "grid) adds to the response at the higher ones. So the multisine markers leave the "
    "stepped-sine curve around and above the resonance (about 1-8 Hz, where the air "
    "spring and the valve work hardest; each figure's caption gives the numbers) and meet "
    "it again far from it, where the response is nearly linear. For a linear system the "
    "two would coincide.")


#: The paper's air spring (Firestone 1T15M-2, Table 1): the affine laws [3.1], [3.2].
PAPER_GEOMETRY = {"kind": "affine", "volume_slope": 0.05, "volume_intercept": -0.00156,
                  "area_slope": -0.05, "area_intercept": 0.0573}

#: The paper's design height h_e [m].
PAPER_DESIGN_HEIGHT = 0.24


def _same_numbers(a: Mapping[str, Any], b: Mapping[str, Any]) -> bool:
    if set(a) != set(b):
        return False
    for key in a:
        x, y = a[key], b[key]
        if isinstance(x, int | float) and not isinstance(x, bool) \
                and isinstance(y, int | float) and not isinstance(y, bool):
            if not math.isclose(float(x), float(y), rel_tol=1e-12, abs_tol=0.0):
                return False
        elif x != y:
            return False
    return True


def _signed(value: float, unit_free: str = "") -> str:
    return f"{'-' if value < 0 else '+'} {abs(value):.6g}{unit_free}"


def geometry_section(geometry: Mapping[str, Any] | None) -> tuple[int, str, tuple[str, ...]]:
    """Section 3 of :data:`EQUATIONS` for a run's air-spring geometry (its TOML mapping).

    The paper's Firestone 1T15M-2 laws (or ``None``: unknown) give the docs'
    lines; other affine coefficients give the same laws with the run's
    numbers; a table gives the interpolation through its heights.

    Parameters
    ----------
    geometry : mapping or None
        ``geometry`` of the parameter mapping (``kind`` ``affine`` or ``table``).

    Returns
    -------
    (int, str, tuple of str)
        Section number, title, equation lines.
    """
    paper = next(entry for entry in EQUATIONS if entry[0] == 3)
    if geometry is None or _same_numbers(dict(geometry), PAPER_GEOMETRY):
        return paper
    if geometry.get("kind", "affine") == "affine":
        full = {**PAPER_GEOMETRY, **geometry}
        return (3, "Geometry of the air spring (affine laws, this run's coefficients)", (
            f"[3.1]  V_sp(h)  =  {full['volume_slope']:.6g} h "
            f"{_signed(full['volume_intercept'])}   [m^3]",
            f"[3.2]  A_eff(h) =  {full['area_slope']:.6g} h "
            f"{_signed(full['area_intercept'])}    [m^2]",
        ))
    heights = [float(h) for h in geometry.get("height", ())]
    span = (f"{len(heights)} tabulated heights {heights[0]:.6g}-{heights[-1]:.6g} m"
            if heights else "the tabulated heights")
    return (3, "Geometry of the air spring (this run's table, manufacturer data)", (
        f"[3.1]  V_sp(h)  : piecewise linear through the volumes at the {span}   [m^3]",
        "[3.2]  A_eff(h) : piecewise linear through the effective areas at the same "
        "heights   [m^2]",
        "       (a height outside the table stops the run: no extrapolation)",
    ))


def model_equations(parameters: Mapping[str, Any] | None = None
                    ) -> tuple[tuple[int, str, tuple[str, ...]], ...]:
    """:data:`EQUATIONS` with section 3 stated for the run's geometry (:func:`geometry_section`).

    Parameters
    ----------
    parameters : mapping, optional
        The run's parameter set as a mapping (SI); default the paper's.
    """
    section = geometry_section((parameters or {}).get("geometry"))
    return tuple(section if number == 3 else (number, title, lines)
                 for number, title, lines in EQUATIONS)


def _equilibrium(parameters: Mapping[str, Any]) -> tuple[float, float, float] | None:
    """(h_e [m], V_sp,e [m^3], A_eff(h_e) [m^2]) of a parameter mapping, or None."""
    from airsusp.errors import ParameterError
    from airsusp.geometry import geometry_from_mapping

    if "design_height" not in parameters:
        return None
    height = float(parameters["design_height"])
    try:
        geometry = geometry_from_mapping(parameters.get("geometry") or PAPER_GEOMETRY)
        volume, _, area = geometry.evaluate(height)
    except (ParameterError, TypeError, ValueError):
        return None
    return height, float(volume), float(area)


def corrections(parameters: Mapping[str, Any] | None = None) -> tuple[str, ...]:
    """:data:`CORRECTIONS`, the equilibrium volume and area stated at the run's h_e and geometry.

    Parameters
    ----------
    parameters : mapping, optional
        The run's parameter set as a mapping (SI); default the paper's.
    """
    equilibrium = _equilibrium(parameters) if parameters else None
    if equilibrium is None:
        return CORRECTIONS
    height, volume, area = equilibrium
    paper = (math.isclose(height, PAPER_DESIGN_HEIGHT, rel_tol=1e-12)
             and geometry_section(parameters.get("geometry"))[1] == EQUATIONS[2][1])
    if paper:
        return CORRECTIONS
    return (*CORRECTIONS[:-1],
            f"the equilibrium volume and area come from [3.1], [3.2] at this run's h_e = "
            f"{height:.6g} m: {volume:.4g} m^3 and {area:.4g} m^2 (the paper's Table 1 "
            "states its own air spring's values, which its laws [3.1], [3.2] do not give; "
            "the model always takes them from the geometry)")


def static_state_text(parameters: Mapping[str, Any] | None) -> str:
    """One sentence stating the run's static state (h_e, P_sp,e, V_sp,e, A_eff(h_e), V_r).

    Empty when the mapping does not give them (e.g. a model with one set per axle).

    Parameters
    ----------
    parameters : mapping or None
        The run's parameter set as a mapping (SI).
    """
    equilibrium = _equilibrium(parameters) if parameters else None
    if equilibrium is None or "pressure" not in parameters:
        return ""
    height, volume, area = equilibrium
    text = (f"Static state of this run (its base parameter set; a swept parameter changes "
            f"it per curve): h_e = {height:.6g} m, P_sp,e = "
            f"{float(parameters['pressure']) / 1e5:.6g} bar absolute, V_sp,e = V_sp(h_e) = "
            f"{volume:.4g} m^3, A_e = A_eff(h_e) = {area:.4g} m^2")
    if "reservoir_volume" in parameters:
        text += f", V_r = {float(parameters['reservoir_volume']) * 1e3:.6g} L"
    if "polytropic_index" in parameters:
        text += f", n = {float(parameters['polytropic_index']):.6g}"
    if "force_law" in parameters:
        text += (f", force law `{parameters['force_law']}` "
                 f"({'[1.4]' if parameters['force_law'] == 'gauge' else '[1.3]'})")
    return text + "."


def equation_tags() -> tuple[str, ...]:
    """Every equation number the report states, e.g. ``("[1.1]", ...)``."""
    return tuple(line.split()[0] for _, _, lines in EQUATIONS for line in lines)
