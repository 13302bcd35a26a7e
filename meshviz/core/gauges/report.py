"""The run report (``report.json`` of ``meshviz mesh``), as a plain JSON-serialisable dict.

:func:`build_report` is pure: it reads a :class:`~meshviz.core.pipeline.RunResult` (and a
:class:`ReportContext`: how the run was asked for, what it wrote) and returns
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
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..mesh import COAST, OPEN
from ..params import PRESETS, TABLE1
from . import cfl, orthogonality

#: Version of the report layout; bump when a key changes meaning.
REPORT_VERSION = 2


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
                      context: ReportContext | None = None) -> dict | None:
    """Table 1's column for ``preset`` beside our figures, with relative differences (ours − paper) / paper.

    The comparison is Table 1's only for Table 1's run: the preset's parameters unchanged, on
    the bundled ETOPO-5 asset, over its whole grid, with its own 0 m coastline (no coastline
    or domain file), as ``context`` says the run was asked for (default: all of that). Otherwise
    ``comparable`` is False and ``not_comparable_because`` says why (the rows stay in the
    report for the record; the CLI does not print them). β and γ are the means against the
    paper's metric (``gauges["paper"]``).
    """
    if preset not in TABLE1:
        return None
    c = context or ReportContext()
    whole_grid = c.requested_bbox is None
    domain = None if c.domain_file is None else c.domain_file.get("file")
    paper = TABLE1[preset]
    rows: dict[str, dict] = {}
    for key in ("vertices", "elements", "edges"):
        rows[key] = {"paper": paper[key], "ours": counts[key], "rel_diff": _rel(counts[key], paper[key])}
    for key in ("beta", "gamma"):
        ours = gauges["paper"][key]["mean"]
        rows[key] = {"paper": paper[key], "ours": ours, "rel_diff": _rel(ours, paper[key])}
    unchanged = params.to_dict() == PRESETS[preset].to_dict()
    because = [why for ok, why in ((unchanged, "parameters differ from the preset"),
                                   (c.bundled, "bathymetry is not the bundled ETOPO-5 asset"),
                                   (whole_grid, "a sub-region (--bbox) was meshed"),
                                   (c.coastline is None, "the coastline comes from a file"),
                                   (domain is None, "the domain comes from a file"))
               if not ok]
    return {
        "preset": preset,
        "whole_grid": whole_grid,
        "bundled_asset": c.bundled,
        "parameters_match_preset": unchanged,
        "comparable": not because,
        "not_comparable_because": because,
        "rows": rows,
    }


def _boundary(result, params) -> dict:
    """The coastline's fit to the 0 m isobath: of the finished mesh when MMG2D moved the coast
    (``coast_fit``), else of the first discretisation (which the mesh keeps exactly)."""
    fit = result.meshed.coast_fit
    first = float(result.meshed.boundary.max_deviation)
    dev = first if fit is None else float(fit["max_deviation"])
    return {
        "max_deviation": dev,
        "hausdorff": float(params.mesher.hausdorff),
        # the measure counts a vertex off the isobath by its distance (isobath.bound_ratio)
        "within_bound": bool(dev <= params.mesher.hausdorff + 1e-12),
        "first_discretisation_max_deviation": first,
        "discrete_boundary_edges": int(len(result.meshed.boundary.edges)),
        "coast_fit": fit,
    }


def _timestep(result) -> dict | None:
    """With ``--min-dt``: the floor's :meth:`~meshviz.core.metric.timestep.TimestepMetric.raised`
    over the sea, and the share of the mesh's elements whose centroid lies where it raised the
    metric; None without."""
    mm = result.mesher_metric
    if not hasattr(mm, "raised"):
        return None
    p = result.params.metric
    prepared = result.prepared
    out = mm.raised(prepared.sea_mask & (prepared.grid.depth > 0), p.s, p.depth_min)
    mesh = result.mesh
    c = mesh.points[mesh.triangles].mean(axis=1)
    asked, floored = mm.base.at(c).h_perp, mm.at(c).h_perp
    out["element_share"] = float((floored > asked).mean()) if len(c) else 0.0
    return out


def _sources(result) -> list[dict]:
    from ..inputs.mosaic import sources_table  # scipy.spatial and the readers: only when reporting

    return sources_table(result)


@dataclass(frozen=True)
class ReportContext:
    """What a report says beyond the :class:`~meshviz.core.pipeline.RunResult`: how the run was
    asked for and what was written (the CLI's; the explorer's report has none of it).

    Attributes
    ----------
    argv : tuple of str or None
        The command line (without the program name); None when not run from the CLI.
    paths : mapping of str to path, or None
        Output files by kind, e.g. ``{"nc": ..., "msh": ..., "vtu": ..., "report": ...}``.
    preset : str or None
        Preset the parameters started from (Table 1 column to compare with). None: the preset
        the parameters equal exactly, if any.
    requested_bbox : (W, E, S, N) or None
        The bbox asked for, degrees (None = the whole file); ``input.bbox`` is the grid's
        actual extent.
    seconds : mapping or None
        Extra timings (e.g. the CLI's load and write times), merged into ``timings``.
    bundled : bool
        Whether the bathymetry is the bundled ETOPO-5 asset (Table 1's input).
    coastline : str or None
        The coastline file that cut the sea, if any.
    dt : float or None
        A model time step to check against the mesh's Courant limit, seconds (``cfl.at_dt``).
    segments : list of dict or None
        :func:`meshviz.core.geo.segments.segment_table` of the labelled mesh: the boundary's
        node strings as the model formats write them.
    model_depths : mapping or None
        What ``--min-output-depth`` did to the model formats' depths (nodes raised, ...).
    domain_file : mapping or None
        The ``--domain`` file: its tags, and the nodes whose depth was floored.
    coastline_gaps : sequence of :class:`~meshviz.core.inputs.coastline.Gap` or None
        The coastline file's line ends inside the bbox and how each was closed.

    Raises
    ------
    ParameterError
        ``requested_bbox`` not four numbers, or ``dt`` not a time > 0.
    """

    argv: tuple[str, ...] | None = None
    paths: Mapping[str, Any] | None = None
    preset: str | None = None
    requested_bbox: tuple[float, float, float, float] | None = None
    seconds: Mapping[str, Any] | None = None
    bundled: bool = True
    coastline: str | None = None
    dt: float | None = None
    segments: list | None = None
    model_depths: Mapping[str, Any] | None = None
    domain_file: Mapping[str, Any] | None = None
    coastline_gaps: Sequence | None = None

    def __post_init__(self) -> None:
        if self.argv is not None:
            object.__setattr__(self, "argv", tuple(str(a) for a in self.argv))
        if self.requested_bbox is not None:
            box = tuple(float(v) for v in self.requested_bbox)
            if len(box) != 4:
                raise ParameterError(f"requested_bbox must be W E S N, got {self.requested_bbox!r}")
            object.__setattr__(self, "requested_bbox", box)
        if self.dt is not None and not (0 < self.dt < math.inf):
            raise ParameterError(f"dt must be a time > 0 s, got {self.dt!r}")


def build_report(result, context: ReportContext | None = None) -> dict:
    """The report of one finished run.

    Parameters
    ----------
    result : RunResult
        From :func:`~meshviz.core.pipeline.iter_run` / :func:`~meshviz.core.pipeline.run`.
    context : ReportContext, optional
        How the run was asked for and what it wrote (default: nothing known, as in the
        explorer).

    Returns
    -------
    dict
        Top-level keys: ``report_version``, ``versions``, ``command``, ``parameters``, ``input``,
        ``counts``, ``gauges`` (``paper``: :meth:`QualityReport.summary` against the paper's
        metric; ``mesher``: the same against the metric MMG2D was handed, or None when that is the
        paper's), ``anisotropy`` (realised h⊥ and r on the named regions' slopes, beside the
        metric's), ``hydrostatic`` (eq. 4 and rx0), ``table1``, ``boundary``, ``passes``,
        ``timings``, ``files``; ``segments`` (every node string: name, label, kind, nodes,
        length_km) and ``open_segments`` (per open label: strings, nodes, length_km) when
        the context has ``segments``; ``model_depths``; ``domain``; ``input.coastline_gaps``.
    """
    c = context or ReportContext()
    params = result.params
    preset = c.preset if c.preset is not None else matching_preset(params)
    counts = _counts(result)
    # the headline is against the paper's metric; "mesher" only when MMG2D was handed another
    gauges = {"paper": result.quality.summary(),
              "mesher": None if result.quality_mesher is None else result.quality_mesher.summary()}
    report = {
        "report_version": REPORT_VERSION,
        "versions": versions(),
        "command": _command(c.argv),
        "parameters": params.to_dict(),
        "preset": preset,
        "input": _input(result, c),
        "counts": counts,
        "gauges": gauges,
        **_measures(result, c.dt),
        "table1": table1_comparison(preset, counts, gauges, params, c),
        "boundary": _boundary(result, params),
        **_meshing(result),
        "timings": {**result.seconds, **(dict(c.seconds) if c.seconds else {})},
        "files": {} if c.paths is None else {k: str(v) for k, v in c.paths.items()},
        # section 5: what the tidal file gave (None without --tides)
        "tides": (result.mesher_metric.summary(result.prepared.sea_mask)
                  if hasattr(result.mesher_metric, "tides") else None),
        "segments": c.segments,
        "open_segments": None if c.segments is None else open_segments(c.segments),
        "model_depths": None if c.model_depths is None else dict(c.model_depths),
        "domain": None if c.domain_file is None else dict(c.domain_file),
    }
    return plain(report)


def _command(argv) -> dict | None:
    """The command line as given and as one shell line, and the Python that ran it."""
    if argv is None:
        return None
    return {"argv": list(argv), "line": shlex.join(["meshviz", *argv]), "python": sys.executable}


def _counts(result) -> dict:
    """Vertices, elements, edges, the boundary's edges, the sea's islands and water bodies, the
    predicted size and section 4's uniform grid."""
    mesh, domain, params = result.mesh, result.domain, result.params
    tags = np.asarray(mesh.boundary_tags)
    sea_area_km2 = float(domain.area) / 1e6
    h_min_km = params.metric.h_min / 1e3
    return {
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
        # Section 4: a uniform grid of h_min squares over the sea (the paper's 12.4 M for fine).
        "uniform_grid_squares": int(round(sea_area_km2 / h_min_km**2)),
        "uniform_grid_h_km": h_min_km,
    }


def _input(result, c: ReportContext) -> dict:
    """The bathymetry read (file, variable, bbox, grids), the CRS, the sources and the
    coastline file's gaps."""
    bathy, grid, crs = result.prepared.bathymetry, result.prepared.grid, result.mesh.crs
    return {
        "bathymetry": bathy.source,
        "variable": bathy.variable,
        "coastline": c.coastline,
        "bbox_requested": None if c.requested_bbox is None else list(c.requested_bbox),
        "bbox": list(bathy.bbox),
        "grid_shape": list(bathy.shape),
        "grid_spacing_deg": [float((bathy.lon[-1] - bathy.lon[0]) / (bathy.shape[1] - 1)),
                             float((bathy.lat[-1] - bathy.lat[0]) / (bathy.shape[0] - 1))],
        "crs": crs.name,
        "crs_epsg": crs.to_epsg(),
        "projected_grid_shape": list(grid.shape),
        "projected_grid_spacing_m": [float(grid.dx), float(grid.dy)],
        # each bathymetry, its resolution and the sea area it supplied (meshviz.core.inputs.mosaic)
        "sources": _sources(result),
        "coastline_gaps": None if c.coastline_gaps is None else [
            {"at": list(g.start), "to": list(g.end), "km": g.km, "how": g.how}
            for g in c.coastline_gaps],
    }


def _measures(result, dt: float | None) -> dict:
    """The mesh measured beyond β and γ: anisotropy on the slopes, eq. 4, the time step,
    orthogonality and the --min-dt floor."""
    mesh = result.mesh
    return {
        "anisotropy": result.anisotropy,
        "hydrostatic": result.hydrostatic,
        "cfl": cfl.for_run(result, dt),
        # what a circumcentre-based model needs (D-Flow FM's orthogonality, obtuse triangles)
        "orthogonality": orthogonality.summary(mesh.points, mesh.triangles),
        # --min-dt: where and how much the metric MMG2D was handed was raised, None without
        "timestep": _timestep(result),
    }


def _meshing(result) -> dict:
    """How the mesh was made: the MMG2D passes, the optimiser, the tiles and their seams."""
    return {
        "passes": list(result.meshed.passes),
        # flips and vertex moves after MMG2D (meshviz.core.meshing.optimise), None when switched off
        "optimised": result.meshed.optimised,
        "tiles": list(getattr(result.meshed, "tiles", [])),
        "tiling": dict(getattr(result.meshed, "tiling", {})),
        "seams": getattr(result, "seams", None) or {},
    }


def open_segments(segments: list) -> list[dict]:
    """Per open label, in the order of the strings: ``name``, ``label``, ``strings``,
    ``nodes`` (summed over its strings), ``length_km``."""
    out: dict[int, dict] = {}
    for row in segments:
        if row["kind"] != "open":
            continue
        seg = out.setdefault(row["label"], {"name": row["segment"], "label": row["label"],
                                            "strings": 0, "nodes": 0, "length_km": 0.0})
        seg["strings"] += 1
        seg["nodes"] += row["nodes"]
        seg["length_km"] += row["length_km"]
    return list(out.values())
