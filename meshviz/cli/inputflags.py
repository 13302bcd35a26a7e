"""The input flags ``meshviz mesh`` and ``gui`` share: the preset, the bathymetry files and their
blend, the region and the CRS."""

from __future__ import annotations

from meshviz.core.params import PRESETS

from .common import km_type


def add_source_arguments(parser, bathymetry_help: str) -> None:
    """``--preset``, ``--bathymetry`` (its help given: what each command reads differs),
    ``--blend``, ``--bbox`` and ``--crs``, in this order."""
    parser.add_argument("--preset", choices=sorted(PRESETS), default=None,
                        help="Table 1 column to start from (default: the 'preset' key of --params, "
                             "else coarse)")
    parser.add_argument("--bathymetry", metavar="FILE", action="append", default=None,
                        help=bathymetry_help)
    parser.add_argument("--blend", type=km_type, metavar="KM", default=None,
                        help="width of the band over which a later --bathymetry fades in from its "
                             "edge, km; 0 = a hard switch (default: 3 cells of the coarser grid)")
    parser.add_argument("--bbox", nargs=4, type=float, metavar=("W", "E", "S", "N"), default=None,
                        help="region in degrees: west east south north (default: the whole grid)")
    parser.add_argument("--crs", default=None,
                        help="projected CRS in metres, e.g. EPSG:32630 (default: UTM zone of the "
                             "bbox centre)")
