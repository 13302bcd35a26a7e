"""Patches around the elements the optimiser left poor, meshed again by MMG2D and optimised again.

The optimiser (:mod:`meshviz.core.meshing.optimise`) changes one vertex or one edge at a time.
Where MMG2D's mesh spans a metric that narrows or turns within an element (a canyon on the
slope, a sound between islands: on coarse, Capbreton 1.7°W 43.5°N, Avilés 5.9°W 43.7°N, the
Inner Sound 6.0°W 57.5°N, the Norwegian Trench 8.3°E 58.2°N), one edge crosses the narrow band
and is 2–3.5 long in the metric while the other two are about 1: eq. 8 gives β = 0, and no
flip, move, split or collapse mends it (one or two new vertices anywhere on the long edge
leave a triangle at β 0; the anisotropy guard refuses the rest). MMG2D itself had that region
in every pass of the loop.

So a patch around each element below :data:`BELOW` (:data:`LAYERS` element layers around its
vertices) is meshed again as a cold run meshes the sea: its interior vertices dropped, its
outline triangulated, seeded and put through the pass loop against its frozen rim
(:func:`~meshviz.core.meshing.patch.iter_patch`; the coast stays where it is, required), then
optimised (flips, moves and the tail, against the same rim). A fresh start meets the band
with other vertices. A patch is kept only where the worst β of its elements (rim elements
included) is higher than that of the elements it replaces by :data:`MIN_GAIN`, measured in the
metric the optimiser uses, and where its elements keep the slope's anisotropy as the
optimiser's own changes must (:func:`keeps_slope`); otherwise the old elements stay. The
patches are vertex-disjoint, each meshed against the mesh as it was, and the kept ones merged
at once (:func:`~meshviz.core.meshing.submesh.merge`). What is still below :data:`BELOW` then
gets a second round of larger patches (:data:`LAYERS_AGAIN`).

The gauges are measured afterwards as for any mesh, against the paper's metric.
"""

from __future__ import annotations

import time
from collections.abc import Generator
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from ..errors import MeshingError
from ..executor import call, run_inline
from ..gauges.quality import assess
from ..mesh import COAST, Mesh, MeshArrays
from ..params import MesherParams
from ..progress import Heartbeat, Progress, drain, relay
from .guards import EXTREME, anisotropy, keeps_anisotropy
from .mmg import ccw
from .optimise import iter_optimise
from .passes import Runner
from .patch import iter_patch, merge_patches
from .submesh import components, layers_from

#: Elements with β (eq. 8) below this, after the optimiser, seed a patch (issue 25's bound).
BELOW = 0.3
#: Element layers around a seed element's vertices that its patch replaces. Three gave
#: Capbreton's patch 65 elements on coarse; the patch's rim keeps the old sizes out of the band.
LAYERS = 3
#: Element layers of the second round, around what the first leaves below :data:`BELOW`: a
#: larger patch gives MMG2D another start where the first try made none better or none that
#: keeps the slope's anisotropy (:func:`keeps_slope`).
LAYERS_AGAIN = 5
#: A patch is kept where its worst β beats the old one's by at least this.
MIN_GAIN = 0.02


def seeds_and_patches(mesh: Mesh, beta: np.ndarray, layers: int = LAYERS) -> list[np.ndarray]:
    """The patches of ``layers`` element layers around the elements with ``beta`` (m,) <
    :data:`BELOW`: a list of (m,) bool, vertex-disjoint (their union's connected components), in
    the order of their first element."""
    seeds = np.flatnonzero(beta < BELOW)
    if not len(seeds):
        return []
    hit = np.flatnonzero(layers_from(mesh.triangles, mesh.n_vertices, np.unique(mesh.triangles[seeds]), layers))
    lab = components(mesh.triangles, hit)  # numbered by their lowest element
    out = []
    for c in range(int(lab.max()) + 1):
        m = np.zeros(mesh.n_elements, bool)
        m[hit[lab == c]] = True
        out.append(m)
    return out


def iter_rework(mesh: Mesh, metric, params: MesherParams, projector, isobath=None
                ) -> Generator[Progress, None, tuple[Mesh, dict]]:
    """``mesh`` with the patches around its elements below :data:`BELOW` in ``metric`` meshed
    again where that lifts their worst β (module docstring); yields the patches' Progress.
    With ``isobath`` (the moving coast) a patch's coast is first tried free within the bound.

    Returns (mesh, info): ``mesh`` unchanged when no patch is kept; ``info`` has ``patches``
    (tried), ``kept``, ``coast_free`` (kept with the coast moved), ``elements_replaced`` and
    ``elements_new`` (of the kept patches), ``worst_before`` / ``worst_after`` (the worst β of
    each kept patch, in ``metric``), ``vertices_added`` / ``elements_added`` (the mesh's net
    change, negative when it lost some), ``refused_anisotropy`` (tries refused by
    :func:`keeps_slope`), and ``shifted_gone`` / ``shifted_new``: the coast vertices off the
    isobath (:mod:`meshviz.core.meshing.coastshift`) the kept patches took away and the ones
    their own coast fit moved off it. The counts are over both rounds; ``worst_made`` (when a
    patch is kept) is the worst β of the kept patches' elements left in the returned mesh.
    """
    t0 = time.perf_counter()
    beta = assess(mesh, metric).beta
    patches = seeds_and_patches(mesh, beta)
    if not patches:
        return mesh, _info()
    # every patch in one killable child, its MMG2D passes inline there: a patch of ~100
    # elements takes milliseconds a pass, a fork per pass (two tries, five passes) far longer
    gen = call(_reworked, (mesh, beta, patches, metric, params, projector, isobath))

    def beat(tick):
        return Heartbeat("optimise", 0, 1, mesh.n_vertices, mesh.n_elements, time.perf_counter() - t0,
                         f"{len(patches)} patches around elements below β {BELOW} meshed again: "
                         f"{tick.seconds:.0f} s", running=tick.seconds)

    out, info = yield from relay(gen, beat)
    return (mesh if out is None else out), info  # the very mesh when no patch is kept


def _info() -> dict:
    return {"patches": 0, "kept": 0, "coast_free": 0, "elements_replaced": 0, "elements_new": 0,
            "worst_before": [], "worst_after": [], "vertices_added": 0, "elements_added": 0,
            "shifted_gone": 0, "shifted_new": 0, "refused_anisotropy": 0}


def _reworked(mesh: Mesh, beta: np.ndarray, patches: list, metric, params: MesherParams, projector,
              isobath) -> tuple[Mesh, dict]:
    """:func:`iter_rework`'s work, in this process (a child): two rounds, the ``patches`` of
    :data:`LAYERS` layers, then larger ones (:data:`LAYERS_AGAIN`) around what is still below
    :data:`BELOW`; each patch tried, the kept ones merged; (the merged mesh, or None when no
    patch is kept, and the info)."""
    info = _info()
    start = mesh
    made = np.zeros(len(beta), bool)  # the elements the kept patches made, in the current mesh
    for layers in (LAYERS, LAYERS_AGAIN):
        if layers != LAYERS:
            patches = seeds_and_patches(mesh, beta, layers)
        info["patches"] += len(patches)
        if patches:
            mesh, beta, made = _round(mesh, beta, made, patches, metric, params, projector, isobath, info)
    if mesh is start:
        return None, info
    # a second round may replace what the first made: the worst of what is left
    info["worst_made"] = round(float(beta[made].min()), 4)
    info["vertices_added"] = mesh.n_vertices - start.n_vertices
    info["elements_added"] = mesh.n_elements - start.n_elements
    return mesh, info


def _round(mesh: Mesh, beta: np.ndarray, made: np.ndarray, patches: list, metric, params: MesherParams,
           projector, isobath, info: dict) -> tuple[Mesh, np.ndarray, np.ndarray]:
    """One round of :func:`_reworked`: ``patches`` tried on ``mesh`` (its elements' ``beta``
    and ``made``, (m,) each), counted into ``info``; the merged mesh, its elements' β and which
    of them the patches made (the three unchanged when none is kept)."""
    off = _off_isobath(mesh, isobath) if isobath is not None else None
    kept = []
    # the coast free within its bound first, then held where that did not reach BELOW: MMG2D's
    # answer to a band depends on where it starts, and each wins somewhere (coarse: held at
    # Capbreton, free in the Wadden Sea)
    coasts = (isobath, None) if isobath is not None else (None,)
    for replaced in patches:
        before = float(beta[replaced].min())
        best = best_try(_guarded(drain(_tried(mesh, replaced, metric, params, projector, coast)), info)
                        for coast in coasts)
        if best is None or best.worst < before + MIN_GAIN:
            continue
        kept.append((replaced, best))
        tally(info, before, best, mesh.triangles[replaced], off)
    info["kept"] += len(kept)
    if not kept:
        return mesh, beta, made
    gone = np.logical_or.reduce([r for r, _ in kept])
    # merge keeps the old elements first, in order, then each patch's (submesh.merge)
    return (_merged(mesh, [(r, t.mesh, t.rim) for r, t in kept], projector),
            np.concatenate([beta[~gone], *[t.beta for _, t in kept]]),
            np.concatenate([made[~gone], np.ones(sum(t.mesh.n_elements for _, t in kept), bool)]))


def _guarded(tried, info: dict):
    """``tried``, or None (counted in ``info["refused_anisotropy"]``) when it thins or stretches the slope."""
    if tried is not None and not tried.keeps:
        info["refused_anisotropy"] += 1
        return None
    return tried


def best_try(tries):
    """The try with the highest worst β among ``tries`` (an iterable of :class:`_Try` or None,
    drawn one at a time), no more drawn once one reaches :data:`BELOW`; None when all are None."""
    best = None
    for tried in tries:
        if tried is not None and (best is None or tried.worst > best.worst):
            best = tried
        if best is not None and best.worst >= BELOW:
            break  # the bound is met: no further try
    return best


def tally(info: dict, before: float, best, replaced: np.ndarray, off: np.ndarray | None) -> None:
    """Count a kept patch (``best``, a :class:`_Try`) into ``info``: its worst β ``before`` and
    after, the elements it replaces (``replaced``: their (k, 3) vertex ids) and its own, and,
    when its coast moved (``best.fit`` not None), the old coast vertices off the isobath among
    the replaced ones' (``off``: (n,) bool) as gone and the ones its own fit moved off as new."""
    info["worst_before"].append(round(before, 4))
    info["worst_after"].append(round(best.worst, 4))
    info["elements_replaced"] += len(replaced)
    info["elements_new"] += best.mesh.n_elements
    if best.fit is not None:
        info["coast_free"] += 1
        info["shifted_gone"] += int(off[np.unique(replaced)].sum())
        info["shifted_new"] += int(best.fit.get("shifted", 0))


@dataclass(frozen=True, eq=False)
class _Try:
    worst: float       # the worst β of the patch's elements, in the optimiser's metric
    mesh: Mesh         # the patch, its rim edges INTERFACE
    rim: np.ndarray    # the original mesh's ids of its rim nodes
    fit: dict | None   # its coast fit (None: the coast held)
    beta: np.ndarray   # (k,) its elements' β
    keeps: bool        # its elements keep the slope's anisotropy (:func:`keeps_slope`)


def _tried(mesh: Mesh, replaced: np.ndarray, metric, params: MesherParams, projector, isobath):
    """One patch meshed again (and optimised) with its coast on ``isobath`` or held (None), as
    a :class:`_Try`; None when its outline cannot be triangulated as it is, or when its coast
    fit left a vertex off the isobath that it did not move off on purpose (a rim vertex the
    pass loop had moved: the count of those would no longer add up)."""
    try:
        patch = yield from iter_patch(mesh, replaced, metric, params, isobath, Runner(run_inline, split=False))
    except MeshingError:
        return None
    fit = patch.coast_fit
    if fit is not None and fit.get("off_isobath", 0) != fit.get("shifted", 0):
        return None
    pm = _as_mesh(patch.mesh, mesh, projector)
    if params.optimise:
        pm, _ = yield from iter_optimise(pm, metric, projector)
    beta = assess(pm, metric).beta
    return _Try(float(beta.min()), pm, patch.rim, fit, beta,
                keeps_slope(pm.points[pm.triangles], mesh.points[mesh.triangles[replaced]], metric))


def keeps_slope(new: np.ndarray, old: np.ndarray, metric) -> bool:
    """Whether every new triangle (``new``: (k, 3, 2) corners, projected metres) keeps the
    anisotropy as the optimiser's splits and collapses must (:func:`~meshviz.core.meshing.guards.keeps_anisotropy`
    at its vertices' extremes): no thinner across the slope than :data:`~meshviz.core.meshing.guards.H_SLACK`
    × the smallest h⊥ the metric asks there, nor more elongated than :data:`~meshviz.core.meshing.guards.R_SLACK`
    × its r, unless the triangles it replaces (``old``: (j, 3, 2)) already were at their worst.
    A fresh MMG2D patch can cross a canyon with an element thinner than any the metric asks."""
    r, h, _, _ = anisotropy(old[:, 0], old[:, 1], old[:, 2], metric)
    k = len(new)
    return bool(keeps_anisotropy((new[:, 0], new[:, 1], new[:, 2]), (np.full(k, r.max()), np.full(k, h.min())),
                                 metric, at=EXTREME).all())


def _off_isobath(mesh: Mesh, isobath) -> np.ndarray:
    """(n,) bool: the coast vertices off ``isobath``, as :func:`~meshviz.core.meshing.isobath.deviation`
    counts them."""
    coast = np.unique(mesh.boundary_edges[mesh.boundary_tags == COAST])
    out = np.zeros(mesh.n_vertices, bool)
    if len(coast):
        dist = isobath.nearest(mesh.points[coast])[3]
        out[coast] = dist >= 1e-6 * (1.0 + np.abs(mesh.points).max())
    return out


def _as_mesh(arrays: MeshArrays, like: Mesh, projector) -> Mesh:
    """A patch's arrays as a :class:`Mesh` in ``like``'s CRS (counter-clockwise, lon/lat), its
    rim edges INTERFACE."""
    pts = arrays.points
    lon, lat = projector.inverse(pts[:, 0], pts[:, 1])
    return Mesh(pts, ccw(pts, arrays.triangles).astype(np.int64), np.asarray(arrays.edges, np.int64),
                np.asarray(arrays.tags, np.int8), like.crs, np.column_stack([lon, lat]))


def _merged(mesh: Mesh, kept: list, projector) -> Mesh:
    """``mesh`` with each kept patch (replaced (m,) bool, patch Mesh, rim ids) in place of the
    elements it replaces, merged by the rim nodes (:func:`~meshviz.core.meshing.patch.merge_patches`);
    validated."""
    arrays, used, old = merge_patches(mesh, [(r, {"points": p.points, "triangles": p.triangles,
                                                  "edges": p.boundary_edges, "tags": p.boundary_tags}, rim)
                                             for r, p, rim in kept])
    pts = arrays.points
    lonlat = np.column_stack(projector.inverse(pts[:, 0], pts[:, 1]))
    lonlat[:int(used.sum())] = mesh.lonlat[used]  # the kept vertices keep theirs, bit for bit
    labels = None
    if mesh.boundary_labels is not None:
        # the patches keep the boundary edges they hold (required in their passes): each takes
        # the label of the old edge it is, found by its midpoint
        bed = arrays.edges[int(old.sum()):]
        mid = mesh.points[mesh.boundary_edges].mean(axis=1)
        j = cKDTree(mid).query(pts[bed].mean(axis=1))[1] if len(bed) else np.empty(0, np.int64)
        labels = np.concatenate([mesh.boundary_labels[old], mesh.boundary_labels[j]])
    out = Mesh(pts, arrays.triangles, arrays.edges, arrays.tags, mesh.crs, lonlat, labels, mesh.label_names)
    out.validate()
    return out
