"""``airsusp spring-rate``: dynamic spring rate and natural frequency at design height.

Two ways in: manufacturer data as published (gauge pressure, effective areas
and volumes at design height and half an inch below/above, load), in SI or
imperial units; or a parameter set (preset/config/--set), whose geometry is
sampled at h_e and h_e +/- the half-stroke.
"""

from __future__ import annotations

import sys
from pathlib import Path

import typer

from airsusp.analysis.spring_rate import (
    FIRESTONE_HALF_STROKE,
    FIRESTONE_POLYTROPIC_INDEX,
    STANDARD_GRAVITY,
    spring_rate,
    spring_rates_per_axle,
)
from airsusp.cli.app import app
from airsusp.cli.common import (
    CONFIG_OPTION,
    PRESET_OPTION,
    SET_OPTION,
    build_parameters,
    dump_json,
    parse_number,
)
from airsusp.errors import ParameterError
from airsusp.physics.constants import ATMOSPHERIC_PRESSURE
from airsusp.plausibility import static_force_balance

# SI value of one unit of each input, per unit system (NIST SP 811 factors).
_INCH = 0.0254
_UNITS = {
    "si": {"pressure": (1.0, "Pa"), "area": (1.0, "m^2"), "volume": (1.0, "m^3"),
           "force": (1.0, "N"), "length": (1.0, "m"), "rate": (1.0, "N/m")},
    "imperial": {"pressure": (6894.757293168, "psi"), "area": (_INCH**2, "in^2"),
                 "volume": (_INCH**3, "in^3"), "force": (4.4482216152605, "lbf"),
                 "length": (_INCH, "in"), "rate": (4.4482216152605 / _INCH, "lbf/in")},
}


def _value(name: str, text: str | None, units: dict, kind: str) -> float | None:
    if text is None:
        return None
    factor, unit = units[kind]
    return parse_number(name, text, f"a finite number > 0 [{unit}]", minimum=0.0) * factor


@app.command("spring-rate")
def spring_rate_command(
    preset: str = PRESET_OPTION,
    config: Path | None = CONFIG_OPTION,
    set_: list[str] | None = SET_OPTION,
    gauge_pressure: str | None = typer.Option(None, "--gauge-pressure", metavar="P",
                                              help="Gauge pressure at design height."),
    area: str | None = typer.Option(None, "--area", metavar="A",
                                    help="Effective area at design height (gives the load)."),
    area_compressed: str | None = typer.Option(None, "--area-compressed", metavar="A",
                                               help="Effective area half a stroke below."),
    area_extended: str | None = typer.Option(None, "--area-extended", metavar="A",
                                             help="Effective area half a stroke above."),
    volume: str | None = typer.Option(None, "--volume", metavar="V",
                                      help="Internal volume at design height."),
    volume_compressed: str | None = typer.Option(None, "--volume-compressed", metavar="V",
                                                 help="Internal volume half a stroke below."),
    volume_extended: str | None = typer.Option(None, "--volume-extended", metavar="V",
                                               help="Internal volume half a stroke above."),
    load: str | None = typer.Option(None, "--load", metavar="F",
                                    help="Load at design height (default gauge x area)."),
    half_stroke: str | None = typer.Option(
        None, "--half-stroke", metavar="S",
        help="Distance to each published height (default 1/2 in = 0.0127 m)."),
    index: str | None = typer.Option(
        None, "--polytropic-index", "--index", metavar="N",
        help="Polytropic index (default 1.38 for data, polytropic_index for a preset)."),
    atmospheric: str | None = typer.Option(None, "--atmospheric-pressure", metavar="P",
                                           help="Ambient pressure (default 101325 Pa)."),
    units: str = typer.Option("si", "--units",
                              help="Units of the data and output: si (Pa, m^2, m^3, N, m) "
                                   "or imperial (psi, in^2, in^3, lbf, in)."),
    reservoir: bool = typer.Option(False, "--reservoir",
                                   help="Preset mode: add the reservoir volume (valve open)."),
    json_output: bool = typer.Option(False, "--json", help="Print one JSON object on stdout "
                                                           "instead of the table."),
) -> None:
    """Dynamic spring rate and natural frequency at design height (Firestone's formula)."""
    if units not in _UNITS:
        raise ParameterError("units", units, "'si' or 'imperial'")
    table = _UNITS[units]
    stroke = _value("half-stroke", half_stroke, table, "length")
    if stroke is None:
        stroke = FIRESTONE_HALF_STROKE
    data = {"gauge-pressure": gauge_pressure, "area-compressed": area_compressed,
            "area-extended": area_extended, "volume": volume,
            "volume-compressed": volume_compressed, "volume-extended": volume_extended}
    manufacturer = any(v is not None for v in (*data.values(), area, load))
    if manufacturer:
        missing = [name for name, v in data.items() if v is None]
        if missing:
            raise ParameterError(missing[0], None, "a value (manufacturer data needs "
                                 + ", ".join(f"--{n}" for n in data) + ")")
        n = (FIRESTONE_POLYTROPIC_INDEX if index is None
             else parse_number("polytropic-index", index, "1 <= n <= 1.4 [-]"))
        p_atm = _value("atmospheric-pressure", atmospheric, table, "pressure")
        result = spring_rate(
            _value("gauge-pressure", gauge_pressure, table, "pressure"),
            _value("area-compressed", area_compressed, table, "area"),
            _value("area-extended", area_extended, table, "area"),
            _value("volume", volume, table, "volume"),
            _value("volume-compressed", volume_compressed, table, "volume"),
            _value("volume-extended", volume_extended, table, "volume"),
            area_design=_value("area", area, table, "area"),
            load=_value("load", load, table, "force"), half_stroke=stroke,
            polytropic_index=n,
            atmospheric_pressure=ATMOSPHERIC_PRESSURE if p_atm is None else p_atm)
        source = "manufacturer data"
    else:
        params = build_parameters(preset, config, set_)
        n = None if index is None else parse_number("polytropic-index", index,
                                                    "1 <= n <= 1.4 [-]")
        rates = spring_rates_per_axle(params, half_stroke=stroke, polytropic_index=n,
                                      with_reservoir=reservoir)
        masses = {axle: b.mass for axle, b in static_force_balance(params).items()}
        source = f"preset {preset}" + (f" + {config}" if config else "")
        if "" not in rates:  # several axles: one block each
            payload = {axle: _payload(rate, table, units, masses[axle])
                       for axle, rate in rates.items()}
            payload.update(source=source, with_reservoir=bool(reservoir), units=units)
            if json_output:
                sys.stdout.write(dump_json(payload) + "\n")
                return
            sys.stdout.write("".join(f"{axle}: " + _text(rate, table, units, source,
                                                         masses[axle])
                                     for axle, rate in rates.items()))
            return
        result = rates[""]
        mass = masses[""]
    payload = {**_payload(result, table, units, None if manufacturer else mass),
               "source": source,
               "with_reservoir": bool(reservoir and not manufacturer), "units": units}
    if json_output:
        sys.stdout.write(dump_json(payload) + "\n")
        return
    sys.stdout.write(_text(result, table, units, source, None if manufacturer else mass))


def _payload(result, table: dict, units: str, mass: float | None = None) -> dict:
    """The JSON of one spring; with a parameter set's ``mass``, its load against m g."""
    payload = {**result.to_dict(), "natural_frequency_cpm": result.natural_frequency * 60.0}
    if mass is not None:
        weight = mass * STANDARD_GRAVITY
        payload.update(mass_kg=mass, weight_n=weight, load_to_weight=result.load / weight)
    if units != "si":
        payload["rate_lbf_per_in"] = result.rate / table["rate"][0]
        payload["load_lbf"] = result.load / table["force"][0]
        if mass is not None:
            payload["weight_lbf"] = payload["weight_n"] / table["force"][0]
    return payload


def _text(result, table: dict, units: str, source: str, mass: float | None = None) -> str:
    rate_factor, rate_unit = table["rate"]
    force_factor, force_unit = table["force"]
    weight = "" if mass is None else (
        f" ({result.load / (mass * STANDARD_GRAVITY):.3g} x the weight m g = "
        f"{mass * STANDARD_GRAVITY / force_factor:.6g} {force_unit} of mass {mass:.6g} kg)")
    return (f"spring rate K = {result.rate / rate_factor:.6g} {rate_unit}"
            + (f" ({result.rate:.6g} N/m)" if units != "si" else "") + "\n"
            f"load = {result.load / force_factor:.6g} {force_unit}{weight}\n"
            f"natural frequency f_n = {result.natural_frequency:.4g} Hz "
            f"({result.natural_frequency * 60:.4g} cpm), n = {result.polytropic_index:g}, "
            f"half-stroke {result.half_stroke:g} m ({source})\n")
