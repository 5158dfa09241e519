"""Running the cells of a study: in this process, on a local Dask cluster, on an existing one, or (the main job's
sections without Dask) on a pool of local processes of the standard library.

A *cell* is one independent unit of a study (one bisection of closed-loop
runs, one planning solve). :func:`run_cells` calls a cell function on every
task and hands each :class:`Outcome` to a callback *as it arrives*, so a
study writes its table incrementally and loses no finished cell when a
worker, or the whole run, stops. A cell that raises becomes an outcome with
its message; a cell whose worker died too often (Dask's
``distributed.scheduler.allowed-failures``) becomes a *lost* outcome. On
Ctrl-C the pending futures are cancelled, the cluster is closed and the
``KeyboardInterrupt`` goes on to the caller.

Dask (``dask[distributed]``, the ``studies`` extra) is imported only when a
parallel or cluster run is asked for; ``workers=1`` runs the cells in order,
in this process, with the same cell function. :func:`default_runner` (``baloco
reproduce``'s sections) uses one local process per core without Dask too
(``pool``: :mod:`concurrent.futures`), so that the README's install, which has
no Dask, runs the main job on every core.
"""

from __future__ import annotations

import concurrent.futures
import importlib.util
import logging
import multiprocessing
import os
import signal
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import ExitStack, contextmanager, suppress
from dataclasses import dataclass, replace
from typing import Any, Generic, TypeVar

from ...exceptions import OptionError

SCHEDULER_ENV = "DASK_SCHEDULER_ADDRESS"
INSTALL_HINT = "install baloco[studies] (dask[distributed])"

T = TypeVar("T")
R = TypeVar("R")


@dataclass(frozen=True)
class RunnerOptions:
    """Where the cells run.

    Attributes:
        workers: Local worker processes; ``None``: one per core. 1 runs in this process.
        scheduler: Address of an existing Dask scheduler (``tcp://HOST:PORT``); overrides ``workers``.
        without_dask: True when no count was asked for and Dask is not installed, so the cells run in this
            process (:meth:`describe` says so).
        pool: True when the local workers are processes of the standard library's pool, not a Dask cluster
            (:func:`default_runner` without Dask).
    """

    workers: int | None = None
    scheduler: str | None = None
    without_dask: bool = False
    pool: bool = False

    @property
    def sequential(self) -> bool:
        """True when the cells run in order in this process."""
        return self.scheduler is None and self.local_workers == 1

    @property
    def local_workers(self) -> int:
        """Number of local worker processes."""
        return self.workers if self.workers is not None else max(os.cpu_count() or 1, 1)

    def describe(self) -> str:
        """Human-readable summary, e.g. ``local cluster of 2 workers``."""
        if self.scheduler is not None:
            return f"Dask cluster at {self.scheduler}"
        if self.without_dask:
            return f"sequential, in this process (Dask is not installed: --workers N > 1 needs it, {INSTALL_HINT})"
        if self.sequential:
            return "sequential, in this process"
        if self.pool:
            return f"local pool of {self.local_workers} processes (without Dask)"
        return f"local Dask cluster of {self.local_workers} workers"


def runner_options(
    workers: int | None = None, scheduler: str | None = None, environ: Mapping[str, str] | None = None
) -> RunnerOptions:
    """Validated options; without ``scheduler`` the ``DASK_SCHEDULER_ADDRESS`` environment variable is used.

    With neither a worker count nor a scheduler and Dask not installed, the cells run in this process
    (``without_dask``); an explicit count above 1 or a scheduler is what needs Dask.

    Raises:
        OptionError: for a worker count below 1 or an address that is not ``PROTOCOL://HOST:PORT``.
    """
    env = os.environ if environ is None else environ
    if workers is not None and workers < 1:
        raise OptionError("workers", f"expected a whole number >= 1, got {workers}")
    if scheduler is None and workers is None:
        scheduler = env.get(SCHEDULER_ENV) or None
    if scheduler is not None:
        scheme, sep, rest = scheduler.partition("://")
        if not sep or not scheme or ":" not in rest:
            raise OptionError("scheduler", f"expected an address like tcp://HOST:PORT, got {scheduler!r}")
    if scheduler is None and workers is None and not dask_installed():
        return RunnerOptions(workers=1, without_dask=True)
    return RunnerOptions(workers=workers, scheduler=scheduler)


def dask_installed() -> bool:
    """Whether ``dask.distributed`` can be imported (the ``studies`` extra)."""
    return importlib.util.find_spec("distributed") is not None


SEQUENTIAL_BELOW = 10  # cells: fewer run in this process, where starting a local cluster costs more than it saves


def default_runner(cells: int) -> RunnerOptions:
    """For ``cells`` cells: in this process below :data:`SEQUENTIAL_BELOW` cells, else one worker per core: a
    local Dask cluster (or ``$DASK_SCHEDULER_ADDRESS``) when Dask is installed, a pool of local processes when
    it is not."""
    if cells < SEQUENTIAL_BELOW:
        return RunnerOptions(workers=1)
    if not dask_installed():
        return RunnerOptions(pool=True)
    return runner_options()


@dataclass(frozen=True)
class Outcome(Generic[R]):
    """What one cell gave.

    Attributes:
        index: Position of the task in the list given to :func:`run_cells`.
        value: The cell function's return value, ``None`` when it raised or was lost.
        error: ``TYPE: message`` of what it raised; empty when it returned.
        lost: True when its workers died too often, or it was cancelled, before it finished.
        seconds: Wall time of the cell function on its worker [s]; NaN when lost.
        worker: Where it ran (``local`` or the worker's address).
    """

    index: int
    value: R | None
    error: str = ""
    lost: bool = False
    seconds: float = float("nan")
    worker: str = "local"


def _guarded(fn: Callable[[T], R], index: int, task: T) -> Outcome[R]:
    """Call ``fn(task)``, turning an exception into a failed outcome."""
    begin = time.perf_counter()
    try:
        value = fn(task)
    except Exception as exc:
        return Outcome(index, None, error=f"{type(exc).__name__}: {exc}", seconds=time.perf_counter() - begin)
    return Outcome(index, value, seconds=time.perf_counter() - begin)


def _guarded_on_worker(fn: Callable[[T], R], index: int, task: T) -> Outcome[R]:
    """:func:`_guarded` on a Dask worker, naming the worker."""
    from distributed import get_worker

    return replace(_guarded(fn, index, task), worker=str(get_worker().address))


def _require_dask() -> Any:
    try:
        import distributed
    except ImportError:
        raise OptionError(
            "workers", f"parallel or cluster execution needs Dask: {INSTALL_HINT}, or pass --workers 1"
        ) from None
    return distributed


def dask_setup(worker: Any) -> None:
    """Dask preload hook of the local workers: leave Ctrl-C to the client, which cancels and closes the cluster,
    and keep the heartbeat failures of a worker whose scheduler has just been closed off the terminal."""
    with suppress(ValueError):  # not the worker process's main thread: nothing to ignore
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    logging.getLogger("distributed.worker").addFilter(_not_a_heartbeat_failure)


def _not_a_heartbeat_failure(record: logging.LogRecord) -> bool:
    """Whether ``record`` is not a worker's "Failed to communicate with scheduler during heartbeat" (with its
    traceback): after Ctrl-C the client closes the scheduler first, and the worker's next beat fails."""
    return not record.getMessage().startswith("Failed to communicate with scheduler during heartbeat")


@contextmanager
def dask_client(options: RunnerOptions) -> Iterator[Any]:
    """A ``distributed.Client`` on the cluster of ``options``, closed (with its local cluster) on exit.

    A local cluster has ``options.local_workers`` processes of one thread, listens on 127.0.0.1 only and
    has no dashboard.
    """
    distributed = _require_dask()
    with ExitStack() as stack:
        if options.scheduler is not None:
            try:
                client = stack.enter_context(distributed.Client(options.scheduler, timeout="10s"))
            except OSError as exc:
                raise OptionError("scheduler", f"cannot reach {options.scheduler}: {exc}") from None
        else:
            cluster = stack.enter_context(
                distributed.LocalCluster(
                    n_workers=options.local_workers,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    scheduler_port=0,
                    dashboard_address=None,
                    # the scheduler's HTTP routes (health, metrics) on a free port of 127.0.0.1, no dashboard
                    scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
                    silence_logs=logging.ERROR,
                    preload=[__name__],  # runs dask_setup in each worker
                )
            )
            client = stack.enter_context(distributed.Client(cluster))
        yield client


def run_cells(
    fn: Callable[[T], R],
    tasks: Sequence[T],
    options: RunnerOptions,
    on_outcome: Callable[[Outcome[R]], None],
    client: Any = None,
) -> None:
    """Run ``fn`` on every task and call ``on_outcome`` with each outcome as it arrives.

    ``fn`` must be picklable (a module-level function or a ``functools.partial`` of one) unless the run is
    sequential. A given ``client`` is used instead of starting one.

    Raises:
        OptionError: when a parallel or cluster run is asked for and Dask is not installed.
        KeyboardInterrupt: after cancelling what was pending and closing the cluster.
    """
    if not tasks:
        return
    if client is None and options.sequential:
        for index, task in enumerate(tasks):
            on_outcome(_guarded(fn, index, task))
        return
    if client is not None:
        _run_on(client, fn, tasks, on_outcome)
        return
    if options.pool and options.scheduler is None:
        _run_in_pool(fn, tasks, options.local_workers, on_outcome)
        return
    with dask_client(options) as own:
        _run_on(own, fn, tasks, on_outcome)


def _run_on(client: Any, fn: Callable[[T], R], tasks: Sequence[T], on_outcome: Callable[[Outcome[R]], None]) -> None:
    distributed = _require_dask()
    futures = [client.submit(_guarded_on_worker, fn, index, task, pure=False) for index, task in enumerate(tasks)]
    index_of = {future.key: index for index, future in enumerate(futures)}
    try:
        for future in distributed.as_completed(futures):
            try:
                outcome: Outcome[R] = future.result()
            except (distributed.KilledWorker, concurrent.futures.CancelledError) as exc:
                outcome = Outcome(index_of[future.key], None, error=f"{type(exc).__name__}: {exc}", lost=True)
            except Exception as exc:  # the cell never ran: e.g. a worker that cannot unpickle (import) it
                outcome = Outcome(index_of[future.key], None, error=f"{type(exc).__name__}: {exc}")
            future.release()
            on_outcome(outcome)
    except BaseException:
        client.cancel(futures)
        raise


def _ignore_interrupt() -> None:
    """Initializer of a pool's processes: Ctrl-C is the parent's to handle (it stops the pool)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run_in_pool(
    fn: Callable[[T], R], tasks: Sequence[T], workers: int, on_outcome: Callable[[Outcome[R]], None]
) -> None:
    """:func:`run_cells` on ``workers`` fresh local processes (``spawn``); a cell whose process died is lost.
    On any exception (Ctrl-C) the pending cells are cancelled and the processes stopped."""
    before = set(multiprocessing.active_children())
    pool = concurrent.futures.ProcessPoolExecutor(
        workers, mp_context=multiprocessing.get_context("spawn"), initializer=_ignore_interrupt
    )
    futures = {pool.submit(_guarded, fn, index, task): index for index, task in enumerate(tasks)}
    try:
        for future in concurrent.futures.as_completed(futures):
            try:
                outcome: Outcome[R] = future.result()
            except concurrent.futures.process.BrokenProcessPool as exc:
                outcome = Outcome(futures[future], None, error=f"{type(exc).__name__}: {exc}", lost=True)
            except Exception as exc:  # the cell never ran: e.g. a process that cannot unpickle (import) it
                outcome = Outcome(futures[future], None, error=f"{type(exc).__name__}: {exc}")
            on_outcome(outcome)
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        for process in set(multiprocessing.active_children()) - before:  # the pool's: a cell may run for long
            process.terminate()
        raise
    pool.shutdown()
