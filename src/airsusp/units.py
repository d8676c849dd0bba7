"""Units of the named quantities (the glossary in docs/glossary.md).

Taken from the models' declarations (:class:`~airsusp.models.ModelSpec`
``state_names``, ``state_units`` and ``outputs``): one name, one unit, in
every model.
"""

from airsusp.models.registry import MODELS

__all__ = ["STATE_UNITS"]


def _state_units() -> dict[str, str]:
    units: dict[str, str] = {}
    for spec in MODELS.values():
        for name, unit in zip(spec.state_names, spec.state_units, strict=True):
            if units.setdefault(name, unit) != unit:
                raise RuntimeError(f"two units for state {name}: {units[name]}, {unit}")
    return units


STATE_UNITS = _state_units()
