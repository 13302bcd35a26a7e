"""Boundary segments: the open boundary cut into pieces a modeller can force separately.

The mesher knows two kinds of boundary edge, coast and open (:data:`~meshviz.core.mesh.COAST`,
:data:`~meshviz.core.mesh.OPEN`). A model wants more: the tide forced on the western open
boundary, a river flux on another. :func:`label_boundary` gives every boundary edge of a
finished mesh a **label**, the segment it belongs to:

- by default, each open edge the side of the bbox it lies on: ``open-west`` (label 11),
  ``open-south`` (12), ``open-east`` (13), ``open-north`` (14), counter-clockwise from the
  west; every coast edge ``coast`` (1);
- with a domain file (:mod:`meshviz.core.inputs.domainfile`), the tag of the file's piece of boundary
  the edge lies on (``open-100``, ``coast-1``, ...).

An edge is matched to the piece of source boundary nearest its middle, among pieces of its own
kind: open edges lie exactly on the source boundary (they are never moved), coast edges within
the Hausdorff bound of it. An edge cutting a corner of the bbox goes to the side its middle is
nearer.

The labels travel with the mesh (:attr:`Mesh.boundary_labels`, :attr:`Mesh.label_names`) into
every format (:mod:`meshviz.core.io`); :func:`segment_table` lists the segments as the model
formats write them, with their node counts and lengths.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pyproj
import shapely

from ..mesh import COAST, OPEN, TAG_NAMES, Mesh

__all__ = ["SIDES", "SIDE_LABELS", "COAST_LABEL", "TaggedBoundary", "label_boundary",
           "nearest_labels", "segment_table", "side_labels"]

#: The sides of a bbox, counter-clockwise from the west (the walk with the water on the left).
SIDES = ("west", "south", "east", "north")
#: Label of the open segment on each side.
SIDE_LABELS = {side: 11 + k for k, side in enumerate(SIDES)}
#: Label of the coast when segments come from the bbox.
COAST_LABEL = COAST


@dataclass(frozen=True, eq=False)
class TaggedBoundary:
    """A domain's boundary as tagged pieces: where edge labels come from.

    Attributes
    ----------
    lines : (q,) object array of shapely LineString
        The pieces, in projected metres (the mesh's CRS).
    labels : (q,) int64
        Each piece's tag.
    kinds : (q,) int8
        COAST or OPEN for each piece.
    names : dict of int to str
        The name of each tag.
    """

    lines: np.ndarray
    labels: np.ndarray
    kinds: np.ndarray
    names: dict


def nearest_labels(tagged: TaggedBoundary, points: np.ndarray, kinds: np.ndarray) -> np.ndarray:
    """The label of the tagged piece nearest each point (n, 2) projected metres, among the
    pieces of that point's kind (``kinds`` (n,) COAST / OPEN; any piece when none is of it)."""
    labels = np.zeros(len(points), np.int64)
    for kind in np.unique(kinds):
        sel = np.flatnonzero(kinds == kind)
        pieces = np.flatnonzero(tagged.kinds == kind)
        if not len(pieces):
            pieces = np.arange(len(tagged.lines))
        _, k = shapely.STRtree(tagged.lines[pieces]).query_nearest(shapely.points(points[sel]),
                                                                    all_matches=False)
        labels[sel] = tagged.labels[pieces[k]]
    return labels


def side_of(lonlat: np.ndarray, bbox, sides=(True, True, True, True)) -> np.ndarray:
    """Index into :data:`SIDES` of the bbox side nearest each point (n, 2) lon/lat degrees;
    east–west distances scaled by cos(lat); only the ``sides`` (W, E, S, N) that exist."""
    w, e, s, n = bbox
    lon, lat = lonlat[:, 0], lonlat[:, 1]
    c = np.cos(np.radians(lat))
    d = np.stack([np.abs(lon - w) * c, np.abs(lat - s), np.abs(lon - e) * c, np.abs(lat - n)])
    west, east, south, north = sides
    d[~np.array([west, south, east, north])] = np.inf
    return np.argmin(d, axis=0)


def side_labels(rings, bbox, sides, projector) -> TaggedBoundary:
    """The boundary of ``rings`` (:class:`~meshviz.core.geo.sea.Ring`, in order) as tagged
    pieces, one per segment: open segments labelled by the bbox side (of ``sides``, W E S N)
    nearest their middle (in the plane of ``projector``: a pole has no longitude to average),
    coast segments :data:`COAST_LABEL`. What a polar domain, whose sides are not all there,
    labels its edges by."""
    pieces, labels, kinds = [], [], []
    for r in rings:
        nxt = np.roll(r.xy, -1, axis=0)
        pieces.extend(shapely.linestrings(np.stack([r.xy, nxt], axis=1)))
        mid = np.column_stack(projector.inverse(*(0.5 * (r.xy + nxt)).T))
        side = np.array([SIDE_LABELS[s] for s in SIDES])[side_of(mid, bbox, sides)]
        labels.append(np.where(r.tags == OPEN, side, COAST_LABEL))
        kinds.append(r.tags)
    labels, kinds = np.concatenate(labels).astype(np.int64), np.concatenate(kinds)
    names = {COAST_LABEL: TAG_NAMES[COAST]} if (kinds == COAST).any() else {}
    names.update({SIDE_LABELS[s]: f"open-{s}" for s in SIDES if (labels == SIDE_LABELS[s]).any()})
    return TaggedBoundary(np.asarray(pieces, dtype=object), labels, kinds, names)


def label_boundary(mesh: Mesh, domain, bbox) -> Mesh:
    """``mesh`` with :attr:`~Mesh.boundary_labels` and :attr:`~Mesh.label_names` set.

    Parameters
    ----------
    mesh : Mesh
    domain : Domain
        The sea the mesh was made of; its ``tagged`` boundary (a domain file's), if any, gives
        the labels, else the bbox sides do.
    bbox : (west, east, south, north)
        Degrees, the bbox whose sides are the open boundary (the bathymetry grid's).
    """
    edges, tags = mesh.boundary_edges, np.asarray(mesh.boundary_tags)
    mid = 0.5 * (mesh.points[edges[:, 0]] + mesh.points[edges[:, 1]])
    tagged = getattr(domain, "tagged", None)
    if tagged is not None:
        labels = nearest_labels(tagged, mid, tags)
        names = {int(k): v for k, v in tagged.names.items() if (labels == k).any()}
    else:
        lonlat_mid = 0.5 * (mesh.lonlat[edges[:, 0]] + mesh.lonlat[edges[:, 1]])
        side = side_of(lonlat_mid, bbox)
        labels = np.where(tags == OPEN, np.array([SIDE_LABELS[s] for s in SIDES])[side],
                          COAST_LABEL)
        names = {COAST_LABEL: TAG_NAMES[COAST]} if (tags == COAST).any() else {}
        names.update({SIDE_LABELS[s]: f"open-{s}" for s in SIDES
                      if (labels == SIDE_LABELS[s]).any()})
    names = dict(sorted(names.items()))
    return dataclasses.replace(mesh, boundary_labels=labels.astype(np.int32), label_names=names)


def segment_table(mesh: Mesh) -> list[dict]:
    """The boundary as the model formats write it: one row per node string, open strings
    first in their stated order, then the land strings
    (:func:`meshviz.core.geo.nodestrings.node_strings`).

    Returns
    -------
    list of dict
        ``name`` (the label's, ``.2``, ``.3`` ... after the first string of a label, as the
        files name them), ``segment`` (the label's name), ``label``, ``kind`` ("open" or
        "coast"), ``island`` (bool),
        ``nodes`` (count, a closed string's first node not repeated), ``length_km`` (true
        length along the string on the WGS 84 ellipsoid), ``start`` and ``end`` ([lon, lat]
        of its first and last node).
    """
    from .nodestrings import node_strings, string_names

    labels = mesh.boundary_tags if mesh.boundary_labels is None else mesh.boundary_labels
    names = mesh.label_names or TAG_NAMES

    class _Names:
        @staticmethod
        def label_name(label):
            return names.get(int(label), str(int(label)))

    strings = node_strings(mesh.points, mesh.triangles, mesh.boundary_edges, mesh.boundary_tags,
                           labels, mesh.lonlat)
    open_names, land_names = string_names(strings, _Names)
    geod = pyproj.Geod(ellps="WGS84")
    rows = []
    for s, name in zip([*strings.open, *strings.land], [*open_names, *land_names]):
        nodes = np.append(s.nodes, s.nodes[0]) if s.closed else s.nodes
        lon, lat = mesh.lonlat[nodes, 0], mesh.lonlat[nodes, 1]
        rows.append({
            "name": name, "segment": _Names.label_name(s.label), "label": int(s.label),
            "kind": TAG_NAMES.get(s.tag, str(s.tag)),
            "island": bool(s.island), "nodes": int(len(s.nodes)),
            "length_km": float(geod.line_length(lon, lat)) / 1e3,
            "start": [float(lon[0]), float(lat[0])],
            "end": [float(lon[-1]), float(lat[-1])],
        })
    return rows
