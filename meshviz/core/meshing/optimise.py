"""Local optimisation in the integrated metric after MMG2D: edge flips and vertex moves, then
collapses and splits, moves for the edge lengths, flips and moves again, collapses and searched
moves for the worst elements, and (with a time step asked) collapses of the edges too short for it.

MMG2D knows the metric only at its vertices and interpolates it along an edge, while the
gauges of eqs (8)–(10) integrate the metric of the bathymetry along each edge
(:func:`~meshviz.core.metric.paper.segment_lengths`). Where an element spans several cells of the
bathymetry's grid (the coarse preset: 6–38 km elements on a 5′ grid), the two disagree, and
elements that MMG2D believes well shaped have metric edge lengths that barely satisfy the
triangle inequality (β ≈ 0, eq. 8). This pass takes the elements with β < :data:`BELOW` in the
integrated metric and improves them with the lengths the gauges use:

A change must also keep the anisotropy: no new triangle may be more elongated (its realised r,
:mod:`meshviz.core.gauges.anisotropy`) than 1.2 × the mean of the r the metric asks at its
centroid and its three corners, nor thinner than 0.8 × the smallest h⊥ asked there, unless what
it replaces already was (:mod:`meshviz.core.meshing.guards`). The corners count because where a
slope passes through a triangle its centroid may lie on the shelf beside it. Without that
guard a change can make a triangle whose integrated edge lengths look right while it is
thinner across the slope than any h⊥ asked there (on coarse: 43 slope elements with r > 12
instead of 7).

1. **Edge flips.** An interior edge is replaced by the other diagonal of its two triangles when
   that raises the smaller β of the pair (and both new triangles are positive and the new
   edge is not already in the mesh). Flips that touch disjoint pairs are done together.
2. **Vertex moves.** An interior vertex of a poor element is tried at six positions: all the
   way, half way and a quarter of the way (:data:`MOVE_STEPS`) to each of two targets, the mean
   of the apexes of the unit equilateral triangles, in the metric, on the edges opposite it, and
   the centroid of its neighbours. It is moved to the one that raises the worst β of its
   elements most, if it does. Vertices that share no element move together.
3. **Collapses and splits** where no flip or move helps (:mod:`meshviz.core.meshing.refine`).
4. **Moves for the edge lengths** towards unit length in the integrated metric, for γ (eq. 10;
   :mod:`meshviz.core.meshing.relax`), then vertex moves again, each with the flips it makes
   worth it.
5. **The tail**: each interior vertex of an element with β < 0.5 joined to one of the
   element's other vertices where that lifts its star
   (:func:`~meshviz.core.meshing.refine.tail_collapse_round`), then tried on a grid of
   positions over its star, the grid narrowed around the best (:mod:`meshviz.core.meshing.search`),
   each round with the flips it makes worth it; then the moves for the edge lengths and the
   vertex moves of 4. once more, for the edges the tail changed.
6. **With ``min_dt``** (:mod:`meshviz.core.metric.timestep`): the shortest edges of the elements
   that do not allow it collapsed (:func:`~meshviz.core.meshing.refine.cfl_round`).

Boundary edges and boundary vertices are never touched: the coast stays within the Hausdorff
bound of its isobath (:mod:`meshviz.core.meshing.isobath`; on it, but for the vertices
:mod:`meshviz.core.meshing.coastshift` moved off), the open boundary on the bbox, and after a
tiled merge the former cuts are interior and may change like any edge. Every step keeps all
triangles positive and never lowers the worst β of the elements it changes. The metric handed
in is the one MMG2D was handed (the paper's, or with the tides paper ∩ tidal); the gauges stay
what they are.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Generator

import numpy as np

from ..mesh import Mesh, signed_areas
from ..metric.paper import Metric, segment_lengths
from ..metric.tensors import quadratic_form
from ..progress import Heartbeat, Progress
from .guards import H_SLACK, MEAN, R_SLACK  # noqa: F401 (the guard's slacks, named here too)
from .guards import keeps_anisotropy as _keeps_anisotropy
from .guards import midpoint_lengths as _midpoint_lengths
from .workmesh import WorkMesh, beta_of, disjoint, keys_of, member, star_owners

#: Elements with β below this in the integrated metric are worked on.
BELOW = 0.6
#: A change is kept when it raises the worst β of the elements it replaces by more than this.
MIN_GAIN = 1e-3
FLIP_ROUNDS = 6
MOVE_ROUNDS = 8
#: Fractions of the way from a vertex to each of its two targets that are tried.
MOVE_STEPS = (1.0, 0.5, 0.25)


def _flip_round(s: WorkMesh) -> int:
    """One round of flips (module docstring, 1.) over the pairs with a triangle changed since
    the last round; returns the number made."""
    t, m = s.t, len(s.t)
    beta = s.beta()
    _, t1, k1, t2, k2 = s.pairs()
    stale = s.stale["flip"]
    sel = (np.minimum(beta[t1], beta[t2]) < BELOW) & (stale[t1] | stale[t2])
    s.seen("flip")
    t1, k1, t2, k2 = t1[sel], k1[sel], t2[sel], k2[sel]
    # t1 = (p, q, a) and t2 = (q, p, b), both counter-clockwise; the flip gives (a, p, b), (b, q, a)
    p, q, a = t[t1, k1], t[t1, (k1 + 1) % 3], t[t1, (k1 + 2) % 3]
    b = t[t2, (k2 + 2) % 3]
    P = s.p
    old = np.minimum(beta[t1], beta[t2])
    ok = (signed_areas(P[a], P[p], P[b]) > 0) & (signed_areas(P[b], P[q], P[a]) > 0)
    nk = keys_of(a, b, s.n)
    ok &= s.find(a, b) < 0
    i = np.flatnonzero(ok)
    if not len(i):
        return 0
    ab = segment_lengths(P[a[i]], P[b[i]], s.metric)
    ee, L = s.ee, s.L
    lqa, lap = L[ee[t1[i], (k1[i] + 1) % 3]], L[ee[t1[i], (k1[i] + 2) % 3]]
    lpb, lbq = L[ee[t2[i], (k2[i] + 1) % 3]], L[ee[t2[i], (k2[i] + 2) % 3]]
    b1 = beta_of(lap, lpb, ab)
    b2 = beta_of(lbq, lqa, ab)
    gain = np.minimum(b1, b2) - old[i]
    good = gain > MIN_GAIN
    i, gain, ab = i[good], gain[good], ab[good]
    if len(i):
        o1, o2 = s.sizes(t1[i]), s.sizes(t2[i])
        old = (np.maximum(o1[0], o2[0]), np.minimum(o1[1], o2[1]))
        keep = (_keeps_anisotropy((P[a[i]], P[p[i]], P[b[i]]), old, s.metric, at=MEAN)
                & _keeps_anisotropy((P[b[i]], P[q[i]], P[a[i]]), old, s.metric, at=MEAN))
        i, gain, ab = i[keep], gain[keep], ab[keep]
    if not len(i):
        return 0
    chosen = disjoint(np.argsort(-gain, kind="stable"), [t1[i], t2[i]], m)
    pick, ab = i[chosen], ab[chosen]
    # two flips of disjoint pairs could still make the same new edge: keep the first of each
    first = np.sort(np.unique(nk[pick], return_index=True)[1])
    pick, ab = pick[first], ab[first]
    s.flipped(t1[pick], k1[pick], t2[pick], k2[pick], ab)
    return len(pick)


def _move_round(s: WorkMesh) -> int:
    """One round of vertex moves (module docstring, 2.) over the poor vertices with a triangle
    changed since the last round; returns the number moved."""
    P, M = s.p, s.metric
    cand, worst = s.poor_vertices("move", BELOW)
    if not len(cand):
        return 0
    # star rows: (candidate vertex, one of its triangles) with the opposite edge (u, w)
    star = s.star(cand)
    tri_i, v, u, w, first, cnt, mate = star.tri, star.v, star.u, star.w, star.first, star.cnt, star.mate
    verts = cand
    # target 1: mean apex of the metric-equilateral triangle on each opposite edge
    mid = 0.5 * (P[u] + P[w])
    g = M.tensor_at(mid)  # (r, 3) [m11, m12, m22]
    e = P[w] - P[u]
    nx, ny = -e[:, 1], e[:, 0]  # v lies to the left of u → w
    det = g[:, 0] * g[:, 2] - g[:, 1] ** 2
    d = np.column_stack([(g[:, 2] * nx - g[:, 1] * ny) / det, (g[:, 0] * ny - g[:, 1] * nx) / det])
    dl, el = np.sqrt(quadratic_form(g, d)), np.sqrt(quadratic_form(g, e))
    apex = mid + d * (0.5 * np.sqrt(3.0) * el / dl)[:, None]
    ideal = np.add.reduceat(apex, first, axis=0) / cnt[:, None]
    # target 2: centroid of the neighbours (each counted twice: as u and as w)
    centre = np.add.reduceat(0.5 * (P[u] + P[w]), first, axis=0) / cnt[:, None]
    here = P[verts]
    targets = np.stack([here + f * (tgt - here) for tgt in (ideal, centre) for f in MOVE_STEPS])
    k = len(targets)  # (k, nv, 2)
    row_vertex = np.repeat(np.arange(len(verts)), cnt)
    c = targets[:, row_vertex]  # (k, r, 2)
    cu = c.reshape(-1, 2)
    Uu = np.tile(P[u], (k, 1))
    Ww = np.tile(P[w], (k, 1))
    pos_ok = (signed_areas(cu, Uu, Ww) > 0).reshape(k, -1)
    luw = s.L[star.uw]
    # choose each vertex's target on lengths from one metric sample per new edge (a sixth of
    # the cost of the integrated rule), then judge the chosen one with the integrated lengths
    lvu = _midpoint_lengths(cu, Uu, M).reshape(k, -1)
    quick = beta_of(lvu.ravel(), np.tile(luw, k), lvu[:, mate].ravel()).reshape(k, -1)
    # Each vertex takes its best target (by the worst quick β of its triangles) among those
    # that keep every triangle positive and within the anisotropy guard. The guard costs a
    # metric sample and an implied metric per triangle, so it is asked only of each vertex's
    # best remaining target, then of the next where that fails: the same choice as guarding
    # every target first, at a fraction of the samples.
    score = np.minimum.reduceat(np.where(pos_ok, quick, -1.0), first, axis=1)  # (k, nv)
    score[~np.logical_and.reduceat(pos_ok, first, axis=1)] = -1.0
    ranked = np.argsort(-score, axis=0, kind="stable")  # (k, nv) targets, best first
    old = s.sizes(tri_i)[:2]  # each row's triangle: its r and h⊥
    best = np.full(len(verts), -1, np.int64)
    for rank in range(k):
        undecided = np.flatnonzero((best < 0) & (score[ranked[rank], np.arange(len(verts))] > -1.0))
        if not len(undecided):
            break
        cand_t = ranked[rank, undecided]
        rows = np.flatnonzero(member(row_vertex, undecided, len(verts)))
        pick_t = np.zeros(len(verts), np.int64)
        pick_t[undecided] = cand_t
        cr = targets[pick_t[row_vertex[rows]], row_vertex[rows]]
        guard = _keeps_anisotropy((cr, P[u[rows]], P[w[rows]]), (old[0][rows], old[1][rows]), M, at=MEAN)
        passed = np.ones(len(verts), bool)
        np.logical_and.at(passed, row_vertex[rows], guard)
        best[undecided[passed[undecided]]] = cand_t[passed[undecided]]
    valid = np.repeat(best >= 0, cnt)
    best = np.maximum(best, 0)
    cb = targets[best, np.arange(len(verts))][row_vertex]  # (r, 2) the chosen target per row
    # integrated lengths of the new edges, only for the vertices that have a valid target
    lv = np.zeros(len(v))
    some = np.flatnonzero(valid)
    lv[some] = segment_lengths(cb[some], P[u[some]], M)
    b = beta_of(lv, luw, lv[mate])
    ball = np.minimum.reduceat(np.where(valid, b, -1.0), first)
    gain = ball - worst[verts]
    good = np.flatnonzero(gain > MIN_GAIN)
    if not len(good):
        return 0
    # vertices that share no triangle move together: mark each good vertex's triangles
    owners = star_owners(tri_i, first, cnt, good)
    pick = good[disjoint(np.argsort(-gain[good], kind="stable"), owners, len(s.t))]
    P[verts[pick]] = targets[best[pick], pick]
    rows = np.flatnonzero(member(row_vertex, pick, len(verts)))
    s.moved(verts[pick], (star.vu[rows], lv[rows]))  # each edge of a moved vertex is some row's v–u
    return len(pick)


#: The mesh is worked on in :data:`PARTS` parts at once from this many elements (forked
#: children, each part's rim fixed), then along the seams between them; below it, in one piece.
#: The split depends on the mesh only, never on the machine's cores.
SPLIT_ABOVE = 8_000
PARTS = 2
#: Element layers around the parts' shared vertices worked on after the parts.
SEAM_LAYERS = 3
#: Rounds of splits and collapses.
REFINE_ROUNDS = 6
#: Rounds of moves for the edge lengths: 5 raised coarse's γ by 0.0011 over 3 (the mean of ten
#: last-bit changes of the metric; 8: 0.0017) at no measurable cost (bench_optimise.py on one
#: MMG2D mesh: 4.02 CPU s against 4.10; the later stages have less to do). CHANGELOG, round 6.
RELAX_ROUNDS = 5
#: Rounds of searched moves for the tail (:mod:`meshviz.core.meshing.search`).
SEARCH_ROUNDS = 10
#: Rounds of tail collapses, the element's two other vertices in turn.
TAIL_ROUNDS = 6
#: The stages of one piece, with their rounds at most (for progress).
STAGES = (("flips", FLIP_ROUNDS), ("moves", MOVE_ROUNDS), ("refine", REFINE_ROUNDS),
          ("lengths", RELAX_ROUNDS), ("moves", MOVE_ROUNDS), ("tail", TAIL_ROUNDS), ("search", SEARCH_ROUNDS),
          ("lengths", RELAX_ROUNDS), ("moves", MOVE_ROUNDS), ("time step", REFINE_ROUNDS))


def _shape_rounds(s: WorkMesh, counts: dict, flips_first: bool):
    """Flips to a standstill (when ``flips_first``), then vertex moves, each followed by the
    flips it makes worth it, to a standstill; yields after every round."""
    if flips_first:
        for _ in range(FLIP_ROUNDS):
            k = _flip_round(s)
            counts["flips"] += k
            yield
            if not k:
                break
    for _ in range(MOVE_ROUNDS):
        k = _move_round(s)
        counts["moves"] += k
        counts["flips"] += _flip_round(s) if k else 0  # a move can make a flip worth it again
        yield
        if not k:
            break


def _refine_rounds(s: WorkMesh, counts: dict):
    """Collapses and splits (:mod:`meshviz.core.meshing.refine`) to a standstill."""
    from .refine import collapse_round, split_round

    for _ in range(REFINE_ROUNDS):
        c = collapse_round(s, BELOW, MIN_GAIN)
        k = split_round(s, BELOW, MIN_GAIN)
        counts["collapses"] += c
        counts["splits"] += k
        yield
        if not (c or k):
            break


def _relax_rounds(s: WorkMesh, counts: dict):
    """Moves for the edge lengths (:mod:`meshviz.core.meshing.relax`)."""
    from .relax import relax_round

    for _ in range(RELAX_ROUNDS):
        k = relax_round(s, BELOW)
        counts["length_moves"] += k
        yield
        if not k:
            break


def _tail_rounds(s: WorkMesh, counts: dict):
    """Tail collapses (:func:`~meshviz.core.meshing.refine.tail_collapse_round`), the element's
    next vertex and the one after in turn, each round with the flips it makes worth it; until
    two rounds in a row make none."""
    from .refine import tail_collapse_round

    idle = 0
    for r in range(TAIL_ROUNDS):
        k = tail_collapse_round(s, MIN_GAIN, r % 2)
        counts["collapses"] += k
        counts["flips"] += _flip_round(s) if k else 0
        yield
        idle = 0 if k else idle + 1
        if idle == 2:
            break


def _search_rounds(s: WorkMesh, counts: dict):
    """Searched moves for the tail (:mod:`meshviz.core.meshing.search`), each followed by the
    flips it makes worth it; counted with the moves."""
    from .search import search_round

    for _ in range(SEARCH_ROUNDS):
        k = search_round(s, MIN_GAIN)
        counts["moves"] += k
        counts["flips"] += _flip_round(s) if k else 0
        yield
        if not k:
            break


def _cfl_rounds(s: WorkMesh, counts: dict):
    """With a time step asked (``metric.min_dt``, :mod:`meshviz.core.metric.timestep`): the
    shortest edges of the elements that do not allow it collapsed (:func:`~meshviz.core.meshing.refine.cfl_round`)."""
    from .refine import cfl_round

    min_dt = getattr(s.metric, "min_dt", None)
    if min_dt is None:
        return
    for _ in range(REFINE_ROUNDS):
        k = cfl_round(s, min_dt, getattr(s.metric, "courant", 1.0), BELOW)
        counts["collapses"] += k
        yield
        if not k:
            break


def _iter_work(points: np.ndarray, triangles: np.ndarray, piece: np.ndarray, metric: Metric, search: bool = True):
    """Every stage (module docstring) inside ``piece`` (element indices); its rim vertices stay
    and its rim edges are not touched. Yields (round, total, counts) after every round; returns
    (``piece``, local vertex ids (l,), the piece's points (l + j, 2): its vertices, then j new
    ones, its triangles (k, 3) in those local ids, counts). ``counts`` has the changes of each
    kind and the CPU seconds of each stage. ``search``: with the tail (stage 5: the tail
    collapses and the searched moves)."""
    clock = time.process_time
    c0 = clock()
    local, sub_t = np.unique(triangles[piece].ravel(), return_inverse=True)
    s = WorkMesh(points[local], sub_t.reshape(-1, 3), metric)
    counts = {"flips": 0, "moves": 0, "collapses": 0, "splits": 0, "length_moves": 0,
              "cpu": {"lengths_measured": clock() - c0, "flips_and_moves": 0.0, "refine": 0.0,
                      "length_moves": 0.0, "tail_collapses": 0.0, "search": 0.0}}
    total = sum(k for _, k in STAGES)
    done = 0
    stages = [(_shape_rounds(s, counts, True), "flips_and_moves"), (_refine_rounds(s, counts), "refine"),
              (_relax_rounds(s, counts), "length_moves"), (_shape_rounds(s, counts, False), "flips_and_moves")]
    if search:
        # the tail's collapses and searched moves leave edges the moves for the lengths had not
        # seen: once more after them (coarse, three last-bit changes: γ +0.0014–0.0017, β +0.001)
        stages += [(_tail_rounds(s, counts), "tail_collapses"), (_search_rounds(s, counts), "search"),
                   (_relax_rounds(s, counts), "length_moves"), (_shape_rounds(s, counts, False), "flips_and_moves")]
    for stage, key in stages + [(_cfl_rounds(s, counts), "refine")]:
        c = clock()
        for _ in stage:
            done += 1
            yield done, total, counts
        counts["cpu"][key] += clock() - c
    return piece, local, s.p, s.t, counts


def _work(points, triangles, piece, metric, search=True):
    """:func:`_iter_work` to the end (in a forked child for one part)."""
    gen = _iter_work(points, triangles, piece, metric, search)
    while True:
        try:
            next(gen)
        except StopIteration as stop:
            return stop.value


class _Assembly:
    """The whole mesh while pieces come back: points (the pieces' new vertices appended) and
    triangles (each piece's replaced by its own, at the end)."""

    def __init__(self, mesh: Mesh):
        self.points = mesh.points.copy()
        self.triangles = mesh.triangles.copy()
        self.counts = {"flips": 0, "moves": 0, "collapses": 0, "splits": 0, "length_moves": 0}
        self.cpu: dict = {}

    @property
    def n(self) -> int:
        return len(self.points)

    def take(self, outs: list) -> None:
        """Put back the regions worked on (:func:`_iter_work`'s values: the region's element
        indices into the current triangles first)."""
        keep = np.ones(len(self.triangles), bool)
        new_tris, new_pts = [], []
        n = self.n
        for piece, local, p, t, counts in outs:
            keep[piece] = False
            ids = np.concatenate([local, n + np.arange(len(p) - len(local))])
            self.points[local] = p[:len(local)]
            new_pts.append(p[len(local):])
            n += len(p) - len(local)
            new_tris.append(ids[t])
            for key in self.counts:
                self.counts[key] += counts[key]
            for key, sec in counts["cpu"].items():
                self.cpu[key] = self.cpu.get(key, 0.0) + sec
        self.points = np.vstack([self.points, *new_pts])
        self.triangles = np.vstack([self.triangles[keep], *new_tris])


def _pieces_of(points: np.ndarray, triangles: np.ndarray) -> list[np.ndarray]:
    """The parts the mesh is worked on at once (:data:`SPLIT_ABOVE`)."""
    from .passes import split_labels

    if len(triangles) < SPLIT_ABOVE:
        return [np.arange(len(triangles))]
    labels = split_labels(points, triangles, 0, PARTS)
    return [np.flatnonzero(labels == g) for g in range(PARTS)]


def _shared(triangles: np.ndarray, n: int, parts: list[np.ndarray]) -> np.ndarray:
    """The vertices of more than one part (element indices): the parts' common rim, which
    stays while the parts are worked on."""
    seen = [np.bincount(triangles[part].ravel(), minlength=n) > 0 for part in parts]
    return np.flatnonzero(np.sum(seen, axis=0) > 1)


def _seam(triangles: np.ndarray, n: int, shared: np.ndarray) -> np.ndarray:
    """Elements within :data:`SEAM_LAYERS` of the vertices ``shared`` (ids kept through the
    parts' work: new vertices are appended)."""
    from .submesh import layers_from

    if not len(shared):
        return np.empty(0, np.int64)
    return np.flatnonzero(layers_from(triangles, n, shared, SEAM_LAYERS))


def iter_optimise(mesh: Mesh, metric: Metric, projector, t0: float | None = None,
                  search: bool = True) -> Generator[Progress, None, tuple[Mesh, dict]]:
    """Flips, vertex moves, splits, collapses and moves for the edge lengths, where β <
    :data:`BELOW` in ``metric`` (the lengths everywhere), then tail collapses and searched moves
    where β < 0.5; yields Progress.

    A big mesh is worked on in :data:`PARTS` parts at once, then along their seams
    (:data:`SPLIT_ABOVE`). ``projector`` (:class:`~meshviz.core.geo.projection.Projector`)
    gives the moved and new vertices' lon/lat. Returns (mesh, info): the mesh has the same
    boundary edges and tags (renumbered), its interior vertices possibly moved, added or
    removed; ``info`` has ``flips``, ``moves``, ``splits``, ``collapses``, ``length_moves``,
    ``vertices_moved``, ``vertices_added``, ``vertices_removed`` and ``cpu_seconds`` per stage.
    ``mesh`` is not modified. ``search=False`` leaves out the tail (the tail collapses and the
    searched moves, :mod:`meshviz.core.meshing.search`): the explorer's view-first preview does, because the
    whole sea replaces it seconds later and its latency is what the user waits for (the search
    took 0.05–0.38 CPU s of a named camera's patch on coarse, up to 70 % of its optimiser).
    """
    from ..executor import fork_map

    t0 = time.perf_counter() if t0 is None else t0
    work = _Assembly(mesh)
    parts = _pieces_of(mesh.points, mesh.triangles)
    n_v, n_e = mesh.n_vertices, mesh.n_elements
    if len(parts) > 1:
        gen = fork_map(_work, [(mesh.points, mesh.triangles, part, metric, search) for part in parts])
        while True:
            try:
                tick = next(gen)
            except StopIteration as stop:
                outs = stop.value
                break
            yield Heartbeat("optimise", 0, 1, n_v, n_e, time.perf_counter() - t0,
                            f"flips, moves, splits and collapses in {PARTS} parts: {tick.seconds:.0f} s",
                            running=tick.seconds)
        shared = _shared(mesh.triangles, n_v, parts)
        work.take(outs)
        pieces = [_seam(work.triangles, work.n, shared)]
        pieces = [p for p in pieces if len(p)]
    else:
        pieces = parts
    for piece in pieces:
        gen = _iter_work(work.points, work.triangles, piece, metric, search)
        while True:
            try:
                rnd, total, counts = next(gen)
            except StopIteration as stop:
                work.take([stop.value])
                break
            c = {k: work.counts[k] + counts[k] for k in work.counts}
            yield Progress("optimise", rnd, total, n_v, n_e, time.perf_counter() - t0,
                           f"{c['moves']:,} vertex moves, {c['flips']:,} edge flips, {c['splits']:,} splits, "
                           f"{c['collapses']:,} collapses, {c['length_moves']:,} moves for the edge lengths")
    return _finished(mesh, work, projector)


def _finished(mesh: Mesh, work: _Assembly, projector) -> tuple[Mesh, dict]:
    """The assembled mesh, unused vertices dropped and the rest renumbered in order, and info."""
    points = work.points
    used = np.zeros(len(points), bool)
    used[work.triangles.ravel()] = True
    new_id = np.cumsum(used) - 1
    kept = np.flatnonzero(used[:mesh.n_vertices])
    shifted = kept[(points[kept] != mesh.points[kept]).any(axis=1)]
    added = np.flatnonzero(used[mesh.n_vertices:]) + mesh.n_vertices
    lonlat = np.vstack([mesh.lonlat, np.zeros((len(points) - mesh.n_vertices, 2))])
    moved = np.concatenate([shifted, added])
    if len(moved):
        lon, lat = projector.inverse(points[moved, 0], points[moved, 1])
        lonlat[moved] = np.column_stack([lon, lat])
    out = dataclasses.replace(mesh, points=points[used], triangles=new_id[work.triangles],
                              boundary_edges=new_id[mesh.boundary_edges], lonlat=lonlat[used])
    info = {**work.counts, "vertices_moved": int(len(shifted)), "vertices_added": int(len(added)),
            "vertices_removed": int(mesh.n_vertices - len(kept)), "region_elements": mesh.n_elements,
            "cpu_seconds": work.cpu}
    return out, info
