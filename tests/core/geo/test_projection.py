import numpy as np
import pytest

from meshviz.core.errors import ParameterError
from meshviz.core.geo.projection import Projector, resolve_crs, utm_crs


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


def test_projected_grid_across_the_antimeridian():
    from meshviz.core.geo.grid import ProjectedGrid
    from meshviz.core.inputs.bathymetry import Bathymetry

    lon = np.linspace(178.0, 182.0, 49)  # continuous across 180°
    lat = np.linspace(-18.0, -15.0, 37)
    LON, LAT = np.meshgrid(lon, lat)
    elev = -1000.0 - 100.0 * (LON - 178.0)  # deepens eastwards by 100 m per degree
    b = Bathymetry(lon, lat, elev, "synthetic", "z")
    crs = resolve_crs(None, b.bbox)
    assert crs.to_epsg() == 32701  # zone 1 south (centre 180°)
    g = ProjectedGrid.from_bathymetry(b, Projector(crs))
    inner = g.depth[5:-5, 5:-5]
    assert inner.min() > 1000.0 and inner.max() < 1400.0
    # the gradient points east with ~100 m per degree of longitude at ~16.5°S
    gx = np.median(g.grad[10:-10, 10:-10, 0])
    assert gx == pytest.approx(100.0 / (111_320 * np.cos(np.radians(16.5))), rel=0.1)


def test_jacobian_of_a_conformal_crs_is_k_times_a_rotation():
    p = Projector(utm_crs(-3.0, 50.0))
    lon, lat = np.array([-3.0, -20.0]), np.array([50.0, 63.0])
    J = p.jacobian(lon, lat)
    k = p.scale_factor(lon, lat)
    for j, kk in zip(J, k):
        assert np.allclose(j.T @ j, kk**2 * np.eye(2), rtol=1e-6)  # conformal: J = k R
    # 17° west of the central meridian at 63°N, grid north is turned by the meridian convergence
    conv = np.degrees(np.arctan2(-J[1, 0, 1], J[1, 1, 1]))
    assert abs(conv) == pytest.approx(15.24, abs=0.05)  # pyproj: meridian_convergence −15.238°


def test_jacobian_of_a_non_conformal_crs_and_k_far_from_one():
    """EPSG:4087 (equidistant cylindrical) at 63°N: x = a λ, y = a φ on the ellipsoid."""
    p = Projector(resolve_crs("EPSG:4087", (0, 1, 0, 1)))
    J = p.jacobian(np.array([-20.0]), np.array([63.0]))[0]
    from meshviz.core.geo.projection import radii_of_curvature

    m, n = radii_of_curvature(np.array([63.0]))
    a = 6_378_137.0
    # hand values: ∂x/∂E = a / (N cos φ) = 2.1968, ∂y/∂N = a / M = 0.99872, no shear
    assert J[0, 0] == pytest.approx(a / (n[0] * np.cos(np.radians(63.0))), rel=1e-7)
    assert J[0, 0] == pytest.approx(2.1968, abs=1e-4)
    assert J[1, 1] == pytest.approx(a / m[0], rel=1e-7)
    assert abs(J[0, 1]) < 1e-9 and abs(J[1, 0]) < 1e-9
    # the old isotropic correction √(areal scale) would be 1.48 in both directions
    assert np.sqrt(J[0, 0] * J[1, 1]) == pytest.approx(1.4812, abs=1e-3)
