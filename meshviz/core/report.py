"""The run report (``report.json`` of ``meshviz mesh``), as a plain JSON-serialisable dict.

:func:`build_report` is pure: it reads a :class:`~meshviz.core.pipeline.RunResult` and returns
nested dicts / lists of ``str``, ``int``, ``float``, ``bool`` and ``None`` only (no numpy types;
NaN and ±inf become ``None`` so the output is strict JSON). The CLI writes it and the GUI can
show the same figures.

Units: lengths in metres unless the key says ``_km``; areas in km² where the key says ``_km2``;
times in seconds.
"""

from __future__ import annotations

import math
import platform
import shlex
import sys
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .mesh import COAST, OPEN
from .params import PRESETS, TABLE1

#: Version of the report layout; bump when a key changes meaning.
REPORT_VERSION = 1


def meshviz_version() -> str:
    """meshviz's version: ``meshviz.__version__``, else the installed distribution's, else "unknown"."""
    try:
        import meshviz

        v = getattr(meshviz, "__version__", None)
        if v:
            return str(v)
    except ImportError:  # pragma: no cover
        pass
    try:
        from importlib.metadata import PackageNotFoundError, version

        return version("meshviz")
    except (ImportError, PackageNotFoundError):
        return "unknown"


def versions() -> dict[str, str | None]:
    """Versions of meshviz, Python and the libraries whose behaviour shapes the mesh."""
    out: dict[str, str | None] = {
        "meshviz": meshviz_version(),
        "python": platform.python_version(),
        "numpy": np.__version__,
    }
    try:
        import mmgpy

        out["mmgpy"] = str(getattr(mmgpy, "__version__", None))
        mmg = getattr(mmgpy, "MMG_VERSION", None)
        out["mmg"] = None if mmg is None else str(mmg)
    except ImportError:  # pragma: no cover - the mesher needs it
        out["mmgpy"] = out["mmg"] = None
    try:
        import pyproj

        out["pyproj"] = pyproj.__version__
    except ImportError:  # pragma: no cover
        out["pyproj"] = None
    return out


def plain(obj: Any) -> Any:
    """``obj`` with numpy scalars/arrays, tuples and Paths turned into JSON types; NaN/inf → None."""
    if isinstance(obj, Mapping):
        return {str(k): plain(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return plain(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        f = float(obj)
        return f if math.isfinite(f) else None
    if obj is None or isinstance(obj, str):
        return obj
    if isinstance(obj, (list, tuple)):
        return [plain(v) for v in obj]
    return str(obj)  # Path, CRS, ... : their text form


def matching_preset(params) -> str | None:
    """Name of the preset equal to ``params`` (all sections), or None."""
    d = params.to_dict()
    for name, preset in PRESETS.items():
        if preset.to_dict() == d:
            return name
    return None


def _rel(ours: float | None, paper: float) -> float | None:
    if ours is None or not math.isfinite(ours) or paper == 0:
        return None
    return (ours - paper) / paper


def table1_comparison(preset: str | None, counts: dict, gauges: dict, params,
                      whole_grid: bool = True) -> dict | None:
    """Table 1's column for ``preset`` beside our figures, with relative differences (ours − paper) / paper.

    The counts are comparable only for the paper's domain (``whole_grid`` of the bundled asset,
    ``parameters_match_preset``); the gauges are comparable for any region.
    """
    if preset not in TABLE1:
        return None
    paper = TABLE1[preset]
    rows: dict[str, dict] = {}
    for key in ("vertices", "elements", "edges"):
        rows[key] = {"paper": paper[key], "ours": counts[key], "rel_diff": _rel(counts[key], paper[key])}
    for key in ("beta", "gamma"):
        ours = gauges["mesher"][key]["mean"]
        raw = gauges["raw"][key]["mean"]
        rows[key] = {"paper": paper[key], "ours": ours, "rel_diff": _rel(ours, paper[key]),
                     "ours_raw": raw, "rel_diff_raw": _rel(raw, paper[key])}
    return {
        "preset": preset,
        "whole_grid": whole_grid,
        "parameters_match_preset": params.to_dict() == PRESETS[preset].to_dict(),
        "rows": rows,
    }


def build_report(
    result,
    argv: Sequence[str] | None,
    paths: Mapping[str, Any] | None,
    *,
    preset: str | None = None,
    requested_bbox: Sequence[float] | None = None,
    seconds: Mapping[str, Any] | None = None,
) -> dict:
    """The report of one finished run.

    Parameters
    ----------
    result : RunResult
        From :func:`~meshviz.core.pipeline.iter_run` / :func:`~meshviz.core.pipeline.run`.
    argv : sequence of str or None
        The command line (without the program name); None when not run from the CLI.
    paths : mapping of str to path, or None
        Output files by kind, e.g. ``{"nc": ..., "msh": ..., "vtu": ..., "report": ...}``.
    preset : str, optional
        Preset the parameters started from (Table 1 column to compare with). Default: the preset
        the parameters equal exactly, if any.
    requested_bbox : (W, E, S, N), optional
        The bbox asked for (None = the whole file); ``input.bbox`` is the grid's actual extent.
    seconds : mapping, optional
        Extra timings (e.g. the CLI's load and write times), merged into ``timings``.

    Returns
    -------
    dict
        Top-level keys: ``report_version``, ``versions``, ``command``, ``parameters``, ``input``,
        ``counts``, ``gauges`` (``mesher``, ``raw``: :meth:`QualityReport.summary`),
        ``table1``, ``boundary``, ``passes``, ``timings``, ``files``.
    """
    params = result.params
    mesh = result.mesh
    domain = result.domain
    prepared = result.prepared
    bathy = prepared.bathymetry
    grid = prepared.grid
    crs = mesh.crs
    preset = preset if preset is not None else matching_preset(params)

    tags = np.asarray(mesh.boundary_tags)
    sea_area_km2 = float(domain.area) / 1e6
    h_min_km = params.metric.h_min / 1e3
    counts = {
        "vertices": mesh.n_vertices,
        "elements": mesh.n_elements,
        "edges": int(len(result.quality.edges)),
        "boundary_edges": int(tags.size),
        "boundary_edges_coast": int((tags == COAST).sum()),
        "boundary_edges_open": int((tags == OPEN).sum()),
        "islands_kept": len(domain.islands),
        "islands_dropped": int(domain.dropped_islands),
        "island_min_area_km2": float(domain.min_island_area) / 1e6,
        "water_bodies_dropped": int(domain.dropped_bodies),
        "water_bodies_dropped_area_km2": float(domain.dropped_bodies_area) / 1e6,
        "sea_area_km2": sea_area_km2,
        "predicted_elements": int(result.predicted_elements),
        "predicted_vs_actual": (mesh.n_elements / result.predicted_elements
                                if result.predicted_elements else None),
        # Section 4: a uniform grid of h_min squares over the sea (12.4 M for the fine case).
        "uniform_grid_squares": int(round(sea_area_km2 / h_min_km**2)),
        "uniform_grid_h_km": h_min_km,
    }
    gauges = {"mesher": result.quality.summary(), "raw": result.quality_raw.summary()}
    report = {
        "report_version": REPORT_VERSION,
        "versions": versions(),
        "command": None if argv is None else {
            "argv": list(argv),
            "line": shlex.join(["meshviz", *argv]),
            "python": sys.executable,
        },
        "parameters": params.to_dict(),
        "preset": preset,
        "input": {
            "bathymetry": bathy.source,
            "variable": bathy.variable,
            "bbox_requested": None if requested_bbox is None else [float(v) for v in requested_bbox],
            "bbox": list(bathy.bbox),
            "grid_shape": list(bathy.shape),
            "grid_spacing_deg": [float((bathy.lon[-1] - bathy.lon[0]) / (bathy.shape[1] - 1)),
                                 float((bathy.lat[-1] - bathy.lat[0]) / (bathy.shape[0] - 1))],
            "crs": crs.name,
            "crs_epsg": crs.to_epsg(),
            "projected_grid_shape": list(grid.shape),
            "projected_grid_spacing_m": [float(grid.dx), float(grid.dy)],
        },
        "counts": counts,
        "gauges": gauges,
        "table1": table1_comparison(preset, counts, gauges, params, requested_bbox is None),
        "boundary": {
            "max_deviation": float(result.meshed.boundary.max_deviation),
            "hausdorff": float(params.mesher.hausdorff),
            "within_bound": bool(result.meshed.boundary.max_deviation <= params.mesher.hausdorff + 1e-12),
            "discrete_boundary_edges": int(len(result.meshed.boundary.edges)),
        },
        "passes": list(result.meshed.passes),
        "tiles": list(getattr(result.meshed, "tiles", [])),
        "tiling": dict(getattr(result.meshed, "tiling", {})),
        "seams": getattr(result, "seams", None) or {},
        "timings": {**result.seconds, **(dict(seconds) if seconds else {})},
        "files": {} if paths is None else {k: str(v) for k, v in paths.items()},
    }
    return plain(report)
