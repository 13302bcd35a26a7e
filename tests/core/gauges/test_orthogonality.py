"""D-Flow FM's orthogonality and the obtuse triangles (meshviz.core.gauges.orthogonality): by
hand, and against Deltares' MeshKernel itself where it installs."""

import dataclasses

import numpy as np
import pytest

from meshviz.core.gauges.orthogonality import angles, circumcentres, obtuse, orthogonality, summary
from meshviz.core.params import COARSE
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import drain

#: T1 = (0, 0), (2, 0), (0.5, 1.5) is acute, circumcentre (1, 0.5); T2 = (2, 0), (0, 0),
#: (1.8, -0.3) is obtuse at (1.8, -0.3), circumcentre (1, 0.45), outside it beyond the shared
#: edge: moved to where the segment from its centroid (3.8/3, -0.1) crosses y = 0, x = 40.2/33.
PTS = np.array([[0.0, 0.0], [2.0, 0.0], [0.5, 1.5], [1.8, -0.3]])
TRI = np.array([[0, 1, 2], [1, 0, 3]])


def test_circumcentres_and_their_move_inside_by_hand():
    raw = circumcentres(PTS, TRI, inside=False)
    np.testing.assert_allclose(raw, [[1.0, 0.5], [1.0, 0.45]], atol=1e-12)
    inside = circumcentres(PTS, TRI)
    np.testing.assert_allclose(inside, [[1.0, 0.5], [40.2 / 33, 0.0]], atol=1e-12)


def test_orthogonality_by_hand():
    """The link from (1, 0.5) to (40.2/33, 0) against the edge (0, 0) → (2, 0): |cos| =
    (7.2/33) / hypot(7.2/33, 0.5) = 0.39992. Unmoved, both circumcentres would lie on the
    edge's perpendicular bisector and the orthogonality would be 0: it comes from obtuse
    triangles only."""
    edges, cos = orthogonality(PTS, TRI)
    assert edges.tolist() == [[0, 1]]
    assert cos[0] == pytest.approx((7.2 / 33) / np.hypot(7.2 / 33, 0.5), rel=1e-12)
    acute = np.array([[0, 1, 2], [1, 0, 3]])
    pts = PTS.copy()
    pts[3] = [1.0, -1.5]  # T2 acute now
    assert orthogonality(pts, acute)[1][0] == pytest.approx(0.0, abs=1e-12)


def test_obtuse_and_angles_by_hand():
    assert obtuse(PTS, TRI).tolist() == [False, True]
    a = angles(PTS, TRI)
    np.testing.assert_allclose(a.sum(axis=1), 180.0, atol=1e-9)
    # T1's angle at (0, 0): between (2, 0) and (0.5, 1.5), atan2(1.5, 0.5)
    assert a[0, 0] == pytest.approx(np.degrees(np.arctan2(1.5, 0.5)), abs=1e-9)
    s = summary(PTS, TRI)
    assert (s["obtuse_count"], s["obtuse_share"], s["inner_edges"]) == (1, 0.5, 1)
    assert s["above_guideline_share"] == 1.0


@pytest.fixture(scope="module")
def synthetic_mesh(synthetic_bathymetry):
    params = dataclasses.replace(COARSE, metric=dataclasses.replace(
        COARSE.metric, h_min=4000.0, h_star=4000.0, h_max=20000.0, s=0.1))
    return drain(iter_run(prepare(synthetic_bathymetry, params), params)).mesh


def test_against_meshkernel(synthetic_mesh):
    """MeshKernel (Deltares, D-Flow FM's mesh library) on the same vertices and triangles, in
    Cartesian coordinates: the same orthogonality on every inner edge and the same number of
    obtuse triangles."""
    mk_mod = pytest.importorskip("meshkernel")
    m = synthetic_mesh
    mk = mk_mod.MeshKernel(projection=mk_mod.ProjectionType.CARTESIAN)
    mk.mesh2d_set(mk_mod.Mesh2d(node_x=m.points[:, 0].copy(), node_y=m.points[:, 1].copy(),
                                edge_nodes=m.edges().ravel().astype(np.int32),
                                face_nodes=m.triangles.ravel().astype(np.int32),
                                nodes_per_face=np.full(m.n_elements, 3, np.int32)))
    got = mk.mesh2d_get()
    theirs = np.asarray(mk.mesh2d_get_orthogonality().values)
    mk_edges = got.edge_nodes.reshape(-1, 2)
    key = np.minimum(mk_edges[:, 0], mk_edges[:, 1]) * m.n_vertices + np.maximum(mk_edges[:, 0], mk_edges[:, 1])
    edges, ours = orthogonality(m.points, m.triangles)
    want = edges[:, 0] * m.n_vertices + edges[:, 1]
    order = np.argsort(key)
    pos = order[np.searchsorted(key[order], want)]
    assert (key[pos] == want).all()
    np.testing.assert_allclose(ours, theirs[pos], atol=1e-9)
    assert ours.max() > 0.1  # the mesh has obtuse triangles: the comparison is not of zeros
    assert int(obtuse(m.points, m.triangles).sum()) == mk._mesh2d_count_obtuse_triangles()
