"""Where MMG2D runs: one killable child process per call, serially or on a Dask cluster.

MMG2D holds the GIL-free C stack for the whole of a pass and installs its own signal handlers
(a Ctrl-C prints "Unexpected error: Program killed" and exits 1), so a pass run in the caller's
process can be neither cancelled nor interrupted cleanly. Every pass therefore runs in a child:

* :func:`call` forks one child for one function call, in its own process group (the terminal's
  Ctrl-C reaches only the parent) with the parent's death signalled to it (Linux
  ``PR_SET_PDEATHSIG``), and waits for its pickled result while yielding the elapsed time every
  ``tick`` seconds (heartbeats) and polling ``cancel``. Cancel, ``KeyboardInterrupt`` or any
  error in the parent kills the child (SIGKILL) and reaps it before the exception propagates, so
  no child is ever left running. ``fork`` keeps the inputs shared copy-on-write: only the result
  is pickled.
* :class:`SerialExecutor` runs independent tasks one after the other, each through :func:`call`.
  It never imports dask.
* :class:`DaskExecutor` submits them to a ``dask.distributed`` cluster: a :class:`LocalCluster`
  of processes (the default) or an existing scheduler (``tcp://HOST:PORT``). dask is imported only
  when one is created, and is installed by the ``parallel`` extra (``pip install
  'meshviz[parallel]'``): without it a tiled run on more than one worker fails with a
  :class:`~meshviz.core.errors.MeshvizError` naming the extra. Cancel sets a cluster-wide
  :class:`distributed.Event` that tasks poll (their
  own MMG2D passes run through :func:`call` too), and cancels the futures not yet started.

Both executors yield, in completion order, ``(index, result)`` pairs, and ``Tick`` heartbeats in
between; callers sort by index so that results never depend on completion order.
"""

from __future__ import annotations

import os
import pickle
import select
import signal
import time
import traceback
import uuid
from dataclasses import dataclass
from typing import Any, Callable, Generator, Iterable, Sequence

import numpy as np

from .errors import Cancelled, MeshvizError

#: Seconds between heartbeats while a child or a cluster task runs.
TICK = 0.5
#: Seconds a Dask cluster may go without any worker before a run on it fails.
LOST_AFTER = 30.0


@dataclass(frozen=True)
class Tick:
    """A heartbeat: ``seconds`` of wall time since the call or the batch started."""

    seconds: float


class ChildError(MeshvizError):
    """A child process died without a result (killed by the system, out of memory, a crash)."""


def _pdeathsig() -> None:
    """Ask Linux to SIGKILL this process when its parent dies (no orphan keeps running MMG2D)."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):  # not Linux: the parent still kills it on every exit path
        pass


def _child_main(wfd: int, fn: Callable, args: tuple, mask=None, body: Callable | None = None) -> None:
    try:
        os.setpgid(0, 0)  # out of the terminal's foreground group: Ctrl-C goes to the parent only
        _pdeathsig()
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        # The parent's Python handlers must not run here (they would unwind the parent's
        # stack in this copy of it); then let through what the fork held.
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        signal.signal(signal.SIGHUP, signal.SIG_DFL)
        if mask is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        if body is not None:  # :func:`stream`'s child sends its own frames
            body()
            os.close(wfd)
            return
        try:
            payload = ("ok", fn(*args))
        except BaseException as exc:  # noqa: BLE001 — everything goes back to the parent
            try:
                pickle.dumps(exc)
                payload = ("err", exc)
            except Exception:  # an unpicklable exception: send its text
                payload = ("err", MeshvizError(f"{type(exc).__name__}: {exc}"))
            payload = (*payload, traceback.format_exc(limit=6))
        data = pickle.dumps(payload, protocol=pickle.HIGHEST_PROTOCOL)
        view = memoryview(data)
        while view:
            n = os.write(wfd, view[: 1 << 24])
            view = view[n:]
        os.close(wfd)
    finally:
        os._exit(0)


def _kill(pid: int) -> None:
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    try:
        os.waitpid(pid, 0)
    except ChildProcessError:
        pass


#: Signals held while forking: one landing in a fork hook (Python code that os.fork runs)
#: raises there, where Python ignores the exception, and the stop would be lost.
_HELD = {signal.SIGINT, signal.SIGTERM, signal.SIGHUP}


def _spawn(fn: Callable, args: Sequence) -> tuple[int, int]:
    rfd, wfd = os.pipe()
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
    pid = os.fork()
    if pid == 0:  # pragma: no cover — the child (coverage cannot see it)
        os.close(rfd)
        _child_main(wfd, fn, tuple(args), mask)
    signal.pthread_sigmask(signal.SIG_SETMASK, mask)  # a held stop is raised here, in plain code
    os.close(wfd)
    return pid, rfd


def fork_map(fn: Callable, arg_list: Sequence[Sequence], cancel: Callable[[], bool] | None = None,
             tick: float = TICK) -> Generator[Tick, None, list]:
    """Run ``fn(*args)`` for every ``args`` at once, each in a killable child; yields
    :class:`Tick`, returns the results in order (see :func:`call`)."""
    t0 = time.perf_counter()
    kids = []
    chunks: dict[int, list] = {}
    open_fds: dict[int, int] = {}
    reaped = set()
    try:
        for i, args in enumerate(arg_list):
            pid, rfd = _spawn(fn, args)
            kids.append(pid)
            chunks[i] = []
            open_fds[rfd] = i
        while open_fds:
            ready, _, _ = select.select(list(open_fds), [], [], tick)
            for fd in ready:
                chunk = os.read(fd, 1 << 24)
                if chunk:
                    chunks[open_fds[fd]].append(chunk)
                else:
                    i = open_fds.pop(fd)
                    os.close(fd)
                    os.waitpid(kids[i], 0)
                    reaped.add(i)
            if not ready:
                if cancel is not None and cancel():
                    raise Cancelled("meshing cancelled")
                yield Tick(time.perf_counter() - t0)
    finally:
        for fd in open_fds:
            os.close(fd)
        for i, pid in enumerate(kids):
            if i not in reaped:  # cancel, Ctrl-C, GeneratorExit, any error: never leave one running
                _kill(pid)
    out = []
    for i in range(len(kids)):
        if not chunks[i]:
            raise ChildError(f"a child process ({getattr(fn, '__name__', 'task')}) died without a result "
                             "(killed, or out of memory?)")
        status, value, *rest = pickle.loads(b"".join(chunks[i]))
        if status == "err":
            if rest and hasattr(value, "add_note"):  # where in the child it happened
                value.add_note("in the child process:\n" + rest[0])
            raise value
        out.append(value)
    return out


def _stream_main(wfd: int, gen_fn: Callable, args: tuple, mask=None) -> None:
    """The child of :func:`stream`: each item of ``gen_fn(*args)`` and then its value (or its
    exception), pickled, each frame prefixed with its length."""
    def send(obj) -> None:
        data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
        view = memoryview(len(data).to_bytes(8, "little") + data)
        while view:
            view = view[os.write(wfd, view[: 1 << 24]):]

    def run() -> None:
        gen = gen_fn(*args)
        while True:
            try:
                item = next(gen)
            except StopIteration as stop:
                send(("ok", stop.value))
                return
            send(("item", item))

    _child_main(wfd, None, (), mask, body=lambda: _guarded(run, send))


def _guarded(run: Callable, send: Callable) -> None:
    try:
        run()
    except BaseException as exc:  # noqa: BLE001 — everything goes back to the parent
        try:
            pickle.dumps(exc)
        except Exception:  # an unpicklable exception: send its text
            exc = MeshvizError(f"{type(exc).__name__}: {exc}")
        send(("err", exc, traceback.format_exc(limit=6)))


def stream(gen_fn: Callable, args: Sequence = (), cancel: Callable[[], bool] | None = None,
           tick: float = TICK) -> Generator[Any, None, Any]:
    """Run the generator ``gen_fn(*args)`` in a killable child process, yielding its items here
    as they come and returning its value: a whole job (a run, a remesh) off this process, so
    that its Python work does not compete for this process's interpreter (the explorer's GUI).

    Items and the value travel pickled (the arguments are inherited by the fork). Cancel (polled
    every ``tick`` s while no item comes), closing the generator or any error here kills the
    child and its own children; the child's exception is raised here; :class:`ChildError` if it
    died without a value.
    """
    rfd, wfd = os.pipe()
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
    pid = os.fork()
    if pid == 0:  # pragma: no cover — the child
        os.close(rfd)
        _stream_main(wfd, gen_fn, tuple(args), mask)
    signal.pthread_sigmask(signal.SIG_SETMASK, mask)
    os.close(wfd)
    buf = bytearray()
    reaped = False
    try:
        while True:
            ready, _, _ = select.select([rfd], [], [], tick)
            if not ready:
                if cancel is not None and cancel():
                    raise Cancelled("meshing cancelled")
                continue
            chunk = os.read(rfd, 1 << 24)
            if not chunk:
                os.waitpid(pid, 0)
                reaped = True
                raise ChildError(f"the child process ({getattr(gen_fn, '__name__', 'job')}) died without a "
                                 "result (killed, or out of memory?)")
            buf += chunk
            while len(buf) >= 8 and len(buf) >= 8 + int.from_bytes(buf[:8], "little"):
                n = int.from_bytes(buf[:8], "little")
                msg = pickle.loads(bytes(buf[8:8 + n]))
                del buf[:8 + n]
                if msg[0] == "item":
                    yield msg[1]
                    if cancel is not None and cancel():
                        raise Cancelled("meshing cancelled")
                    continue
                os.waitpid(pid, 0)
                reaped = True
                if msg[0] == "err":
                    exc = msg[1]
                    if hasattr(exc, "add_note"):
                        exc.add_note("in the child process:\n" + msg[2])
                    raise exc
                return msg[1]
    finally:
        os.close(rfd)
        if not reaped:  # its MMG2D children die with it (PR_SET_PDEATHSIG)
            _kill(pid)


def call(fn: Callable, args: Sequence = (), cancel: Callable[[], bool] | None = None,
         tick: float = TICK) -> Generator[Tick, None, Any]:
    """Run ``fn(*args)`` in a killable child process; yields :class:`Tick`, returns its result.

    ``fn`` and its result must be picklable only on the way back (the child is forked, so
    arguments are inherited). Raises :class:`Cancelled` when ``cancel()`` turns True (polled
    every ``tick`` s), the child's own exception if it raised, :class:`ChildError` if it died.
    """
    return (yield from fork_map(fn, [args], cancel, tick))[0]


def parallel_ranges(fn: Callable, n: int, workers: int | None = None, minimum: int = 200_000):
    """``fn(start, stop)`` over [0, n) split into ``workers`` contiguous ranges run in forked
    children (inputs shared copy-on-write), results in order; one in-process call when ``n`` is
    below ``minimum`` or one core is available."""
    w = workers or os.cpu_count() or 1
    if w <= 1 or n < minimum:
        return [fn(0, n)]
    edges = np.linspace(0, n, w + 1).astype(int)
    gen = fork_map(fn, [(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:])])
    while True:
        try:
            next(gen)
        except StopIteration as stop:
            return stop.value


def run_inline(fn: Callable, args: Sequence = (), cancel=None, tick: float = TICK) -> Generator[Tick, None, Any]:
    """Same interface as :func:`call`, in this process (for code already inside a child)."""
    return fn(*args)
    yield  # pragma: no cover — makes this a generator


class SerialExecutor:
    """Independent tasks one after the other, each in a killable child (:func:`call`).

    Never imports dask. ``workers`` is 1.
    """

    workers = 1
    address = "serial"

    def run(self, fn: Callable, tasks: Sequence[tuple], cancel: Callable[[], bool] | None = None,
            tick: float = TICK) -> Generator[Tick | tuple[int, Any], None, None]:
        """Yield :class:`Tick` heartbeats and ``(index, result)`` of ``fn(*tasks[index])``."""
        t0 = time.perf_counter()
        for i, args in enumerate(tasks):
            if cancel is not None and cancel():
                raise Cancelled("meshing cancelled")
            gen = call(fn, (*args, None), cancel, tick)
            while True:
                try:
                    next(gen)
                except StopIteration as stop:
                    result = stop.value
                    break
                yield Tick(time.perf_counter() - t0)
            yield i, result

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


#: The extra that installs dask.distributed (pyproject.toml).
PARALLEL_EXTRA = "meshviz[parallel]"


def _distributed(what: str, *names: str) -> tuple:
    """``names`` from :mod:`distributed`, or a MeshvizError saying that ``what`` needs the
    :data:`PARALLEL_EXTRA`, when dask.distributed is not installed."""
    try:
        import distributed
    except ImportError:
        hint = "" if what == "--scheduler" else " (or --workers 1 to mesh the tiles one after the other)"
        raise MeshvizError(f"{what} needs dask.distributed, which is not installed: "
                           f"pip install '{PARALLEL_EXTRA}'{hint}") from None
    return tuple(getattr(distributed, n) for n in names)


class DaskExecutor:
    """Tasks on a ``dask.distributed`` cluster.

    Parameters
    ----------
    workers : int
        Worker processes of the local cluster (one thread each); ignored with ``scheduler``.
    scheduler : str or None
        Address of an existing scheduler (``tcp://HOST:PORT``, e.g. from dask-jobqueue); None
        starts a :class:`distributed.LocalCluster` of processes on this machine.
    lost_after : float or None
        Seconds without any worker after which a run fails (default :data:`LOST_AFTER`).
    """

    def __init__(self, workers: int = 2, scheduler: str | None = None, lost_after: float | None = None):
        what = "--scheduler" if scheduler else f"meshing tiles on {workers} workers"
        Client, LocalCluster = _distributed(what, "Client", "LocalCluster")
        self.cluster = None
        try:
            if scheduler:
                try:
                    self.client = Client(scheduler, timeout="20s")
                except ValueError as exc:  # e.g. an unknown address scheme (foo://...)
                    raise MeshvizError(f"bad Dask scheduler address {scheduler}: {exc}") from None
            else:
                # Local workers are not daemons, so their tasks may fork MMG2D children.
                import dask

                with dask.config.set({"distributed.worker.daemon": False,
                                      "distributed.admin.system-monitor.gil.enabled": False}):
                    self.cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                                dashboard_address=":0", silence_logs=50)
                self.client = Client(self.cluster)
        except OSError as exc:
            raise MeshvizError(f"cannot reach the Dask scheduler {scheduler}: {exc}") from None
        self.address = scheduler or self.cluster.scheduler_address
        self._lost_since = None
        self.lost_after = LOST_AFTER if lost_after is None else float(lost_after)
        self.workers = max(1, len(self.client.scheduler_info().get("workers", {})) or workers)

    def run(self, fn: Callable, tasks: Sequence[tuple], cancel: Callable[[], bool] | None = None,
            tick: float = TICK) -> Generator[Tick | tuple[int, Any], None, None]:
        """Submit every task; yield :class:`Tick` heartbeats and ``(index, result)`` as they finish."""
        from distributed import Event, as_completed

        t0 = time.perf_counter()
        name = f"meshviz-cancel-{uuid.uuid4().hex}"
        event = Event(name, client=self.client)
        import warnings

        with warnings.catch_warnings():  # each task carries its own sub-grid, on purpose
            warnings.filterwarnings("ignore", message="Sending large graph")
            futures = [self.client.submit(fn, *args, name, key=f"meshviz-task-{i}-{name}", pure=False)
                       for i, args in enumerate(tasks)]
        index = {f.key: i for i, f in enumerate(futures)}
        finished = False
        try:
            pending = as_completed(futures, with_results=False)
            left = len(futures)
            while left:
                batch = []
                try:
                    batch = pending.next_batch(block=False)
                except StopIteration:
                    break
                if not batch:
                    if cancel is not None and cancel():
                        raise Cancelled("meshing cancelled")
                    self._check_workers()
                    time.sleep(min(tick, 0.1))
                    yield Tick(time.perf_counter() - t0)
                    continue
                for f in batch:
                    left -= 1
                    if f.status == "error":
                        exc = f.exception()
                        raise exc if isinstance(exc, MeshvizError) else MeshvizError(
                            f"a tile task failed: {type(exc).__name__}: {exc}")
                    if f.status == "cancelled":
                        self._check_scheduler()
                        raise Cancelled("meshing cancelled")
                    yield index[f.key], f.result()
                    f.release()
            finished = True
        finally:
            if not finished:  # cancel, Ctrl-C or an error: stop the running tasks' MMG2D children
                try:
                    event.set()
                    self.client.cancel(futures, force=True)
                except Exception:  # noqa: BLE001 — the cluster may already be gone
                    pass

    def _check_scheduler(self) -> None:
        """MeshvizError when the client has lost its scheduler: it cancels every future the
        moment the connection drops (status "connecting", then "closed"), which is no user's
        cancel, and the run cannot resume."""
        if self.client.status != "running":
            raise MeshvizError(
                f"lost the Dask scheduler {self.address}: the connection dropped and its tasks "
                "were cancelled (nothing was written); start the scheduler again, or mesh "
                "without --scheduler")

    def _check_workers(self) -> None:
        """Raise MeshvizError when the cluster has had no worker for ``lost_after`` s
        (:data:`LOST_AFTER` by default).

        The scheduler keeps the tasks of a lost worker and gives them to the next one that
        connects, so a worker restarted (by its nanny, or by hand) within that time resumes the
        run; without this check a run whose last worker died waited forever. Reads the client's
        copy of the scheduler's state, refreshed every 2 s: no round trip.
        """
        now = time.monotonic()
        workers = self.client.scheduler_info().get("workers", {})
        if workers:
            self._lost_since = None
            return
        if self._lost_since is None:
            self._lost_since = now
        elif now - self._lost_since > self.lost_after:
            raise MeshvizError(
                f"all Dask workers were lost: {self.address} has had none for {self.lost_after:.0f} s "
                "(a worker that reconnects in that time resumes the run)")

    def close(self) -> None:
        try:
            self.client.close()
        finally:
            if self.cluster is not None:
                self.cluster.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def check_scheduler(address: str, timeout: float = 10.0) -> int:
    """Connect to the Dask scheduler at ``address`` and return its number of workers; a
    MeshvizError naming the address when it cannot be reached in ``timeout`` s. The command line
    calls it before anything is loaded, so that a wrong address fails at once whatever the job."""
    (Client,) = _distributed("--scheduler", "Client")
    try:
        client = Client(address, timeout=f"{timeout:g}s")
    except ValueError as exc:  # e.g. an unknown address scheme (foo://...)
        raise MeshvizError(f"bad Dask scheduler address {address}: {exc}") from None
    except (OSError, TimeoutError) as exc:
        raise MeshvizError(f"cannot reach the Dask scheduler {address}: {exc}") from None
    try:
        return len(client.scheduler_info().get("workers", {}))
    finally:
        client.close()


def cancel_from_event(name: str | None) -> Callable[[], bool] | None:
    """Inside a task: a ``cancel()`` polling the Dask event ``name`` (None outside Dask)."""
    if not name:
        return None
    from distributed import Event

    event = Event(name)
    last = [0.0, False]

    def cancel() -> bool:
        now = time.monotonic()
        if not last[1] and now - last[0] > 0.25:  # one scheduler round trip per 0.25 s at most
            last[0] = now
            try:
                last[1] = event.is_set()
            except Exception:  # noqa: BLE001 — scheduler gone: stop
                last[1] = True
        return last[1]

    return cancel


def make_executor(workers: int | None = None, scheduler: str | None = None):
    """:class:`SerialExecutor` for one worker and no scheduler, else :class:`DaskExecutor`.

    ``workers`` None means the number of cores of this machine.
    """
    if scheduler:
        return DaskExecutor(scheduler=scheduler)
    n = (os.cpu_count() or 1) if workers is None else int(workers)
    if n <= 1:
        return SerialExecutor()
    return DaskExecutor(workers=n)


def drain_ticks(gen: Iterable) -> list:
    """Run an executor generator to the end (no heartbeats): results sorted by index."""
    out = [item for item in gen if not isinstance(item, Tick)]
    return [r for _, r in sorted(out, key=lambda t: t[0])]
