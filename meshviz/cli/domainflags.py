"""``meshviz mesh --domain FILE``: the sea drawn in a file, its boundary tagged piece by piece.

The domain file is checked before anything is loaded, read before the bathymetry (whose bbox
it gives when ``--bbox`` is not), and must be covered by the bathymetry. Inside it, where the
bathymetry has land or no data, the depth is floored at ``depth_min``
(:meth:`meshviz.core.inputs.domainfile.DomainFile.floored`).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from meshviz.core.errors import ParameterError

from .common import list_type


def tag_list(text: str) -> list[int]:
    """``--open-tags 100,101`` → [100, 101]."""
    out = []
    for t in list_type(text):
        try:
            v = float(t)
        except ValueError:
            v = float("nan")
        if not (v == v and v.is_integer() and v > 0):
            raise argparse.ArgumentTypeError(f"expected positive integer tags, got {t!r}")
        out.append(int(v))
    if not out:
        raise argparse.ArgumentTypeError(f"expected a list of tags, got {text!r}")
    return out


def add_arguments(m) -> None:
    g = m.add_argument_group("domain from a file (instead of the bathymetry's 0 m isobath)")
    g.add_argument("--domain", metavar="FILE", default=None,
                   help="closed loops that bound the sea (polygons, or lines joined end to "
                        "end; Shapefile, GeoPackage, GeoJSON, ... in lon/lat): the largest is "
                        "the sea, the others its islands; the default --bbox is its extent")
    g.add_argument("--tag-field", dest="tag_field", metavar="NAME", default=None,
                   help="the integer attribute of --domain that tags each piece of boundary; "
                        "the tag becomes the label of its edges in every format (default: "
                        "none, every piece is coast, tag 1)")
    g.add_argument("--open-tags", dest="open_tags", type=tag_list, metavar="LIST", default=None,
                   help="comma-separated tags of --tag-field that are open sea (fort.14 / gr3 "
                        "open boundaries, one per tagged piece); the others are coast "
                        "(default: none)")
    g.add_argument("--domain-snap", dest="domain_snap", type=float, metavar="KM", default=None,
                   help="line ends of --domain closer than KM to another line's end are joined "
                        "(a GIS's snapping tolerance leaves such gaps), with a warning listing "
                        "where; wider gaps are refused, naming them, km (default: one cell of "
                        "the bathymetry grid)")


def check(args, coastline_path) -> Path | None:
    """The ``--domain`` file, checked before anything is loaded, with its companion flags."""
    from meshviz.core.inputs.vectorfile import check_vector_path

    if args.domain is None:
        if args.tag_field is not None or args.open_tags or args.domain_snap is not None:
            raise ParameterError("--tag-field, --open-tags and --domain-snap go with --domain FILE")
        return None
    if coastline_path is not None:
        raise ParameterError("--domain and --coastline cannot be combined: the domain file's "
                             "coast is the coast")
    if args.open_tags and args.tag_field is None:
        raise ParameterError("--open-tags needs --tag-field NAME: the attribute the tags are in")
    return check_vector_path(args.domain, "domain")


def load(args, path: Path, bathymetry=None):
    """The domain file, its line ends joined within ``--domain-snap`` (default: one cell of
    ``bathymetry``'s grid, found from its coordinates alone)."""
    from meshviz.core.inputs.domainfile import load_domain

    return load_domain(path, tag_field=args.tag_field, open_tags=args.open_tags or (),
                       region=args.bbox, snap_km=args.domain_snap,
                       cell=None if args.domain_snap is not None else grid_cell(bathymetry))


def grid_cell(path):
    """(dlon, dlat) degrees between the nodes of the lon/lat grid at ``path`` (its coordinates
    only are read), or None for a grid in a projected CRS (its spacing is in metres)."""
    if path is None:
        return None
    import numpy as np

    from meshviz.core.inputs.bathymetry import peek
    from meshviz.core.inputs.survey import is_projected

    if is_projected(path):
        return None
    w = peek(path)
    return (float(np.median(np.diff(w.lon))), float(np.median(np.diff(w.lat))))


def bathymetry_for(domain, args, load_bathymetry):
    """The bathymetry over ``--bbox``, or over the domain's extent and one grid cell around
    it; BathymetryError (saying where) if it does not cover the domain."""
    if args.bbox is not None:
        bathy = load_bathymetry(args.bbox)
    else:
        import warnings

        from meshviz.core.errors import MeshvizWarning

        w, e, s, n = domain.bbox
        with warnings.catch_warnings():  # a probe for the spacing: the second read warns
            warnings.simplefilter("ignore", MeshvizWarning)
            bathy = load_bathymetry((w, e, s, n))
        # the nodes inside the extent stop short of it: widen by one cell (known only now)
        dx = float(abs(bathy.lon[1] - bathy.lon[0]))
        dy = float(abs(bathy.lat[1] - bathy.lat[0]))
        wider = (w - 1.01 * dx, e + 1.01 * dx, max(s - 1.01 * dy, -90.0), min(n + 1.01 * dy, 90.0))
        bathy = load_bathymetry(wider)
    domain.check_covered(bathy)
    return bathy


def dry_nodes(bathy, lonlat) -> int:
    """Mesh nodes (``lonlat`` (n, 2) degrees) where ``bathy`` (as read, before the floor) has
    land or no data, bilinearly: the nodes whose depth the floor gave."""
    import numpy as np
    from scipy.interpolate import RegularGridInterpolator

    f = RegularGridInterpolator((bathy.lat, bathy.lon), bathy.elevation, bounds_error=False,
                                fill_value=np.nan)
    z = f(np.column_stack([lonlat[:, 1], lonlat[:, 0]]))
    return int(np.count_nonzero(~(z < 0)))
