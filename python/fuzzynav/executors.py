"""Where the sweep's runs execute: a local process pool, or a Dask distributed cluster.

Both take the same module-level function and the same tasks and yield results as they finish,
in whatever order; the sweep keys every result, so the order never shows in what it stores.
A run is a pure function of its task, so the results do not depend on the executor or on the
number of workers.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from types import TracebackType
from typing import Any, Protocol, TypeVar

from fuzzynav._fuzzynav import ConfigError

__all__ = ["DaskExecutor", "Executor", "LocalPoolExecutor", "default_workers", "make_executor"]

T = TypeVar("T")
R = TypeVar("R")


class Executor(Protocol):
    """Runs ``fn`` on every task somewhere, yielding the results as they finish."""

    workers: int

    def map_unordered(self, fn: Callable[[T], R], tasks: Iterable[T]) -> Iterator[R]:
        """Yields ``fn(task)`` for every task, in completion order."""
        ...

    def close(self) -> None:
        """Stops the workers (pending tasks are dropped)."""
        ...


def default_workers() -> int:
    """The cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


class LocalPoolExecutor:
    """A pool of ``workers`` processes on this machine.

    The processes are started by ``forkserver``: no state of the parent, such as the progress
    bar's thread, is copied into them.
    """

    def __init__(self, workers: int | None = None) -> None:
        self.workers = workers or default_workers()
        self._pool = ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("forkserver"))

    def map_unordered(self, fn: Callable[[T], R], tasks: Iterable[T]) -> Iterator[R]:
        """Keeps ``2 x workers`` tasks in flight and yields each result as it lands."""
        pending: set[Future[R]] = set()
        todo = iter(tasks)
        try:
            while True:
                for task in todo:
                    pending.add(self._pool.submit(fn, task))
                    if len(pending) >= 2 * self.workers:
                        break
                if not pending:
                    return
                finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in finished:
                    yield future.result()
        finally:
            for future in pending:
                future.cancel()

    def close(self) -> None:
        """Shuts the pool down, cancelling what has not started."""
        self._pool.shutdown(wait=True, cancel_futures=True)

    def __enter__(self) -> LocalPoolExecutor:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, error: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


class DaskExecutor:
    """The tasks sent to a Dask distributed scheduler at ``address``.

    Needs ``pip install "fuzzynav[dask]"`` here, and fuzzynav installed on the workers.
    """

    def __init__(self, address: str) -> None:
        try:
            import distributed
        except ImportError as error:
            raise ConfigError(
                f'scheduler = {address!r}: Dask is not installed (pip install "fuzzynav[dask]")'
            ) from error
        try:
            client: Any = distributed.Client
            self._client: Any = client(address, timeout=30)
        except (OSError, TimeoutError) as error:
            raise ConfigError(f"scheduler = {address!r}: cannot connect ({error})") from error
        self.workers = max(1, sum(self._client.nthreads().values()))

    def map_unordered(self, fn: Callable[[T], R], tasks: Iterable[T]) -> Iterator[R]:
        """Submits every task (``pure=False``: none is cached) and yields results as they land."""
        import distributed

        as_completed: Any = distributed.as_completed

        futures = self._client.map(fn, list(tasks), pure=False)
        try:
            for future in as_completed(futures):
                yield future.result()
        finally:
            self._client.cancel(futures)

    def close(self) -> None:
        """Disconnects from the scheduler (the cluster itself keeps running)."""
        self._client.close()

    def __enter__(self) -> DaskExecutor:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, error: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


def make_executor(workers: int | None, scheduler: str | None) -> LocalPoolExecutor | DaskExecutor:
    """The Dask executor when ``scheduler`` is given, else a local pool of ``workers``."""
    return DaskExecutor(scheduler) if scheduler is not None else LocalPoolExecutor(workers)
