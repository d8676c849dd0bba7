"""Air-spring geometry (docs/model.md section 3)."""

import numpy as np
import pytest

from airsusp.errors import ParameterError
from airsusp.geometry import AffineGeometry, TabulatedGeometry, geometry_from_mapping
from airsusp.physics.geometry import interpolate_geometry


def test_equilibrium_values_come_from_the_functions_not_table_1(paper):
    # docs/model.md section 3: V(0.24) = 0.01044 m^3 and A(0.24) = 0.0453 m^2, not
    # Table 1's 0.011 and 0.0485.
    assert paper.equilibrium_volume == pytest.approx(0.05 * 0.24 - 0.00156, rel=1e-14)
    assert paper.equilibrium_area == pytest.approx(-0.05 * 0.24 + 0.0573, rel=1e-14)
    assert paper.equilibrium_volume != pytest.approx(0.011, rel=1e-2)
    assert paper.equilibrium_area != pytest.approx(0.0485, rel=1e-2)


@pytest.mark.parametrize("height", [-0.5, 0.0, 0.1, 0.24, 0.9, 2.0])
def test_affine_geometry_is_exact_everywhere(height):
    volume, slope, area = AffineGeometry().evaluate(height)
    assert volume == pytest.approx(0.05 * height - 0.00156, abs=1e-15)
    assert slope == pytest.approx(0.05, rel=1e-14)
    assert area == pytest.approx(-0.05 * height + 0.0573, abs=1e-15)


def test_tabulated_geometry_interpolates_and_refuses_outside():
    table = TabulatedGeometry(height=(0.1, 0.2, 0.3), volume=(0.004, 0.009, 0.016),
                              area=(0.05, 0.047, 0.043))
    volume, slope, area = table.evaluate(0.25)
    assert volume == pytest.approx(0.0125)
    assert slope == pytest.approx(0.07)
    assert area == pytest.approx(0.045)
    assert table.evaluate(0.1)[0] == pytest.approx(0.004)
    with pytest.raises(ParameterError, match="tabulated"):
        table.evaluate(0.31)
    *_, inside = interpolate_geometry(0.05, *table.tables())
    assert not inside


@pytest.mark.parametrize("mapping, name", [
    ({"kind": "table", "height": [0.1], "volume": [0.01], "area": [0.04]}, "geometry.height"),
    ({"kind": "table", "height": [0.2, 0.1], "volume": [0.01, 0.02], "area": [0.04, 0.04]},
     "geometry.height"),
    ({"kind": "table", "height": [0.1, 0.2], "volume": [0.01, -0.02], "area": [0.04, 0.04]},
     "geometry.volume"),
    ({"kind": "table", "height": [0.1, 0.2], "volume": [0.01], "area": [0.04, 0.04]},
     "geometry.volume"),
    ({"kind": "cubic"}, "geometry.kind"),
    ({"kind": "affine", "volume_slope": "x"}, "volume_slope"),
    ({"kind": "affine", "bogus": 1.0}, "geometry.bogus"),
])
def test_bad_geometry_is_refused_with_its_name(mapping, name):
    with pytest.raises(ParameterError) as info:
        geometry_from_mapping(mapping)
    assert info.value.name == name


def test_table_equal_to_affine_gives_same_model(paper):
    heights = np.linspace(0.1, 0.4, 7)
    table = TabulatedGeometry(height=tuple(heights), volume=tuple(0.05 * heights - 0.00156),
                              area=tuple(-0.05 * heights + 0.0573))
    params = paper.replace(geometry=table)
    assert params.equilibrium_volume == pytest.approx(paper.equilibrium_volume, rel=1e-12)
    assert params.equilibrium_area == pytest.approx(paper.equilibrium_area, rel=1e-12)
