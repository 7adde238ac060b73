"""Flying the cases of a study: serially in this process, or in chunks on a Dask cluster.

The default cluster is an embedded `LocalCluster` (worker processes on 127.0.0.1, one thread
each, dashboard off unless asked), closed when the study is done; an existing cluster is used
by its scheduler address. Every worker loads the compiled kernels once (built ahead of time, or
numba's from its disk cache) before its first case (a worker plugin), never once per case.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import CancelledError
from dataclasses import dataclass

import pyarrow as pa
from distributed.client import ClosedClientError
from distributed.diagnostics.plugin import WorkerPlugin

from ..core.errors import NotFinishedError, TetherVizError
from ..core.maneuver import simulate
from ..core.params import Maneuver
from ..design import SizingError, size_tether, trim_alpha0
from ._spec import StudySpec
from ._table import ENGINE_LOST, StudyTable, error_columns, first_line, result_columns, schema_for

CONNECT_TIMEOUT_S = 10.0  # an existing scheduler that has not answered by then is unreachable
POLL_S = 0.02  # how often a running study looks at its cancel callable
CHUNKS_PER_WORKER = 8  # enough chunks that the last ones leave no worker idle for long at the end
MAX_CHUNK = 50  # cases per task at most: a progress report every ~0.25 s of rigid maneuvers per worker
# The cluster failing, not a case: a future cancelled by a client that lost its scheduler, a broken connection,
# a client closed after it gave up reconnecting.
ENGINE_FAILURES = (CancelledError, OSError, ClosedClientError)
UNKNOWN_REASON = "unknown"  # what a future cancelled without a reason gives as one (e.g. by a client closing)
# What a case may raise and still be a row: bad inputs, trim or sizing that fails, integration that fails,
# and the numerical errors of scipy's root finders on degenerate cases.
CASE_ERRORS = (TetherVizError, ValueError, ArithmeticError)
DESIGN_RTOL = 1e-4  # trim and size together: the diameter settled (F_max then within 2e-4 of the breaking load)
MAX_DESIGN_ROUNDS = 8
# Two dask defaults that cost a CPU-bound study 10-30 % of its speed, off in the embedded cluster: the statistical
# profiler samples the running task's stack every 10 ms (holding the GIL), and MALLOC_TRIM_THRESHOLD_ returns freed
# memory to the OS eagerly (good for big arrays held long, slow for the many small arrays of a maneuver).
EMBEDDED_WORKER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
}


class EngineError(TetherVizError):
    """The cluster cannot be reached or has no workers."""


class EngineLost(EngineError, NotFinishedError):
    """The cluster was lost part way through work that needs every case (the reproduction's report)."""


@dataclass(frozen=True)
class StudyProgress:
    """What a progress callback receives after every chunk."""

    done: int
    total: int
    elapsed_s: float

    @property
    def rate_per_s(self) -> float:
        return self.done / self.elapsed_s if self.elapsed_s > 0 else 0.0

    @property
    def eta_s(self) -> float:
        rate = self.rate_per_s
        return (self.total - self.done) / rate if rate > 0 else math.inf


ProgressCallback = Callable[[StudyProgress], None]
CancelCallable = Callable[[], bool]


def fly_design(maneuver: Maneuver, trim: bool, size: bool):
    """Fly one case: trimmed and/or sized first when asked (or sized when the preset says auto_size).

    With both, trim and size alternate (each trim on the branch of the first, by its alpha at closest
    approach) until the diameter settles to DESIGN_RTOL; a last trim at that diameter makes e_f = e_t,
    with F_max within the break tolerance of the breaking load.
    """
    size = size or maneuver.auto_size
    current = maneuver.replace(auto_size=False) if maneuver.auto_size else maneuver  # a replace re-validates: 4 %
    if not (trim and size):
        if trim:
            return trim_alpha0(current).result
        return size_tether(current).result if size else simulate(current)
    branch = None
    for _ in range(MAX_DESIGN_ROUNDS):
        trimmed = trim_alpha0(current, alpha_min_deg=branch)
        branch = trimmed.result.summary.alpha_min_deg
        sized = size_tether(trimmed.maneuver)
        change = abs(sized.diameter_m - current.tether_diameter_m) / sized.diameter_m
        current = sized.maneuver
        if change < DESIGN_RTOL:
            return trim_alpha0(current, alpha_min_deg=branch).result
    raise SizingError(
        f"tether_diameter_m: trim and size did not settle in {MAX_DESIGN_ROUNDS} rounds "
        f"(last change {change:.2e}, allowed {DESIGN_RTOL:g})"
    )


def fly_case(spec: StudySpec, index: int) -> dict:
    """One row: the case's inputs and results, or its error (a draw that cannot be made has no inputs).
    Never raises for a failed case."""
    started = time.perf_counter()
    row: dict[str, object] = {"case": index}
    try:
        inputs = spec.case_inputs(index)
        row.update(inputs)
        row.update(result_columns(fly_design(spec.base.replace(**inputs), spec.trim, spec.size)))
    except CASE_ERRORS as exc:
        row.update(error_columns(exc))
    row["compute_time_s"] = time.perf_counter() - started
    return row


def fly_cases(spec: StudySpec, start: int, stop: int) -> pa.Table:
    """The task a worker runs: cases start..stop-1 as a table (columnar: cheap to send back)."""
    return pa.Table.from_pylist([fly_case(spec, i) for i in range(start, stop)], schema=schema_for(spec))


def failed_cases(spec: StudySpec, start: int, stop: int, exc: BaseException) -> pa.Table:
    """Rows for a chunk the cluster could not run at all (e.g. its workers kept dying)."""
    rows = [{"case": i, **_inputs_if_drawn(spec, i), **error_columns(exc)} for i in range(start, stop)]
    return pa.Table.from_pylist(rows, schema=schema_for(spec))


def _inputs_if_drawn(spec: StudySpec, index: int) -> dict:
    try:
        return spec.case_inputs(index)
    except CASE_ERRORS:  # its own error is not known here: the chunk's is the row's
        return {}


def warm_up() -> float:
    """Load (or, the first time on a machine, compile) the kernels; seconds it took."""
    started = time.perf_counter()
    simulate(Maneuver(output_step_s=50.0))
    return time.perf_counter() - started


def kernel_cache_stats() -> dict[str, int]:
    """In this process: whether the kernels built ahead of time run ("ahead_of_time": 1), and else how
    many signatures of numba's JIT kernels were loaded from its disk cache and how many compiled."""
    from ..core import _compiled

    if _compiled.kind() == _compiled.AHEAD_OF_TIME:
        return {"ahead_of_time": 1, "loaded": 0, "compiled": 0}
    from ..core import _kernels

    dispatchers = [v for v in vars(_kernels).values() if hasattr(v, "stats") and hasattr(v, "signatures")]
    return {
        "ahead_of_time": 0,
        "loaded": sum(sum(d.stats.cache_hits.values()) for d in dispatchers),
        "compiled": sum(sum(d.stats.cache_misses.values()) for d in dispatchers),
    }


def default_workers() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def default_chunk_size(cases: int, workers: int) -> int:
    return max(1, min(MAX_CHUNK, math.ceil(cases / (max(1, workers) * CHUNKS_PER_WORKER))))


def _assemble(spec: StudySpec, tables: list[pa.Table], stopped: str) -> StudyTable:
    table = pa.concat_tables([pa.Table.from_pylist([], schema=schema_for(spec)), *tables])
    table = table.sort_by("case").combine_chunks()
    return StudyTable(table, spec, complete=not stopped and table.num_rows == spec.cases, stopped=stopped)


class SerialEngine:
    """Cases one after another in this process: the reference, and the path for tiny studies."""

    workers = 1
    dashboard_link = None

    def run(
        self,
        spec: StudySpec,
        chunk_size=None,
        progress: ProgressCallback | None = None,
        cancel: CancelCallable | None = None,
    ) -> StudyTable:
        started = time.perf_counter()
        rows, stopped = [], ""
        if progress:
            progress(StudyProgress(0, spec.cases, 0.0))
        try:
            for index in range(spec.cases):
                if cancel is not None and cancel():
                    stopped = "cancelled"
                    break
                rows.append(fly_case(spec, index))
                if progress:
                    progress(StudyProgress(len(rows), spec.cases, time.perf_counter() - started))
        except KeyboardInterrupt:
            stopped = "interrupted"
        return _assemble(spec, [pa.Table.from_pylist(rows, schema=schema_for(spec))], stopped)


class _WarmUp(WorkerPlugin):
    """Worker plugin: every worker, also one that joins later, loads the kernels before its first case.

    Workers of the embedded cluster also ignore SIGINT: a Ctrl-C at the terminal reaches the whole
    process group, and it is the study (in the main process) that stops them, cleanly.
    """

    name = "tetherviz-warm-up"

    def __init__(self, ignore_interrupt: bool = False):
        self.ignore_interrupt = ignore_interrupt

    def setup(self, worker):
        if self.ignore_interrupt and threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        warm_up()


class DaskEngine:
    """Chunks of cases as tasks on a Dask cluster, gathered as they complete.

    A chunk that raised, or whose workers kept dying, becomes error rows (its cases' own failure). The cluster
    failing (its scheduler lost: every future cancelled, or a broken connection) stops the study instead: the
    finished rows come back marked incomplete, "engine lost: ...", and no row stands for a case never flown.
    """

    def __init__(self, client, dashboard: bool = False, embedded: bool = False):
        self.client = client
        self.dashboard_link = client.dashboard_link if dashboard else None
        client.register_plugin(_WarmUp(ignore_interrupt=embedded))

    @property
    def workers(self) -> int:
        return len(self.client.scheduler_info().get("workers", {})) or 1

    def run(
        self,
        spec: StudySpec,
        chunk_size: int | None = None,
        progress: ProgressCallback | None = None,
        cancel: CancelCallable | None = None,
    ) -> StudyTable:
        from distributed import as_completed

        started = time.perf_counter()
        size = chunk_size or default_chunk_size(spec.cases, self.workers)
        bounds = [(start, min(start + size, spec.cases)) for start in range(0, spec.cases, size)]
        starts, stops = [b[0] for b in bounds], [b[1] for b in bounds]
        try:
            futures = self.client.map(fly_cases, [spec] * len(bounds), starts, stops, pure=False)
        except ENGINE_FAILURES as exc:  # the scheduler was lost before the study began
            return _assemble(spec, [], engine_lost(exc, 0, spec.cases))
        gathered = _Gathered(spec, {f.key: b for f, b in zip(futures, bounds, strict=True)})
        stopped = ""
        if progress:
            progress(StudyProgress(0, spec.cases, 0.0))
        pending = as_completed(futures)
        try:
            while not pending.is_empty():
                if cancel is not None and cancel():
                    stopped = "cancelled"
                    break
                batch = pending.next_batch(block=False)
                if not batch:
                    time.sleep(POLL_S)
                    continue
                try:
                    for future in batch:
                        gathered.collect(future)
                except ENGINE_FAILURES as exc:
                    stopped = engine_lost(exc, gathered.done, spec.cases)
                    break
                if progress:
                    progress(StudyProgress(gathered.done, spec.cases, time.perf_counter() - started))
        except KeyboardInterrupt:
            stopped = "interrupted"
        finally:
            self._keep_finished_cancel_the_rest(futures, gathered)
        return _assemble(spec, gathered.tables, stopped)

    def _keep_finished_cancel_the_rest(self, futures, gathered: _Gathered) -> None:
        unfinished = [f for f in futures if f.key not in gathered.keys]
        try:
            for future in unfinished:
                if future.status == "finished":  # finished while we were stopping: keep it
                    gathered.collect(future)
            self.client.cancel([f for f in unfinished if f.key not in gathered.keys])
        except ENGINE_FAILURES:  # the cluster is gone: nothing more to keep or cancel
            pass


class _Gathered:
    """The tables of the chunks gathered so far, and how many cases they hold."""

    def __init__(self, spec: StudySpec, chunk_of: dict):
        self.spec, self.chunk_of = spec, chunk_of
        self.tables: list[pa.Table] = []
        self.keys: set = set()
        self.done = 0

    def collect(self, future) -> None:
        """Its table, or its cases as error rows when the chunk erred; ENGINE_FAILURES when the cluster failed."""
        start, stop = self.chunk_of[future.key]
        if future.status == "error":  # the chunk raised, or its workers kept dying (KilledWorker)
            self.tables.append(failed_cases(self.spec, start, stop, future.exception()))
        else:  # finished, or cancelled by a client that lost its scheduler (result() raises)
            self.tables.append(future.result())
        self.keys.add(future.key)
        self.done += stop - start


def engine_lost(exc: BaseException, done: int, total: int, unit: str = "cases") -> str:
    """Why a study stopped when its cluster failed: "engine lost: scheduler connection lost after N of M cases"."""
    reason = getattr(exc, "reason", None) or UNKNOWN_REASON  # a future the client cancelled says why, if it knew
    what = (
        f"connection to the cluster lost ({type(exc).__name__})"
        if reason == UNKNOWN_REASON
        else reason.replace("-", " ")
    )
    return f"{ENGINE_LOST}: {what} after {done} of {total} {unit}"


def require_whole(what: str, complete: bool, stopped: str) -> None:
    """For a caller that needs every case (the reproduction's report): an interrupted result is Ctrl-C again,
    any other incomplete one (a lost cluster) EngineLost, "WHAT: engine lost: ...; no report written"."""
    if complete:
        return
    if stopped == "interrupted":
        raise KeyboardInterrupt
    raise EngineLost(f"{what}: {stopped}; no report written (it needs every part)")


def _local_cluster(workers: int, dashboard: bool):
    """The embedded cluster: `workers` processes of one thread each, all on loopback."""
    from distributed import LocalCluster

    try:
        return LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            # the scheduler's HTTP server (health checks; the dashboard only when asked) on a free loopback port;
            # logs silenced: shutdown races log harmless tracebacks, and a failed case is a row, not a log line
            dashboard_address="127.0.0.1:0",
            scheduler_kwargs={"dashboard": dashboard},
            silence_logs=logging.CRITICAL,
        )
    except AssertionError as exc:  # Ctrl-C while the workers start: dask's clean-up asserts on a half-started one
        if isinstance(exc.__context__, KeyboardInterrupt):
            raise KeyboardInterrupt from None
        raise
    except RuntimeError as exc:  # most often a script without the __main__ guard: every worker runs it again
        raise EngineError(
            f"workers: the embedded cluster's worker processes (workers={workers}) did not start ({exc}); a script that runs "
            'a study must do it under `if __name__ == "__main__":`, since every worker imports the script again '
            "(or pass workers=0 to fly serially in this process)"
        ) from None


@contextlib.contextmanager
def open_engine(scheduler: str | None = None, workers: int | None = None, dashboard: bool = False) -> Iterator:
    """An engine to run studies on, closed on exit.

    scheduler: address of a running Dask scheduler (e.g. "tcp://127.0.0.1:8786"); None starts an embedded
    LocalCluster of `workers` processes (default: one per core); workers=0 flies serially in this process.
    """
    if scheduler is not None and workers is not None:
        raise EngineError("workers: sizes the embedded cluster; an existing cluster (scheduler) has its own workers")
    if workers is not None and workers < 0:
        raise EngineError(f"workers: expected 0 (serial, in this process) or more worker processes, got {workers}")
    if workers == 0:
        yield SerialEngine()
        return
    import dask
    from distributed import Client

    if scheduler is None:
        with (
            dask.config.set(EMBEDDED_WORKER_CONFIG),
            _local_cluster(workers or default_workers(), dashboard) as cluster,
            Client(cluster) as client,
        ):
            yield DaskEngine(client, dashboard, embedded=True)
        return
    try:
        client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
    except ValueError as exc:
        raise EngineError(
            f"scheduler: {scheduler!r} is not an address ({exc}); expected tcp://HOST:PORT, e.g. tcp://127.0.0.1:8786"
        ) from None
    except (OSError, TimeoutError) as exc:
        raise EngineError(
            f"scheduler: cannot reach {scheduler!r} within {CONNECT_TIMEOUT_S:g} s ({first_line(exc)}); "
            "expected the address of a running Dask scheduler, e.g. tcp://127.0.0.1:8786"
        ) from None
    with client:
        try:
            client.wait_for_workers(1, timeout=CONNECT_TIMEOUT_S)
        except TimeoutError:
            raise EngineError(
                f"scheduler: {scheduler!r} has no workers after {CONNECT_TIMEOUT_S:g} s; start some "
                f"with `dask worker {scheduler}`"
            ) from None
        yield DaskEngine(client, dashboard)


def run_study(
    spec: StudySpec,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    chunk_size: int | None = None,
    progress: ProgressCallback | None = None,
    cancel: CancelCallable | None = None,
    dashboard: bool = False,
    engine=None,
) -> StudyTable:
    """Fly every case of `spec` and return the table, sorted by case.

    Parameters
    ----------
    spec : StudySpec
        The base maneuver and its cases (`StudySpec.grid`, `random` or `explicit`).
    scheduler : str, optional
        Address of a running Dask scheduler, e.g. "tcp://127.0.0.1:8786"; default: an embedded
        LocalCluster on 127.0.0.1.
    workers : int, optional
        Worker processes of the embedded cluster (default one per core; 0: serially in this process).
        Not with `scheduler`, whose cluster has its own.
    chunk_size : int, optional
        Cases per task; default 8 tasks per worker, at most 50 cases each.
    progress : callable, optional
        ``progress(StudyProgress)`` after every chunk.
    cancel : callable, optional
        ``cancel()`` returning True, or Ctrl-C, stops the study; the finished rows come back marked
        incomplete. Safe to call from a background thread (use `cancel` there: Ctrl-C reaches only
        the main thread).
    dashboard : bool
        Serve the embedded cluster's Dask dashboard, and keep its link (`engine.dashboard_link`).
    engine : optional
        An engine from `open_engine` to run on; `scheduler`, `workers` and `dashboard` are then unused.

    Returns
    -------
    StudyTable
        One row per case flown: its inputs and results, or its error (a failed case is an "error"
        row, never an exception). `complete` is False, and `stopped` says why ("cancelled",
        "interrupted", "engine lost: ..."), when not every case was flown.

    Raises
    ------
    EngineError
        `workers` < 0 or given with `scheduler`; the embedded cluster's processes did not start
        (a script without the ``if __name__ == "__main__":`` guard); the scheduler is not an
        address, cannot be reached within CONNECT_TIMEOUT_S, or has no workers.
    """
    if engine is not None:
        return engine.run(spec, chunk_size=chunk_size, progress=progress, cancel=cancel)
    with open_engine(scheduler, workers, dashboard) as opened:
        return opened.run(spec, chunk_size=chunk_size, progress=progress, cancel=cancel)
