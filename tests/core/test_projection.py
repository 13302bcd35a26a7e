import numpy as np
import pytest

from meshviz.core.errors import ParameterError
from meshviz.core.projection import Projector, resolve_crs, utm_crs


def test_utm_zone_from_domain_centre():
    assert resolve_crs(None, (-20.0, 13.0, 43.0, 63.0)).to_epsg() == 32630  # centre 3.5°W
    assert utm_crs(-3.5, -30.0).to_epsg() == 32730
    assert utm_crs(179.9, 10.0).to_epsg() == 32660


def test_scale_factor_is_true_utm_value():
    p = Projector(utm_crs(-3.0, 50.0))
    k = p.scale_factor(np.array([-3.0, -20.0]), np.array([50.0, 50.0]))
    assert k[0] == pytest.approx(0.9996, abs=1e-6)  # central meridian
    assert 1.01 < k[1] < 1.05  # 17° off the central meridian at 50°N


def test_crs_choice_errors():
    with pytest.raises(ParameterError, match="not projected"):
        resolve_crs("EPSG:4326", (0, 1, 0, 1))
    with pytest.raises(ParameterError, match="unknown CRS"):
        resolve_crs("EPSG:999999", (0, 1, 0, 1))
    assert resolve_crs("EPSG:3035", (0, 1, 50, 51)).to_epsg() == 3035
