"""TPXO in OTIS binary form: a grid file and a transport ("uv") file, or a Model_* control file.

Layout (OSU's OTIS/TMD; big-endian Fortran sequential records, each framed by its byte length
as a 4-byte integer before and after):

- grid file: record 1 = nx, ny (int32), y limits (2 float32, latitude), x limits (2 float32,
  longitude), dt (float32), nob (int32); record 2 = open-boundary indices (2·nob int32, or one
  int32 when nob = 0); record 3 = depth hz (ny, nx) float32, m; record 4 = mask mz (ny, nx) int32.
- transport file: record 1 = nx, ny, nc (int32), y and x limits (4 float32), nc names of 4
  characters; then one record per constituent of (ny, nx, 4) float32 = Re U, Im U, Re V, Im V.
  U, V are **volume transports in m²/s** (depth-integrated), complex ``|U| e^{-ig}``.

The limits are cell edges; elevations sit at cell centres, U on the west and V on the south face
of each cell (Arakawa C). A face's depth is the mean of the two cells it joins, and a face is wet
when both cells are: velocity = transport / face depth, then the two faces of a cell are
averaged to its centre.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...errors import ReadError
from .currents import TidalCurrents, faces_to_centres, lat_window, lon_window, runs


def _records(path: Path, count: int | None = None) -> list[tuple[int, int]]:
    """(data offset, byte length) of the first ``count`` Fortran records of ``path``."""
    size = path.stat().st_size
    out = []
    with path.open("rb") as fh:
        pos = 0
        while pos < size and (count is None or len(out) < count):
            fh.seek(pos)
            head = fh.read(4)
            if len(head) < 4:
                break
            n = int(np.frombuffer(head, ">i4")[0])
            if n < 0 or pos + 8 + n > size:
                raise ReadError(f"{path}: not an OTIS binary file (bad record length at byte {pos})")
            fh.seek(pos + 4 + n)
            tail = int(np.frombuffer(fh.read(4), ">i4")[0])
            if tail != n:
                raise ReadError(f"{path}: not an OTIS binary file (record markers {n} ≠ {tail})")
            out.append((pos + 4, n))
            pos += 8 + n
    return out


def is_otis(path: Path) -> bool:
    """Whether ``path`` starts with a well-framed big-endian Fortran record (an OTIS file)."""
    try:
        if not path.is_file() or path.stat().st_size < 40:
            return False
        with path.open("rb") as fh:
            n = int(np.frombuffer(fh.read(4), ">i4")[0])
            if not 0 < n < path.stat().st_size:
                return False
            fh.seek(4 + n)
            return int(np.frombuffer(fh.read(4), ">i4")[0]) == n
    except OSError:
        return False


def _header(path: Path) -> dict:
    (off, n), = _records(path, 1)
    raw = np.fromfile(path, np.uint8, count=n, offset=off).tobytes()
    kind = "grid" if n == 32 else "constituents"
    if kind == "grid":
        nx, ny = np.frombuffer(raw[:8], ">i4")
        ylim = np.frombuffer(raw[8:16], ">f4").astype(float)
        xlim = np.frombuffer(raw[16:24], ">f4").astype(float)
        names = []
    else:
        nx, ny, nc = np.frombuffer(raw[:12], ">i4")
        if n != 4 * (7 + nc):
            raise ReadError(f"{path}: not an OTIS grid or constituent file (header of {n} bytes)")
        ylim = np.frombuffer(raw[12:20], ">f4").astype(float)
        xlim = np.frombuffer(raw[20:28], ">f4").astype(float)
        names = [raw[28 + 4 * k: 32 + 4 * k].decode("ascii", "replace").strip().lower() for k in range(nc)]
    nx, ny = int(nx), int(ny)
    if nx < 2 or ny < 2 or not (xlim[1] > xlim[0] and ylim[1] > ylim[0]):
        raise ReadError(f"{path}: implausible OTIS header (nx={nx}, ny={ny}, x {xlim}, y {ylim})")
    if not (-90.0 <= ylim[0] and ylim[1] <= 90.0 and -360.0 <= xlim[0] and xlim[1] <= 720.0):
        raise ReadError(f"{path}: OTIS grid limits x {xlim}, y {ylim} are not degrees "
                        "(projected OTIS models, e.g. polar ones, are not supported)")
    return {"kind": kind, "nx": nx, "ny": ny, "xlim": xlim, "ylim": ylim, "names": names}


def _record_array(path: Path, rec: tuple[int, int], dtype: str, shape: tuple) -> np.ndarray:
    off, n = rec
    if n != np.dtype(dtype).itemsize * int(np.prod(shape)):
        raise ReadError(f"{path}: record of {n} bytes does not hold a {shape} {dtype} array")
    return np.memmap(path, dtype=dtype, mode="r", offset=off, shape=shape)


def kind_of(path: Path) -> str | None:
    """'grid', 'transport' or 'elevation' for an OTIS file, None for anything else."""
    if not is_otis(path):
        return None
    try:
        h = _header(path)
    except ReadError:
        return None
    if h["kind"] == "grid":
        return "grid"
    recs = _records(path, 2)
    if len(recs) < 2:
        return None
    per = recs[1][1] // (h["nx"] * h["ny"] * 4)
    return {4: "transport", 2: "elevation"}.get(per)


def find_files(path: Path) -> tuple[Path, Path] | None:
    """(grid file, transport file) from a Model_* control file, a transport file (its grid file
    beside it) or a directory holding both (or a DATA/ folder that does); None if not OTIS."""
    path = Path(path)
    if path.is_dir():
        for d in (path, path / "DATA"):
            if not d.is_dir():
                continue
            files = sorted(p for p in d.iterdir() if p.is_file())
            for p in files:
                if p.name.lower().startswith("model_"):
                    found = find_files(p)
                    if found:
                        return found
            grids = [p for p in files if kind_of(p) == "grid"]
            uvs = [p for p in files if kind_of(p) == "transport"]
            if grids and uvs:
                return grids[0], uvs[0]
        return None
    if not path.is_file():
        return None
    k = kind_of(path)
    if k == "transport":
        grids = [p for p in sorted(path.parent.iterdir()) if p.is_file() and kind_of(p) == "grid"]
        return (grids[0], path) if grids else None
    if k is None and path.stat().st_size < 10_000:  # a control file: h, uv, grid paths
        try:
            lines = [ln.strip() for ln in path.read_text(errors="replace").splitlines() if ln.strip()]
        except OSError:
            return None
        if len(lines) < 3:
            return None
        for base in (path.parent, path.parent.parent, Path.cwd()):
            uv, grid = base / lines[1], base / lines[2]
            if kind_of(uv) == "transport" and kind_of(grid) == "grid":
                return grid, uv
    return None


def detect(path: Path) -> bool:
    return find_files(path) is not None


def read(path: Path, constituent: str = "m2", bbox=None) -> TidalCurrents:
    """M2 (or ``constituent``) currents from OTIS binary files inside ``bbox`` (W, E, S, N)."""
    found = find_files(Path(path))
    if found is None:
        raise ReadError(f"{path}: no OTIS grid and transport (uv) files found")
    grid_path, uv_path = found
    g, h = _header(grid_path), _header(uv_path)
    nx, ny = g["nx"], g["ny"]
    if (h["nx"], h["ny"]) != (nx, ny):
        raise ReadError(f"{uv_path}: {h['nx']}×{h['ny']} nodes, but the grid {grid_path} has {nx}×{ny}")
    con = constituent.lower()
    if con not in h["names"]:
        raise ReadError(f"{uv_path}: no constituent {constituent!r} (has {', '.join(h['names'])})")
    grecs = _records(grid_path, 4)
    urecs = _records(uv_path, 2 + h["names"].index(con))
    hz = _record_array(grid_path, grecs[2], ">f4", (ny, nx))
    mz = _record_array(grid_path, grecs[3], ">i4", (ny, nx))
    uv = _record_array(uv_path, urecs[-1], ">f4", (ny, nx, 4))

    x0, x1 = g["xlim"]
    y0, y1 = g["ylim"]
    dx, dy = (x1 - x0) / nx, (y1 - y0) / ny
    lon = x0 + dx * (np.arange(nx) + 0.5)
    lat = y0 + dy * (np.arange(ny) + 0.5)
    periodic = abs(nx * dx - 360.0) < 0.5 * dx
    ii, lon_w = lon_window(lon, bbox)
    jj = lat_window(lat, bbox)
    # One extra cell west (for the west faces' depth) and south, then dropped again.
    ii_ext = np.concatenate([[(ii[0] - 1) % nx], ii])
    jj_ext = np.concatenate([[max(jj[0] - 1, 0)], jj])  # row 0 repeats itself at the edge

    def window(a):
        rows = a[jj_ext]
        return np.concatenate([np.asarray(rows[:, s]) for s in runs(ii_ext)], axis=1).astype(float)

    hz_w = window(hz)
    wet = (window(mz) > 0) & (hz_w > 0)
    if not periodic and ii[0] == 0:
        hz_w[:, 0], wet[:, 0] = hz_w[:, 1], wet[:, 1]  # no cell west of the first: repeat it
    if jj[0] == 0:
        hz_w[0], wet[0] = hz_w[1], wet[1]
    re_u, im_u, re_v, im_v = (window(uv[..., k]) for k in range(4))
    U, V = re_u + 1j * im_u, re_v + 1j * im_v
    # u face (j, i) joins cells (j, i−1) and (j, i); v face (j, i) joins (j−1, i) and (j, i).
    hu, mu = 0.5 * (hz_w[:, :-1] + hz_w[:, 1:]), wet[:, :-1] & wet[:, 1:]
    hv, mv = 0.5 * (hz_w[:-1] + hz_w[1:]), wet[:-1] & wet[1:]
    u_face = np.where(mu, U[:, 1:] / np.where(mu, hu, 1.0), 0)[1:]
    v_face = np.where(mv, V[1:] / np.where(mv, hv, 1.0), 0)[:, 1:]
    # A cell's east (north) face is the next cell's west (south) face; the window's last column
    # (row) has only its west (south) face, which is inside the read margin anyway.
    u_c, ok_u = faces_to_centres(u_face, mu[1:], axis=1)
    v_c, ok_v = faces_to_centres(v_face, mv[:, 1:], axis=0)
    valid = ok_u & ok_v & wet[1:, 1:]
    return TidalCurrents(lon_w, lat[jj], np.where(valid, u_c, 0), np.where(valid, v_c, 0), valid,
                         con, "tpxo-otis", f"{grid_path}, {uv_path}",
                         "transport (m^2/s) / model depth at the C-grid faces")
