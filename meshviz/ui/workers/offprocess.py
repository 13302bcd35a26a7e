"""The explorer's meshing jobs, run in a child process of their own (:func:`meshviz.core.executor.stream`).

A job thread of the window (:mod:`meshviz.ui.workers.meshrunner`) would share the window's
interpreter with the drawing, the metric layers and the other job: its Python work (the boundary,
the coast fit, the optimiser, the gauges) would wait for theirs. Forked, it runs beside them on
the other core; only its progress events and its result come back, pickled.

What comes back is made light first (:func:`portable`): the prepared bathymetry and the metric
fields (the projected grid, tens of MB) stay out, and :func:`restored` puts the window's own back,
so that ``result.prepared is window.prepared`` holds as for a job run in a thread.
"""

from __future__ import annotations

import dataclasses
import threading

from meshviz.core.executor import stream


def _unlocked(prepared) -> None:
    """A fork copies a lock held by another thread of the window as held, and the child would
    wait on it for ever: give the child's copies fresh ones — the prepared bathymetry's metric
    cache lock, and the lock every ``functools.cached_property`` of meshviz's classes holds while
    it computes (Python 3.11 keeps one per property, shared by all instances: a metric map being
    computed by the window's metric worker at the fork would hold ``sizes_on_grid``'s)."""
    import functools
    import sys

    object.__setattr__(prepared, "_lock", threading.Lock())
    for name, module in list(sys.modules.items()):
        if not name.startswith("meshviz.") or module is None:
            continue
        for cls in vars(module).values():
            if isinstance(cls, type) and cls.__module__ == name:
                for attr in vars(cls).values():
                    if isinstance(attr, functools.cached_property) and hasattr(attr, "lock"):
                        attr.lock = threading.RLock()


def portable(result):
    """``result`` (a RunResult or a ViewResult) without what the window already holds: the
    prepared bathymetry, the metric fields and the base run of a view."""
    out = dataclasses.replace(result, prepared=None, metric=None, mesher_metric=None)
    if hasattr(out, "base"):
        out = dataclasses.replace(out, base=None)
    return out


def restored(result, prepared, base=None):
    """:func:`portable`'s inverse in the window: its ``prepared``, the metrics of the result's
    parameters from it (cached there), and the ``base`` run of a view."""
    p = result.params
    metric = prepared.metric(p.metric)
    mesher = prepared.metric(p.metric, p.tides) if p.tides.enabled else metric
    out = dataclasses.replace(result, prepared=prepared, metric=metric, mesher_metric=mesher)
    if hasattr(out, "base"):
        out = dataclasses.replace(out, base=base)
    return out


def _cold(prepared, params, tiling):
    """In the child: a cold run of the whole sea."""
    from meshviz.core.pipeline import iter_run

    _unlocked(prepared)
    return portable((yield from iter_run(prepared, params, tiling=tiling)))


def _warm(previous, params, tiling):
    """In the child: a warm remesh of the whole sea from ``previous``."""
    from meshviz.core.remesh import iter_warm

    _unlocked(previous.prepared)
    return portable((yield from iter_warm(previous, params, tiling=tiling)))


def _view(base, params, box):
    """In the child: the sea in ``box`` meshed first."""
    from meshviz.core.remesh import iter_view_first

    _unlocked(base.prepared)
    return portable((yield from iter_view_first(base, params, box, inline=True)))  # the child is the killable unit


def cold_job(prepared, params, tiling, cancel):
    """A cold run of the whole sea in a child; yields its events, returns the RunResult (with
    ``prepared`` and the metrics restored)."""
    return restored((yield from stream(_cold, (prepared, params, tiling), cancel)), prepared)


def warm_job(previous, params, tiling, cancel):
    """A warm remesh of the whole sea from ``previous`` in a child (see :func:`cold_job`)."""
    prepared = previous.prepared
    return restored((yield from stream(_warm, (previous, params, tiling), cancel)), prepared)


def view_job(base, params, box, cancel):
    """The sea in ``box`` meshed first from ``base`` (a RunResult) in a child; returns the
    ViewResult with its base run restored."""
    result = yield from stream(_view, (base, params, box), cancel)
    return restored(result, base.prepared, base)
