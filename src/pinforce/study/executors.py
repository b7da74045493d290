"""Executing a sweep's runs: one run, and the executors that run many (serial, local processes, Dask).

Each executor yields ``(task, row)`` as runs finish; closing the generator stops it
and its workers.
"""

from __future__ import annotations

import signal
import time
from collections.abc import Generator
from concurrent.futures import CancelledError
from typing import Any

from pinforce.errors import PinforceError
from pinforce.scenario.build import build
from pinforce.scenario.run import run_simulation
from pinforce.simulation.metrics import run_metrics
from pinforce.simulation.result import INTERRUPTED
from pinforce.study.batches import Job, execute_compiled
from pinforce.study.tasks import RunTask

Runs = Generator[tuple[RunTask, dict[str, Any]], None, None]
SCHEDULER_TIMEOUT_S = 10.0  # [s] for a Dask scheduler to answer
SCHEDULER_LOST_S = 20.0  # [s] without a scheduler before a Dask sweep gives up
WORKER_STOP_S = 1.0  # [s] a worker has to stop once terminated, before it is killed


def execute(task: RunTask) -> dict[str, Any]:
    """Build, simulate and measure one run; the row of the table (without the parameters).

    A run refused while it is built or simulated (for example gains that a grid value
    makes invalid) gets status ``error`` and its message, not an exception.
    Raises KeyboardInterrupt if the simulation was interrupted.
    """
    start = time.perf_counter()
    try:
        setup = build(task.scenario())
        result = run_simulation(setup)
    except PinforceError as exc:
        return {"status": "error", "message": str(exc), "_wall_time_s": time.perf_counter() - start}
    if result.status == INTERRUPTED:
        raise KeyboardInterrupt
    row = run_metrics(result, setup, task.divergence_error_m)
    row["message"] = result.message
    row["_wall_time_s"] = time.perf_counter() - start
    return row


def run_job(job: Job) -> list[dict[str, Any]]:
    """The rows of a job's runs, in order: compiled, or on the Python path (:func:`execute`)."""
    rows = []
    for task in job.tasks:
        row = execute_compiled(task, job.group) if job.compiled else None
        rows.append(execute(task) if row is None else row)
    return rows


def _jobs(tasks: list[RunTask], jobs: list[Job] | None) -> list[Job]:
    """The jobs given, or one run per job on the Python path."""
    return jobs if jobs is not None else [Job((task,), False) for task in tasks]


def _worker_signals() -> None:
    """A worker leaves Ctrl-C to the sweep, which stops it, and dies of SIGTERM at once."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def serial(tasks: list[RunTask], jobs: list[Job] | None = None) -> Runs:
    """The runs in this process; ``jobs`` (:func:`pinforce.study.batches.plan`) say how to group them."""
    for job in _jobs(tasks, jobs):
        yield from zip(job.tasks, run_job(job), strict=True)


def local_processes(tasks: list[RunTask], workers: int, jobs: list[Job] | None = None) -> Runs:
    from concurrent.futures import ProcessPoolExecutor, as_completed

    pool = ProcessPoolExecutor(max_workers=workers, initializer=_worker_signals)
    try:
        futures = {pool.submit(run_job, job): job for job in _jobs(tasks, jobs)}
        for future in as_completed(futures):
            yield from zip(futures[future].tasks, future.result(), strict=True)
    finally:
        # shutdown() forgets the worker processes, so take them first; then stop them ourselves:
        # on Ctrl-C or an error the pool would otherwise finish the queued runs before exiting.
        processes = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.terminate()
        for process in processes:
            process.join(WORKER_STOP_S)
            if process.is_alive():
                process.kill()
                process.join()


def check_scheduler(address: str, timeout: float = SCHEDULER_TIMEOUT_S) -> None:
    """Raise :class:`PinforceError` within ``timeout`` seconds unless a Dask scheduler answers at ``address``.

    ``distributed.Client`` waits forever on a peer that accepts the connection but never
    answers the handshake (any server that is not Dask's), whatever its own timeout.
    """
    import asyncio

    from distributed.comm import connect

    async def identity() -> object:
        comm = await asyncio.wait_for(connect(address, timeout=timeout), timeout)
        try:
            await asyncio.wait_for(comm.write({"op": "identity", "reply": True}), timeout)
            return await asyncio.wait_for(comm.read(), timeout)
        finally:
            comm.abort()

    try:
        reply = asyncio.run(identity())
    except ValueError as exc:  # a malformed address or an unknown scheme
        raise PinforceError(
            f"'{address}' is not a Dask scheduler address ({exc}); give e.g. tcp://HOST:8786"
        ) from None
    except (OSError, asyncio.TimeoutError) as exc:
        reason = str(exc) or f"no answer within {timeout:g} s"
        raise PinforceError(f"no Dask scheduler answers at {address}: {reason}") from None
    if not (isinstance(reply, dict) and reply.get("type") == "Scheduler"):
        raise PinforceError(
            f"the server at {address} is not a Dask scheduler (it answered {str(reply)[:80]!r})"
        )


def dask_cluster(tasks: list[RunTask], address: str, jobs: list[Job] | None = None) -> Runs:
    """The runs on the Dask scheduler at ``address`` (check it first with :func:`check_scheduler`).

    Tasks are self-contained (:class:`RunTask`), and rows come back through Dask. A run whose
    worker died is run again elsewhere by the scheduler; one that kept failing there becomes an
    error row naming why. If the scheduler is gone for :data:`SCHEDULER_LOST_S`, a
    :class:`PinforceError` ends the sweep, keeping the rows so far.
    """
    try:
        from distributed import Client, wait
    except ImportError as exc:  # pragma: no cover
        raise PinforceError(
            "the Dask executor needs dask[distributed]: pip install 'dask[distributed]'"
        ) from exc
    try:
        client = Client(address, timeout=SCHEDULER_TIMEOUT_S)
    except (OSError, TimeoutError) as exc:
        raise PinforceError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
    pending: set[Any] = set()
    try:
        work = _jobs(tasks, jobs)
        futures = client.map(run_job, work, pure=False)
        by_key = {f.key: job for f, job in zip(futures, work, strict=True)}
        pending = set(futures)
        lost_since: float | None = None
        while pending:
            try:
                done, pending = wait(pending, timeout=1.0, return_when="FIRST_COMPLETED")
            except CancelledError:  # distributed cancels every future when it loses the scheduler
                raise PinforceError(
                    f"lost the Dask scheduler at {address}, with {len(pending)} runs left; "
                    "the finished ones are kept (pinforce sweep --resume)"
                ) from None
            except TimeoutError:
                if client.status == "running":
                    lost_since = None
                    continue
                lost_since = lost_since or time.monotonic()
                if time.monotonic() - lost_since > SCHEDULER_LOST_S:
                    raise PinforceError(
                        f"lost the Dask scheduler at {address} for {SCHEDULER_LOST_S:g} s, with "
                        f"{len(pending)} runs left; the finished ones are kept (pinforce sweep --resume)"
                    ) from None
                continue
            for future in done:
                job = by_key[future.key]
                yield from zip(job.tasks, _rows_of(future, len(job.tasks)), strict=True)
    finally:
        client.cancel(list(pending))
        client.close(timeout=5)


def _rows_of(future: Any, count: int) -> list[dict[str, Any]]:
    """The rows a finished future holds, or error rows if its runs could not be run on the cluster."""
    try:
        rows: list[dict[str, Any]] = future.result()
    except Exception as exc:  # KilledWorker after repeated worker deaths, a worker without pinforce, ...
        message = f"the cluster could not run it: {type(exc).__name__}: {exc}"
        return [{"status": "error", "message": message} for _ in range(count)]
    return rows
