"""A sweep's runs on a Dask cluster: the scheduler checked before anything is touched, workers
without pinforce found at submission, and a bounded wait for a worker, or for a lost scheduler.

Tasks are self-contained (:class:`~pinforce.study.tasks.RunTask` carries the scenario and its
URDF's text), and rows come back through Dask. distributed's own loggers are silenced while a
sweep runs (a lost scheduler would print a traceback of Dask's before pinforce's line).
"""

from __future__ import annotations

import logging
import time
import warnings
from collections.abc import Iterator
from concurrent.futures import CancelledError
from contextlib import contextmanager
from typing import Any

from pinforce.errors import PinforceError
from pinforce.study.batches import Job
from pinforce.study.executors import Runs, error_row, jobs_of, run_job
from pinforce.study.tasks import RunTask

SCHEDULER_TIMEOUT_S = 10.0  # [s] for a Dask scheduler to answer
SCHEDULER_LOST_S = 20.0  # [s] without a scheduler before a Dask sweep gives up
WORKER_TIMEOUT_S = 60.0  # [s] without a worker able to run a task before a Dask sweep gives up
LOGGERS = ("distributed", "tornado", "bokeh", "asyncio")
RESUME = "the finished ones are kept (pinforce sweep --resume)"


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
        with quiet():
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


@contextmanager
def quiet() -> Iterator[None]:
    """distributed's, tornado's and asyncio's loggers say nothing meanwhile (pinforce says what happened)."""
    names = [n for n in logging.root.manager.loggerDict if n.split(".")[0] in LOGGERS]
    loggers = [logging.getLogger(n) for n in {*names, *LOGGERS}]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for logger, level in zip(loggers, levels, strict=True):
            logger.setLevel(level)


def able_workers(client: Any, address: str) -> set[str] | None:
    """The workers to restrict the runs to: those that can import pinforce if some cannot (named in a
    warning), else None (any worker, also one that joins later); if no worker can, :class:`PinforceError`."""

    def has_pinforce() -> bool:  # local, so that cloudpickle sends its code, not a name in pinforce
        import importlib.util

        return importlib.util.find_spec("pinforce") is not None

    try:
        has = client.run(has_pinforce, on_error="return")
    except OSError as exc:
        raise PinforceError(f"lost the Dask scheduler at {address} at submission: {exc}") from None
    able = {worker for worker, ok in has.items() if ok is True}
    lacking = sorted(set(has) - able)
    if not lacking:
        return None
    if not able:
        raise PinforceError(
            f"no Dask worker at {address} can import pinforce ({', '.join(lacking)}); "
            "install pinforce (and the plug-ins the scenario names) on the workers"
        )
    warnings.warn(f"Dask workers without pinforce get no run: {', '.join(lacking)}", stacklevel=2)
    return able


def dask_cluster(
    tasks: list[RunTask],
    address: str,
    jobs: list[Job] | None = None,
    worker_timeout: float = WORKER_TIMEOUT_S,
) -> Runs:
    """The runs on the Dask scheduler at ``address`` (check it first with :func:`check_scheduler`).

    A run whose worker died is run again elsewhere by the scheduler; one that kept failing there
    becomes an error row naming why. Workers without pinforce are found at submission and get no
    run. A :class:`PinforceError` ends the sweep, keeping the rows so far, if no worker able to
    run a task is connected for ``worker_timeout`` seconds (the only one died, or none joined), or
    if the scheduler is gone for :data:`SCHEDULER_LOST_S`.
    """
    try:
        from distributed import Client, wait
    except ImportError as exc:  # pragma: no cover
        raise PinforceError(
            "the Dask executor needs dask[distributed]: pip install 'dask[distributed]'"
        ) from exc
    with quiet():
        try:
            client = Client(address, timeout=SCHEDULER_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:
            raise PinforceError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
        pending: set[Any] = set()
        try:
            work = jobs_of(tasks, jobs)
            able = able_workers(client, address)
            futures = client.map(run_job, work, pure=False, workers=sorted(able) if able else None)
            by_key = {f.key: job for f, job in zip(futures, work, strict=True)}
            pending = set(futures)
            watch = _Watch(client, address, able, worker_timeout)
            while pending:
                try:
                    done, pending = wait(pending, timeout=1.0, return_when="FIRST_COMPLETED")
                except CancelledError:  # distributed cancels every future when it loses the scheduler
                    raise PinforceError(
                        f"lost the Dask scheduler at {address}, with {len(pending)} runs left; {RESUME}"
                    ) from None
                except TimeoutError:
                    watch.check(len(pending))
                    continue
                for future in done:
                    job = by_key[future.key]
                    yield from zip(job.tasks, _rows_of(future, len(job.tasks)), strict=True)
        finally:
            client.cancel(list(pending))
            client.close(timeout=5)


class _Watch:
    """How long the sweep has been without its scheduler, or without a worker able to run its tasks."""

    def __init__(self, client: Any, address: str, able: set[str] | None, worker_timeout: float) -> None:
        self.client, self.address, self.able, self.timeout = client, address, able, worker_timeout
        self.lost_since: float | None = None
        self.idle_since: float | None = None

    def check(self, left: int) -> None:
        now = time.monotonic()
        if self.client.status != "running":
            self.lost_since = self.lost_since or now
            if now - self.lost_since > SCHEDULER_LOST_S:
                raise PinforceError(
                    f"lost the Dask scheduler at {self.address} for {SCHEDULER_LOST_S:g} s, with "
                    f"{left} runs left; {RESUME}"
                )
            return
        self.lost_since = None
        try:
            workers = set(self.client.nthreads())
        except OSError:
            return
        if self.able is not None:
            workers &= self.able
        if workers:
            self.idle_since = None
            return
        self.idle_since = self.idle_since or now
        if now - self.idle_since > self.timeout:
            raise PinforceError(
                f"no worker able to run the sweep's tasks at the Dask scheduler {self.address} for "
                f"{self.timeout:g} s (the only one died, or none joined), with {left} runs left; {RESUME}; "
                "start workers (dask worker ADDRESS), or wait longer with --worker-timeout SECONDS"
            )


def _rows_of(future: Any, count: int) -> list[dict[str, Any]]:
    """The rows a finished future holds, or error rows if its runs could not be run on the cluster."""
    try:
        rows: list[dict[str, Any]] = future.result()
    except Exception as exc:  # KilledWorker after repeated worker deaths, a worker without pinforce, ...
        return [error_row(f"the cluster could not run it: {type(exc).__name__}: {exc}") for _ in range(count)]
    return rows
