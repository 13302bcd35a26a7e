"""Shared fixtures: a small analytic shelf–slope–ocean sea, and the bundled ETOPO-5 asset."""

from __future__ import annotations

import contextlib
import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from meshviz.core.inputs.bathymetry import Bathymetry, default_asset_path, load


def shelf_profile(x_km: np.ndarray) -> np.ndarray:
    """Depth (m) of Fig. 2's idealised profile: 100 m shelf, linear slope 50–150 km, 4000 m ocean."""
    return np.interp(x_km, [0.0, 50.0, 150.0, 1e9], [100.0, 100.0, 4000.0, 4000.0])


def write_lonlat_grid(path, lon, lat, elevation, name: str = "elevation", **attrs) -> Path:
    """A netCDF grid as a user's file has it: ``lon(lon)``, ``lat(lat)`` in degrees and
    ``name(lat, lon)`` float32 with ``units = "m"`` (plus ``attrs``), no _FillValue."""
    import netCDF4

    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("lon", len(lon))
        ds.createDimension("lat", len(lat))
        for n, v, u in (("lon", lon, "degrees_east"), ("lat", lat, "degrees_north")):
            var = ds.createVariable(n, "f8", (n,))
            var.units = u
            var[:] = v
        z = ds.createVariable(name, "f4", ("lat", "lon"))
        z.setncatts({"units": "m", **attrs})
        z[:] = elevation
    return Path(path)


def write_unwritten_grid(path, n: int, span: float) -> Path:
    """A lon/lat grid of n × n nodes over ``span`` degrees from 6°W 55°N whose data were never
    written (the file is a few kB whatever n): for the size checks made before reading."""
    import netCDF4

    with netCDF4.Dataset(path, "w") as ds:
        for name, lo in (("lon", -6.0), ("lat", 55.0)):
            ds.createDimension(name, n)
            c = ds.createVariable(name, "f8", (name,))
            c[:] = np.linspace(lo, lo + span, n)
            c.units = "degrees_east" if name == "lon" else "degrees_north"
        z = ds.createVariable("elevation", "f4", ("lat", "lon"), zlib=True, chunksizes=(500, 500))
        z.units = "m"
    return Path(path)


#: The ``dask`` command of this Python's environment.
DASK = str(Path(sys.executable).with_name("dask"))


def free_port() -> int:
    """A TCP port of 127.0.0.1 that nothing listens on."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def dask_scheduler():
    """A real ``dask scheduler`` on a free local port: yields (its process, its address) once it
    answers (MeshvizError after 60 s), and kills it on the way out."""
    from meshviz.core.errors import MeshvizError
    from meshviz.core.executor import check_scheduler
    from tests.machine import scaled

    port = free_port()
    proc = subprocess.Popen([DASK, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    addr = f"tcp://127.0.0.1:{port}"
    try:
        t0 = time.monotonic()
        while True:
            try:
                check_scheduler(addr, timeout=2)
                break
            except MeshvizError:
                if time.monotonic() - t0 > scaled(60):
                    raise
        yield proc, addr
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait()


def dask_worker(addr: str, env=None) -> subprocess.Popen:
    """A real ``dask worker`` process (one thread, no nanny) joining the scheduler at ``addr``."""
    return subprocess.Popen([DASK, "worker", addr, "--no-nanny", "--nthreads", "1", "--no-dashboard"],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


@pytest.fixture(scope="session")
def synthetic_bathymetry() -> Bathymetry:
    """A 4° × 3° box at 55°N: ocean to the west, a shelf, a coast to the east, one island.

    Coast at lon −4.5 (land east of it), slope around lon −7, an island at (−5.5°, 55.5°).
    """
    lon = np.linspace(-9.0, -4.0, 121)
    lat = np.linspace(54.0, 57.0, 73)
    LON, LAT = np.meshgrid(lon, lat)
    x_km = (-4.5 - LON) * 111.32 * np.cos(np.radians(55.0))  # distance west of the coast
    depth = np.interp(x_km, [0.0, 60.0, 150.0, 250.0, 1e9], [0.0, 80.0, 150.0, 3000.0, 3000.0])
    elev = np.where(x_km > 0, -np.maximum(depth, 1.0), 50.0)
    island = np.hypot((LON + 5.5) * np.cos(np.radians(55.5)), LAT - 55.5) < 0.12
    elev = np.where(island, 30.0, elev)
    return Bathymetry(lon=lon, lat=lat, elevation=elev, source="synthetic", variable="elevation")


@pytest.fixture(scope="session")
def asset() -> Bathymetry:
    """The bundled ETOPO-5 subset of the paper's domain (20°W–13°E, 43°–63°N)."""
    return load(default_asset_path())


def make_island_mesh():
    """A 5 km × 5 km sea of 1 km cells in UTM 30N with a one-cell island in the middle.

    Vertices ``j * 6 + i`` at (500 km + i km, 6000 km + j km), i, j = 0..5; two CCW triangles per
    cell, none in the cell (2..3) × (2..3), which is the island. The west side (x = 500 km) is
    open sea, the rest of the outer boundary and the island are coast. Depth at a vertex is
    10 m + 1 m × its index.
    """
    import pyproj

    from meshviz.core.mesh import COAST, OPEN, Mesh

    crs = pyproj.CRS.from_epsg(32630)
    ij = np.array([(i, j) for j in range(6) for i in range(6)], dtype=float)
    points = 1000.0 * ij + [500_000.0, 6_000_000.0]
    tri = []
    for j in range(5):
        for i in range(5):
            if (i, j) == (2, 2):
                continue
            a = 6 * j + i
            tri += [(a, a + 1, a + 7), (a, a + 7, a + 6)]
    outer = ([(i, i + 1) for i in range(5)] + [(6 * j + 5, 6 * j + 11) for j in range(5)]
             + [(35 - i, 34 - i) for i in range(5)] + [(30 - 6 * j, 24 - 6 * j) for j in range(5)])
    island = [(14, 15), (15, 21), (21, 20), (20, 14)]
    edges = np.array(outer + island)
    west = [(30 - 6 * j, 24 - 6 * j) for j in range(5)]
    tags = np.array([OPEN if e in west else COAST for e in outer + island], np.int8)
    to_ll = pyproj.Transformer.from_crs(crs, 4326, always_xy=True)
    lonlat = np.column_stack(to_ll.transform(points[:, 0], points[:, 1]))
    mesh = Mesh(points, np.array(tri, np.int64), edges.astype(np.int64), tags, crs, lonlat)
    mesh.validate()
    return mesh, 10.0 + np.arange(36.0)


@pytest.fixture
def island_mesh():
    """``(mesh, depth)`` of :func:`make_island_mesh`."""
    return make_island_mesh()


ROOT = Path(__file__).resolve().parents[1]

#: The session fixtures that run Table 1's coarse mesh: every file using one runs on the same
#: pytest-xdist worker, so the mesh is made once (scripts/test.sh runs ``-n 2 --dist loadgroup``).
COARSE_FIXTURES = {"coarse_job", "coarse_meshes"}
#: Fixtures that run a coarse mesh (Table 1's, or a GUI window's first mesh): a test using one is
#: ``slow`` (docs/testing.md).
SLOW_FIXTURES = COARSE_FIXTURES | {"win", "fwin"}


def pytest_collection_modifyitems(config, items):
    coarse_files = set()
    for item in items:
        names = set(getattr(item, "fixturenames", ()))
        if SLOW_FIXTURES & names:
            item.add_marker(pytest.mark.slow)
        if COARSE_FIXTURES & names:
            coarse_files.add(item.path)
    # A whole file goes to one worker (its module fixtures, such as a GUI window, made once);
    # the files sharing the coarse mesh go together.
    for item in items:
        group = "coarse" if item.path in coarse_files else str(item.path.relative_to(ROOT))
        item.add_marker(pytest.mark.xdist_group(group))


@pytest.fixture(scope="session")
def coarse_prepared(asset):
    """``prepare(asset, COARSE)`` once for the session: Table 1's coarse grid and sea (the
    metric of any parameters is then cheap: ``coarse_prepared.metric(params)``)."""
    from meshviz.core.params import COARSE
    from meshviz.core.pipeline import prepare

    return prepare(asset, COARSE)


@pytest.fixture(scope="session")
def coarse_meshes(coarse_prepared):
    """Table 1's coarse run in process: MMG2D's mesh, then the same mesh after the flips and
    moves (:mod:`meshviz.core.meshing.optimise`), with the metric and the sea they were made for.

    Returns a namespace: ``prepared``, ``metric``, ``domain``, ``meshed`` (the MeshResult),
    ``mmg`` (MMG2D's mesh), ``optimised`` (after the flips and moves) and ``info`` (their
    counts). About 10 s on a quiet 2-core machine, once per session.
    """
    from types import SimpleNamespace

    from meshviz.core.meshing.mesher import iter_mesh
    from meshviz.core.meshing.optimise import iter_optimise
    from meshviz.core.params import COARSE
    from meshviz.core.progress import drain

    metric = coarse_prepared.metric(COARSE.metric)
    domain = coarse_prepared.domain(COARSE.metric)
    meshed = drain(iter_mesh(domain, metric, COARSE.mesher))
    optimised, info = drain(iter_optimise(meshed.mesh, metric, coarse_prepared.projector))
    return SimpleNamespace(prepared=coarse_prepared, metric=metric, domain=domain, meshed=meshed,
                           mmg=meshed.mesh, optimised=optimised, info=info)


@pytest.fixture(scope="session")
def coarse_job(tmp_path_factory):
    """``meshviz mesh --preset coarse`` run once for the whole session, as a user runs it.

    Returns (output directory, CompletedProcess, report dict). Shared by the CLI tests and the
    Table 1 reproduction, so the ~10 s job runs once.
    """
    from tests.machine import scaled

    out = tmp_path_factory.mktemp("coarse") / "out"  # does not exist yet: must be created
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    proc = subprocess.run(
        [sys.executable, "-m", "meshviz", "mesh", "--preset", "coarse", "--out", str(out)],
        capture_output=True, text=True, env=env, cwd=str(ROOT), timeout=scaled(600),
    )
    assert proc.returncode == 0, proc.stderr
    report = json.loads((out / "report.json").read_text(encoding="utf-8"))
    return out, proc, report
