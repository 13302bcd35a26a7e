"""Splits and collapses in the integrated metric, where flips and vertex moves cannot help.

MMG2D sees the metric only at its vertices. Where the metric changes faster than the mesh
samples it (a slope crossed by one long edge), an element is too long in the integrated metric
(eq. 9) and no move of its vertices makes it well shaped: it needs a vertex more. Where MMG2D
left an interior vertex next to another (at the coast, beside a vertex the coast fit put on the
isobath), an edge is far shorter than the metric asks, and the vertex is better gone. Two
operations, each judged as the flips and moves of :mod:`meshviz.core.meshing.optimise` are
(the worst β of the elements changed must rise by :data:`~meshviz.core.meshing.optimise.MIN_GAIN`,
every new triangle positive, within the anisotropy guard of :mod:`meshviz.core.meshing.guards`):

1. **Collapse.** An interior vertex v of a poor element whose shortest edge v–u is shorter than
   :data:`SHORT` in the metric is removed, its triangles joined to u: the ones holding v–u go,
   the others have v replaced by u. Not made when that would join u to a vertex it is joined to
   already (the star would fold).
2. **Split.** An interior edge of a poor element longer than :data:`LONG` in the metric gets a
   vertex where its metric length is halved, its two triangles becoming four.
3. **Tail collapse** (:func:`tail_collapse_round`). An interior vertex of an element with β <
   :data:`~meshviz.core.meshing.search.TAIL` is joined to one of the element's two other
   vertices whatever the length of their edge, where the worst β of its star rises and no
   edge it makes is longer than :data:`TAIL_LONG`. A vertex inside a triangle of three
   vertices no move can help (its three triangles have β 0.46 at best in a uniform metric,
   the outer one 1). On coarse the
   tail collapses take the elements with β < 0.5 from 79 to 59 on average over ten last-bit
   changes of the metric.

Boundary vertices and edges are never touched (the coast keeps its fit to the isobath, and a
region's rim stays). Operations that share no triangle are made together.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from ..mesh import signed_areas
from ..metric.paper import segment_lengths
from ..metric.tensors import quadratic_form
from .guards import EXTREME, keeps_anisotropy, old_anisotropy
from .search import TAIL  # the tail the searched moves work on: one bound for both
from .workmesh import WorkMesh, beta_of, disjoint, keys_of, member, star_owners

#: An edge shorter than this in the metric, at a poor element, is collapsed.
SHORT = 0.5
#: An interior edge longer than this in the metric, at a poor element, is split.
LONG = 1.5
#: No edge a tail collapse makes may be longer than this in the metric.
TAIL_LONG = 2.0


def _shortest(values: np.ndarray, first: np.ndarray, cnt: np.ndarray) -> np.ndarray:
    """Row index of each group's smallest value (the first such row), (groups,)."""
    grp = np.repeat(np.arange(len(first)), cnt)
    order = np.lexsort((np.arange(len(values)), values, grp))
    return order[first]


def collapse_round(s: WorkMesh, below: float, gain_min: float) -> int:
    """Collapse the short edges of poor interior vertices (module docstring, 1.); returns the
    number made. ``below``: the β under which an element is poor; ``gain_min``: the smallest
    gain in the worst β of the elements changed."""
    cand, worst = s.poor_vertices("collapse", below)
    if not len(cand):
        return 0
    star = s.star(cand)
    u, first, cnt = star.u, star.first, star.cnt
    luv = s.L[star.vu]
    arg = _shortest(luv, first, cnt)
    keep = luv[arg] < SHORT
    cand, target = cand[keep], u[arg[keep]]
    if not len(cand):
        return 0
    return _collapse(s, cand, target, lambda c: c.new_worst - worst[c.cand] - gain_min)


def cfl_round(s: WorkMesh, min_dt: float, courant: float, below: float) -> int:
    """Collapse the shortest edge of the elements that do not allow the time step ``min_dt``
    s at Courant number ``courant`` (:mod:`meshviz.core.metric.timestep`: Δt_e = C·L_e/√(g D_e),
    L_e the shortest edge in true metres, D_e the deepest vertex), where the smallest Δt of the
    elements changed rises and their worst β stays above min(its old value, ``below``); an
    interior end of that edge goes. Returns the number made."""
    dt, short = time_steps(s, courant)
    bad = np.flatnonzero((dt < min_dt) & s.stale["cfl"])
    s.seen("cfl")
    if not len(bad):
        return 0
    a, b = short[bad, 0], short[bad, 1]
    v = np.where(~s.boundary[a], a, b)
    t = np.where(~s.boundary[a], b, a)
    keep = ~s.boundary[v]
    v, t = v[keep], t[keep]
    v, first = np.unique(v, return_index=True)
    t = t[first]
    if not len(v):
        return 0
    worst = s.worst()

    def gain(c):
        old = np.minimum.reduceat(dt[c.tri], c.first)
        new = np.minimum.reduceat(np.where(c.stays, c.new_dt, np.inf), c.first)
        floor_ok = c.new_worst >= np.minimum(worst[c.cand], below)
        return np.where(floor_ok, np.minimum(new, min_dt) - np.minimum(old, min_dt), -np.inf)

    # the new triangles are larger than the ones they replace: no sliver to guard against
    return _collapse(s, v, t, gain, dt_of=courant, guard=False)


def time_steps(s: WorkMesh, courant: float):
    """Δt_e (s) of every triangle of ``s`` at Courant number ``courant`` and its shortest edge's
    two vertices (m, 2): :func:`element_time_steps`."""
    return element_time_steps(s.p, s.t, s.metric, courant)


def element_time_steps(P: np.ndarray, t: np.ndarray, metric, courant: float):
    """Δt_e (s) of triangles ``t`` (m, 3) of points ``P`` (n, 2) at Courant number ``courant``
    and each one's shortest edge's two vertices (m, 2): true lengths from the projected ones
    and the grid's scale at their midpoints, depths of the vertices from the grid."""
    from ..metric.timestep import G

    used = np.unique(t.ravel())
    depth = np.zeros(len(P))
    depth[used] = np.maximum(metric.grid.sample(P[used])[0], 0.0)
    ends = np.stack([t, np.roll(t, -1, axis=1)], axis=-1)  # (m, 3, 2) edges v_i → v_i+1
    lengths = _true_lengths(metric, P[ends[..., 0]].reshape(-1, 2), P[ends[..., 1]].reshape(-1, 2)).reshape(-1, 3)
    k = np.argmin(lengths, axis=1)
    deep = depth[t].max(axis=1)
    with np.errstate(divide="ignore"):
        dt = np.where(deep > 0, courant * lengths[np.arange(len(t)), k] / np.sqrt(G * np.maximum(deep, 1e-300)),
                      np.inf)
    return dt, ends[np.arange(len(t)), k]


def _true_lengths(metric, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """True lengths (m) of segments a → b (projected), by ``metric``'s grid's scale at their
    midpoints."""
    scale = metric.grid.sample_field(metric.grid.scale[..., None], 0.5 * (a + b))[:, 0]
    return np.hypot(*(b - a).T) / scale


def _collapse(s: WorkMesh, cand: np.ndarray, target: np.ndarray, gain_of, dt_of: float | None = None,
              guard: bool = True) -> int:
    """Collapse each vertex ``cand`` (sorted, interior) onto ``target`` where that is valid
    (every kept triangle positive, no fold), ``gain_of`` (a function of the candidates'
    candidates: a namespace of their ``cand``, star rows ``tri``, ``first``, ``stays`` and
    the collapse's ``new_worst`` β and ``new_dt``, returning (len(cand),) gains) is positive and the anisotropy guard
    passes (with ``guard``); those sharing no triangle together. ``dt_of``: the Courant number
    when ``gain_of`` reads the new triangles' time steps. Returns the number made."""
    star = s.star(cand)
    tri, v, u, w, first, cnt = star.tri, star.v, star.u, star.w, star.first, star.cnt
    grp = np.repeat(np.arange(len(cand)), cnt)
    tgt = target[grp]
    gone = (u == tgt) | (w == tgt)  # the two triangles holding v–target
    two = np.add.reduceat(gone.astype(np.int64), first) == 2
    # the vertices the target already shares with v (third vertices of the gone triangles)
    other = np.where(u == tgt, w, u)
    common = np.full((len(cand), 2), -1, np.int64)
    gi = np.flatnonzero(gone)
    slot = np.zeros(len(v), np.int64)
    slot[gi[1:]] = (grp[gi[1:]] == grp[gi[:-1]]).astype(np.int64)
    common[grp[gi], np.minimum(slot[gi], 1)] = other[gi]
    stays = ~gone
    P = s.p
    ok = np.ones(len(v), bool)
    ok[stays] = signed_areas(P[tgt[stays]], P[u[stays]], P[w[stays]]) > 0
    # a new edge target–x, x not a common vertex, must not exist already: the star would fold
    x_common = (u == common[grp, 0]) | (u == common[grp, 1])
    new_edge = stays & ~x_common
    ok[new_edge] &= s.find(tgt[new_edge], u[new_edge]) < 0
    ok_v = np.logical_and.reduceat(ok, first) & two
    need = stays & ok_v[grp]
    l_tu = np.zeros(len(v))
    l_tu[need & new_edge] = segment_lengths(P[tgt[need & new_edge]], P[u[need & new_edge]], s.metric)
    # edges the target has already: to a common vertex (a kept row's u, a gone row's u)
    on_common = ok_v[grp] & ((stays & ~new_edge) | (gone & (u != tgt)))
    l_tu[on_common] = s.length(tgt[on_common], u[on_common])
    # target–w of a row is target–u of the row whose u is this row's w
    mate = star.mate
    b_new = np.full(len(v), np.inf)
    b_new[need] = beta_of(l_tu[need], s.L[star.uw[need]], l_tu[mate[need]])
    c = SimpleNamespace()
    c.cand, c.tri, c.first, c.stays = cand, tri, first, stays
    c.new_worst = np.minimum.reduceat(b_new, first)
    c.longest = np.maximum.reduceat(np.where(need & new_edge, l_tu, 0.0), first)  # of the edges made
    if dt_of is not None:
        c.new_dt = _new_time_steps(s, tgt, u, w, dt_of)
    gain = np.where(ok_v, gain_of(c), -np.inf)
    good = np.flatnonzero(gain > 0)
    if not len(good):
        return 0
    if guard:
        old = old_anisotropy(*s.sizes(tri)[:2], grp, len(cand))
        rows = np.flatnonzero(member(grp, good, len(cand)) & stays)
        keeps = keeps_anisotropy((P[tgt[rows]], P[u[rows]], P[w[rows]]),
                                 (old[0][grp[rows]], old[1][grp[rows]]), s.metric, at=EXTREME)
        passed = np.ones(len(cand), bool)
        np.logical_and.at(passed, grp[rows], keeps)
        good = good[passed[good]]
    if not len(good):
        return 0
    owners = star_owners(tri, first, cnt, good)
    pick = good[disjoint(np.argsort(-gain[good], kind="stable"), owners, len(s.t))]
    chosen = member(grp, pick, len(cand))
    drop = np.zeros(len(s.t), bool)
    drop[tri[chosen]] = True
    sel = chosen & stays
    made = sel & new_edge
    known = dict(zip(keys_of(tgt[made], u[made], s.n).tolist(), l_tu[made].tolist()))
    s.rebuilt(np.flatnonzero(~drop), np.column_stack([tgt[sel], u[sel], w[sel]]), known=known)
    return len(pick)


def _new_time_steps(s: WorkMesh, a: np.ndarray, b: np.ndarray, c: np.ndarray, courant: float) -> np.ndarray:
    """Δt (s) of triangles (a, b, c) (vertex ids, (k,) each) at Courant number ``courant``."""
    from ..metric.timestep import G

    P = s.p
    depth = np.maximum(s.metric.grid.sample(P[np.concatenate([a, b, c])])[0], 0.0).reshape(3, -1)
    lengths = np.stack([_true_lengths(s.metric, P[x], P[y]) for x, y in ((a, b), (b, c), (c, a))])
    deep = depth.max(axis=0)
    with np.errstate(divide="ignore"):
        return np.where(deep > 0, courant * lengths.min(axis=0) / np.sqrt(G * np.maximum(deep, 1e-300)), np.inf)


def tail_collapse_round(s: WorkMesh, gain_min: float, side: int) -> int:
    """Tail collapses (module docstring, 3.): each interior vertex of an element with β <
    :data:`~meshviz.core.meshing.search.TAIL` joined to the element's next vertex (``side`` 0) or the one after (1), the
    first such element of each vertex; returns the number made. ``gain_min``: the smallest gain
    in the worst β of the vertex's star."""
    poor = s.t[s.beta() < TAIL]
    v = np.concatenate([poor[:, i] for i in range(3)])
    u = np.concatenate([poor[:, (i + 1 + side) % 3] for i in range(3)])
    inner = ~s.boundary[v]
    v, first = np.unique(v[inner], return_index=True)
    if not len(v):
        return 0
    u = u[inner][first]
    old = s.worst()[v]

    def gain_of(c):
        return np.where(c.longest <= TAIL_LONG, c.new_worst - old - gain_min, -np.inf)

    return _collapse(s, v, u, gain_of)


def split_round(s: WorkMesh, below: float, gain_min: float) -> int:
    """Split the long interior edges of poor elements (module docstring, 2.); returns the number
    made. ``below`` and ``gain_min`` as for :func:`collapse_round`."""
    beta = s.beta()
    edge, t1, k1, t2, k2 = s.pairs()
    stale = s.stale["split"]
    sel = (np.minimum(beta[t1], beta[t2]) < below) & (s.L[edge] > LONG) & (stale[t1] | stale[t2])
    s.seen("split")
    t1, k1, t2, k2 = t1[sel], k1[sel], t2[sel], k2[sel]
    if not len(t1):
        return 0
    t, P = s.t, s.p
    # t1 = (p, q, a), t2 = (q, p, b); the new vertex m on p–q
    p, q, a = t[t1, k1], t[t1, (k1 + 1) % 3], t[t1, (k1 + 2) % 3]
    b = t[t2, (k2 + 2) % 3]
    m = _half_point(P[p], P[q], s.metric)
    lpm, lmq = segment_lengths(P[p], m, s.metric), segment_lengths(m, P[q], s.metric)
    lam, lbm = segment_lengths(P[a], m, s.metric), segment_lengths(P[b], m, s.metric)
    ee, L = s.ee, s.L
    lpa, laq = L[ee[t1, (k1 + 2) % 3]], L[ee[t1, (k1 + 1) % 3]]
    lqb, lbp = L[ee[t2, (k2 + 2) % 3]], L[ee[t2, (k2 + 1) % 3]]
    worst_new = np.minimum.reduce([beta_of(*x) for x in (
        (lpm, lam, lpa), (lmq, laq, lam), (lmq, lbm, lqb), (lpm, lbp, lbm))])
    gain = worst_new - np.minimum(beta[t1], beta[t2])
    g = np.flatnonzero(gain > gain_min)
    if not len(g):
        return 0
    old = old_anisotropy(*s.sizes(np.concatenate([t1[g], t2[g]]))[:2], np.tile(np.arange(len(g)), 2), len(g))
    ok = np.ones(len(g), bool)
    for tri in ((P[p[g]], m[g], P[a[g]]), (m[g], P[q[g]], P[a[g]]), (P[q[g]], m[g], P[b[g]]),
                (m[g], P[p[g]], P[b[g]])):
        ok &= keeps_anisotropy(tri, old, s.metric, at=EXTREME)
    good = g[ok]
    if not len(good):
        return 0
    pick = good[disjoint(np.argsort(-gain[good], kind="stable"), [t1[good], t2[good]], len(t))]
    n1 = s.n + len(pick)
    mid = s.n + np.arange(len(pick))
    pp, qq, aa, bb = p[pick], q[pick], a[pick], b[pick]
    new_tris = np.concatenate([np.column_stack([pp, mid, aa]), np.column_stack([mid, qq, aa]),
                               np.column_stack([qq, mid, bb]), np.column_stack([mid, pp, bb])])
    drop = np.zeros(len(t), bool)
    drop[t1[pick]] = drop[t2[pick]] = True
    known = {}
    for x, y, val in ((pp, mid, lpm), (mid, qq, lmq), (aa, mid, lam), (bb, mid, lbm)):
        known.update(zip(keys_of(x, y, n1).tolist(), val[pick].tolist()))
    s.rebuilt(np.flatnonzero(~drop), new_tris, m[pick], known=known)
    return len(pick)


def _half_point(a: np.ndarray, b: np.ndarray, metric) -> np.ndarray:
    """The point of each segment a → b ((k, 2) each) that halves its metric length, the metric
    taken constant on each half (its values at the quarter points), (k, 2)."""
    e = b - a
    n1 = np.sqrt(quadratic_form(metric.tensor_at(a + 0.25 * e), e))
    n3 = np.sqrt(quadratic_form(metric.tensor_at(a + 0.75 * e), e))
    half = 0.25 * (n1 + n3)  # half the length, in units of the whole segment
    f = np.where(n1 >= n3, half / np.maximum(n1, 1e-300), 0.5 + (half - 0.5 * n1) / np.maximum(n3, 1e-300))
    return a + f[:, None] * e
