"""Tiled meshing: equal work, shared cut nodes, a conforming merge, determinism, Dask, cancel."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import psutil
import pytest

from meshviz.core.errors import Cancelled
from meshviz.core.executor import SerialExecutor
from meshviz.core.mesh import COAST, INTERFACE, OPEN, MeshArrays
from meshviz.core.meshing.boundary import discretise
from meshviz.core.meshing.mesher import finished_mesh, mesh_domain, seed_size
from meshviz.core.meshing.passes import Runner
from meshviz.core.meshing.tiling import (
    TilingParams,
    bisect,
    iter_tiled,
    layout,
    merge,
    mesh_tile,
    round1_tasks,
    tile_count,
)
from meshviz.core.meshing.tiling.run import TileRun
from meshviz.core.params import COARSE
from meshviz.core.pipeline import prepare
from meshviz.core.progress import TileDone, drain
from tests.machine import scaled

ROOT = Path(__file__).resolve().parents[3]
PARAMS = dataclasses.replace(COARSE, metric=dataclasses.replace(COARSE.metric, h_min=4000.0, h_star=4000.0,
                                                                 h_max=20000.0))


@pytest.fixture(scope="module")
def setup(synthetic_bathymetry):
    prepared = prepare(synthetic_bathymetry, PARAMS)
    metric = prepared.metric(PARAMS.metric)
    domain = prepared.domain(PARAMS.metric)
    bnd = discretise(domain, metric, PARAMS.mesher.hausdorff)
    return domain, metric, bnd


def test_bisection_balances_hand_weights():
    # 4 columns of weight 1, 1, 1, 1 at x = 0..3 and 2 tiles: the cut falls between x = 1 and 2
    xy = np.array([[x, y] for x in range(4) for y in range(3)], float)
    boxes, cuts, w = bisect(xy, np.ones(len(xy)), 2, (-1, 4, -1, 3), tol=0.0)
    assert len(cuts) == 1 and cuts[0].axis == 0 and cuts[0].at == pytest.approx(1.5)
    assert list(w) == [6.0, 6.0]


def test_tiles_carry_equal_work(setup, coarse_prepared):
    _, metric, bnd = setup
    lay = layout(bnd, metric, 5)
    assert len(lay.tiles) == 5 and all(lay.tiles)
    assert np.abs(lay.predicted / lay.predicted.mean() - 1).max() <= 0.15
    # and on the real shelf, with coarse parameters
    prepared = coarse_prepared
    m = prepared.metric(COARSE.metric)
    lay = layout(discretise(prepared.domain(COARSE.metric), m, 0.25), m, 8)
    assert np.abs(lay.predicted / lay.predicted.mean() - 1).max() <= 0.15
    assert lay.predicted.sum() == pytest.approx(m.density(prepared.sea_mask), rel=0.02)


def test_threshold_keeps_small_meshes_in_one_tile(setup):
    _, metric, _ = setup
    assert tile_count(metric, TilingParams()) == 1
    assert tile_count(metric, TilingParams(tiles=3)) == 3
    assert tile_count(metric, TilingParams(threshold=10, tile_elements=100)) > 2


def test_round_one_tiles_share_their_cut_nodes_and_merge_conforming(setup):
    domain, metric, bnd = setup
    lay = layout(bnd, metric, 3)
    cut_nodes = np.unique(lay.interface_edges)
    assert len(cut_nodes) > 10
    tasks, fixed = round1_tasks(lay, metric, PARAMS.mesher, seed_size(metric))
    results, owner = [], []
    for ti, (task,) in enumerate(tasks):
        res = mesh_tile(task)
        assert set(np.unique(res["tags"])) <= {COAST, OPEN, INTERFACE}
        results.append(res)
        owner.append(np.full(len(res["triangles"]), ti))
    pts, tri, remap, used, bed, btg = merge(lay.points, np.empty((0, 3), np.int64), results, fixed,
                                            shared_only_on_cuts=True)
    owner = np.concatenate(owner)
    # a vertex used by triangles of two tiles is exactly a cut node (shared, not duplicated)
    tiles_of = [set() for _ in range(len(pts))]
    for t, o in zip(tri.tolist(), owner.tolist()):
        for v in t:
            tiles_of[v].add(o)
    shared = {v for v, s in enumerate(tiles_of) if len(s) > 1}
    assert shared == set(remap[cut_nodes].tolist())
    np.testing.assert_array_equal(pts[remap[cut_nodes]], lay.points[cut_nodes])
    mesh = finished_mesh(domain, MeshArrays(pts, tri, bed, btg))
    mesh.validate()  # conforming, boundary = the coast/open edges, every vertex used


@pytest.fixture(scope="module")
def serial(setup):
    domain, metric, bnd = setup
    with SerialExecutor() as ex:
        out = drain(iter_tiled(bnd, metric, PARAMS.mesher, TileRun(TilingParams(tiles=3), 3, ex)))
    return out


def test_tiled_mesh_is_valid_and_close_to_one_tile(setup, serial):
    domain, metric, bnd = setup
    mesh = finished_mesh(domain, serial.mesh)
    one = mesh_domain(domain, metric, PARAMS.mesher).mesh
    assert abs(mesh.n_elements / one.n_elements - 1) < 0.03
    assert mesh.areas().sum() == pytest.approx(bnd.polygon().area, rel=1e-9)
    assert serial.summary["cut_vertices_never_free"] == 0  # every round-1 cut vertex was free in a later round
    assert {r["round"] for r in serial.tiles} >= {1, 2}


@pytest.mark.slow
def test_same_mesh_on_two_dask_workers(setup, serial):
    from meshviz.core.executor import DaskExecutor

    domain, metric, bnd = setup
    with DaskExecutor(workers=2) as ex:
        assert ex.workers == 2
        out = drain(iter_tiled(bnd, metric, PARAMS.mesher, TileRun(TilingParams(tiles=3), 3, ex)))
    np.testing.assert_array_equal(out.mesh.points, serial.mesh.points)
    np.testing.assert_array_equal(out.mesh.triangles, serial.mesh.triangles)
    np.testing.assert_array_equal(out.mesh.edges, serial.mesh.edges)


def test_tile_progress_carries_the_finished_tile(setup):
    domain, metric, bnd = setup
    seen = []
    with SerialExecutor() as ex:
        drain(iter_tiled(bnd, metric, PARAMS.mesher, TileRun(TilingParams(tiles=2), 2, ex)),
              seen.append)
    tiles = [p for p in seen if isinstance(p, TileDone)]
    assert all(p.stage == "tile" for p in tiles)
    first = [p for p in tiles if p.round == 1]
    assert [p.step for p in first] == [1, 2] and all(p.total == 2 for p in first)
    assert first[-1].elements == sum(len(p.triangles) for p in first)
    assert all(p.points.shape[1] == 2 and p.triangles.shape[1] == 3 for p in tiles)


def test_cancel_stops_every_tile(setup):
    domain, metric, bnd = setup
    before = {p.pid for p in psutil.Process().children(recursive=True)}
    count = [0]

    def cancel():
        count[0] += 1
        return count[0] > 3

    with SerialExecutor() as ex, pytest.raises(Cancelled):
        drain(iter_tiled(bnd, metric, PARAMS.mesher, TileRun(TilingParams(tiles=3), 3, ex), Runner(cancel=cancel)))
    assert {p.pid for p in psutil.Process().children(recursive=True)} == before


def test_serial_tiles_do_not_import_dask(tmp_path):
    code = ("import sys; from meshviz.cli import main; "
            "rc = main(['mesh', '--bbox', '-8', '-4', '55', '58', '--quiet', '--tiles', '2', '--workers', '1', "
            f"'--out', {str(tmp_path / 'o')!r}]); assert rc == 0, rc; "
            "bad = [m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed')]; assert not bad, bad")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=str(ROOT),
                          timeout=scaled(120))
    assert proc.returncode == 0, proc.stderr


class RecordingExecutor(SerialExecutor):
    """A serial executor that keeps every round's task inputs, to check the rounds from outside."""

    def __init__(self):
        self.rounds = []

    def run(self, fn, tasks, cancel=None, **kw):
        self.rounds.append((fn.__name__, [t[0] for t in tasks]))
        yield from super().run(fn, tasks, cancel, **kw)


def _never_free(rounds) -> tuple[set, set]:
    """From the tasks alone: the round-1 cut vertices off the coast (exact coordinates), and
    those that were never an interior vertex of a later round's region."""
    first = [t for fn, ts in rounds if fn == "mesh_tile" for t in ts]
    cut, outer = set(), set()
    for t in first:
        e = t["edges"]
        for tag, into in ((INTERFACE, cut), (COAST, outer), (OPEN, outer)):
            into.update(map(tuple, t["points"][np.unique(e[t["tags"] == tag])].tolist()))
    cut -= outer
    freed = set()
    for fn, ts in rounds:
        if fn != "remesh_region":
            continue
        for t in ts:
            inner = np.setdiff1d(np.arange(len(t["points"])), np.unique(t["edges"]))
            freed.update(map(tuple, t["points"][inner].tolist()))
    return cut, cut - freed


def test_round_three_frees_the_cut_vertices_round_two_kept(setup, monkeypatch):
    """Round 2's pieces are made small (split into 4 however few elements the bands hold), so
    their boundaries cross the round-1 cuts and keep some cut vertices fixed; round 3 must then
    run and free every one of them. Counted from the tasks the executor was given, not from
    the tiling's own bookkeeping."""
    import sys

    try:  # tiling as one module, or as a package with the bisection in core/partition.py
        from meshviz.core.meshing.tiling import split_elements as split
    except ImportError:
        from meshviz.core.meshing.partition import split_elements as split

    domain, metric, bnd = setup
    # wherever the tiling code holds the function (a module or a package's modules)
    for mod in [m for name, m in sys.modules.items() if name.startswith("meshviz.core")]:
        if getattr(mod, "split_elements", None) is split:
            monkeypatch.setattr(mod, "split_elements", lambda p, t, el, k: split(p, t, el, max(k, 4)))
    ex = RecordingExecutor()
    out = drain(iter_tiled(bnd, metric, PARAMS.mesher, TileRun(TilingParams(tiles=3), 3, ex)))
    names = [fn for fn, _ in ex.rounds]
    assert names == ["mesh_tile", "remesh_region", "remesh_region"]  # rounds 1, 2 and 3 ran
    cut, kept_after_two = _never_free(ex.rounds[:2])
    assert len(cut) > 20 and len(kept_after_two) > 0  # round 2 really left some fixed
    _, never = _never_free(ex.rounds)
    assert never == set()
    assert out.summary["cut_vertices_never_free"] == 0
    assert {r["round"] for r in out.tiles} == {1, 2, 3}
    mesh = finished_mesh(domain, out.mesh)
    mesh.validate()


def test_a_cut_span_is_cut_into_pieces_of_metric_length_closest_to_one():
    """A straight span of 10.6 h in a uniform metric of size h is cut into 11 equal pieces
    (0.964 each, the nearest to 1), one of 10.4 h into 10 (1.04): by hand."""
    from types import SimpleNamespace

    try:  # tiling as one module, or as a package (main, after the split)
        from meshviz.core.meshing.tiling import _discretise_span
    except ImportError:
        from meshviz.core.meshing.tiling.tiles import _discretise_span

    class Uniform:
        grid = SimpleNamespace(dx=1e9, dy=1e9)

        def tensor_at(self, xy):
            return np.tile([1 / 1000.0**2, 0.0, 1 / 1000.0**2], (len(xy), 1))

    a = np.array([0.0, 0.0])
    for length, pieces in ((10_600.0, 11), (10_400.0, 10), (1_400.0, 1), (1_600.0, 2)):
        b = np.array([0.6, 0.8]) * length
        pts = _discretise_span(a, b, Uniform())
        assert len(pts) == pieces - 1, length
        chain = np.vstack([a, pts, b])
        np.testing.assert_allclose(np.hypot(*np.diff(chain, axis=0).T), length / pieces, rtol=1e-9)
