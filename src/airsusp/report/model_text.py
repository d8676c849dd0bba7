"""The model as the report states it: the equations it relies on, numbered as in
``docs/model.md`` (which pip users do not have), and the paper's corrections.

The equation lines are copied from ``docs/model.md``; a test checks that each
one still appears there word for word.
"""

from __future__ import annotations

__all__ = ["CORRECTIONS", "EQUATIONS", "MULTISINE_NOTE", "equation_tags"]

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


def equation_tags() -> tuple[str, ...]:
    """Every equation number the report states, e.g. ``("[1.1]", ...)``."""
    return tuple(line.split()[0] for _, _, lines in EQUATIONS for line in lines)
