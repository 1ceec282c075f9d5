"""Where a campaign's tasks run -- this process, local worker processes or a Dask cluster -- and
how they stop: a stop signal, a lost worker, a cluster that disappears.

Three pools with one interface (``submit``, ``wait``, ``result``, ``close``, ``terminate``):

* :class:`InlinePool`: in this process, one task at a time, a stop signal raising at once.
* :class:`LocalPool`: ``concurrent.futures.ProcessPoolExecutor`` processes started by ``fork``
  where the platform has it (a worker inherits what the parent built, e.g. the compiled 6-DOF
  model, 5 s per worker otherwise; the executor creates them before its own thread starts) and
  ``spawn`` elsewhere. Whatever the start method, a worker whose parent is killed would block on
  its task queue for ever (measured with fork, spawn and forkserver alike), so every worker ignores
  SIGINT (the parent decides), asks Linux to kill it when the parent dies (``PR_SET_PDEATHSIG``)
  and watches its parent id (elsewhere); :meth:`LocalPool.terminate` ends every worker at once.
* :class:`DaskPool`: a ``distributed`` cluster, tasks submitted with ``pure=False`` and
  ``retries``; the scheduler reschedules the tasks of a lost worker, a task lost too often
  (``KilledWorker``) is submitted afresh up to ``resubmits`` times, shared data is a task (so the
  scheduler can recompute it when every worker holding it is gone), and a cluster that disappears
  or keeps no worker for ``lost_after`` seconds raises :class:`WorkersLost`.

:func:`run_tasks` drives a pool: it submits the tasks, hands each result over as it comes and
checks for a stop signal (:mod:`ascentopt.interrupts`) between waits of at most ``poll`` seconds;
on a stop signal or a lost cluster it terminates the pool before the exception leaves.
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Hashable, Sequence
from concurrent.futures import FIRST_COMPLETED, CancelledError, Future, ProcessPoolExecutor
from concurrent.futures import wait as futures_wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Protocol

from . import interrupts

__all__ = ["DaskPool", "InlinePool", "LocalPool", "Pool", "TaskLost", "WorkersLost", "run_tasks"]


class WorkersLost(RuntimeError):
    """The workers are gone: a local worker process died, or the Dask cluster disappeared or
    kept losing the work. What finished is kept; the message says what happened."""


class TaskLost(Exception):
    """One task's worker was lost too often (Dask ``KilledWorker``): submit it afresh."""


def _one_line(exc: BaseException, limit: int = 160) -> str:
    """``Type: message`` of an exception on one short line."""
    text = " ".join(f"{type(exc).__name__}: {exc}".split())
    return text if len(text) <= limit else text[:limit - 3] + "..."


class Pool(Protocol):
    capacity: int
    description: str

    def submit(self, fn: Callable[..., Any], *args: Any) -> Any: ...
    def wait(self, handles: Sequence[Any], timeout: float) -> list[Any]: ...
    def result(self, handle: Any) -> Any: ...
    def share(self, value: Any) -> Any: ...
    def close(self) -> None: ...
    def terminate(self) -> None: ...


# -- this process ----------------------------------------------------------------------------------

class _Done:
    def __init__(self, fn: Callable[..., Any], args: tuple):
        self.fn, self.args, self.value, self.ran = fn, args, None, False


class InlinePool:
    """Tasks run in this process, one at a time, when waited for; a stop signal raises at once."""

    capacity = 1
    description = "1"

    def submit(self, fn: Callable[..., Any], *args: Any) -> _Done:
        return _Done(fn, args)

    def wait(self, handles: Sequence[_Done], timeout: float) -> list[_Done]:
        first = handles[0]
        if not first.ran:
            with interrupts.raising():
                first.value = first.fn(*first.args)
            first.ran = True
        return [first]

    def result(self, handle: _Done) -> Any:
        return handle.value

    def share(self, value: Any) -> Any:
        return value

    def close(self) -> None:
        pass

    def terminate(self) -> None:
        pass


# -- local processes ---------------------------------------------------------------------------------

def _context() -> multiprocessing.context.BaseContext:
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods and sys.platform == "linux" else "spawn")


def _die_with_parent(parent: int) -> None:
    """End this worker when its parent process ends (it would otherwise wait for work for ever)."""
    if sys.platform == "linux":
        with contextlib.suppress(OSError, AttributeError):
            import ctypes
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL, 0, 0, 0)         # PR_SET_PDEATHSIG
    if os.getppid() != parent:                              # the parent died before that
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(1.0)
            if os.getppid() != parent:
                os._exit(1)
    threading.Thread(target=watch, name="ascentopt-parent-watch", daemon=True).start()


def _start_worker(parent: int, initializer: Callable[..., Any] | None, initargs: tuple) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)        # Ctrl-C reaches the process group: the parent decides
    signal.signal(signal.SIGTERM, signal.SIG_DFL)       # a fork inherits the parent's handler
    _die_with_parent(parent)
    if initializer is not None:
        initializer(*initargs)


class LocalPool:
    """``workers`` local processes (see the module docstring), each started by ``initializer``."""

    def __init__(self, workers: int, initializer: Callable[..., Any] | None = None, initargs: tuple = ()):
        self.capacity = workers
        self.description = str(workers)
        self.executor = ProcessPoolExecutor(max_workers=workers, mp_context=_context(),
                                            initializer=_start_worker,
                                            initargs=(os.getpid(), initializer, initargs))

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future:
        return self.executor.submit(fn, *args)

    def wait(self, handles: Sequence[Future], timeout: float) -> list[Future]:
        done, _ = futures_wait(handles, timeout=timeout, return_when=FIRST_COMPLETED)
        return list(done)

    def result(self, handle: Future) -> Any:
        try:
            return handle.result()
        except BrokenProcessPool as exc:
            raise WorkersLost(f"a local worker process died ({exc})") from None

    def share(self, value: Any) -> Any:
        return value

    def processes(self) -> list[multiprocessing.process.BaseProcess]:
        return list((getattr(self.executor, "_processes", None) or {}).values())

    def close(self) -> None:
        self.executor.shutdown(wait=True)

    def terminate(self) -> None:
        """Cancel what is pending and end every worker now (SIGTERM, then SIGKILL after 2 s), then
        wait for the executor's manager thread (at exit, Python wakes every manager thread still
        running through a pipe that thread closes: a race that prints "Bad file descriptor")."""
        workers = self.processes()
        manager = getattr(self.executor, "_executor_manager_thread", None)
        self.executor.shutdown(wait=False, cancel_futures=True)
        for process in workers:
            with contextlib.suppress(OSError, ValueError):
                process.terminate()
        deadline = time.monotonic() + 2.0
        for process in workers:
            with contextlib.suppress(OSError, ValueError, AssertionError):
                process.join(max(deadline - time.monotonic(), 0.0))
                if process.is_alive():
                    process.kill()
                    process.join(1.0)
        if isinstance(manager, threading.Thread) and manager is not threading.current_thread():
            manager.join(5.0)


# -- a Dask cluster -----------------------------------------------------------------------------------

def _identity(value: Any) -> Any:
    return value


def _probe(address: str, timeout: float = 5.0) -> None:
    """Fail fast (OSError) when a tcp:// scheduler address does not accept connections
    (the Dask client would retry for its whole timeout)."""
    import socket
    from urllib.parse import urlsplit
    if not isinstance(address, str) or not address.startswith("tcp://"):
        return
    parts = urlsplit(address)
    if parts.hostname is None or parts.port is None:
        raise OSError(f"not a scheduler address (tcp://host:port): {address}")
    with socket.create_connection((parts.hostname, parts.port), timeout=timeout):
        pass


class DaskPool:
    """Tasks on a Dask cluster: ``scheduler`` is an address (a client is opened here and closed
    by :meth:`close`) or a ``Client``/cluster. Raises RuntimeError without ``distributed``,
    OSError when the address does not answer."""

    def __init__(self, scheduler: Any, retries: int = 2, lost_after: float = 60.0):
        try:
            from distributed import Client
        except ImportError:   # pragma: no cover - the extra is not installed
            raise RuntimeError("a Dask scheduler needs the 'distributed' extra: "
                               "pip install 'ascentopt[distributed]'") from None
        self.own = not hasattr(scheduler, "submit")
        self.address = str(getattr(scheduler, "scheduler_address", scheduler))
        self._quiet: dict[str, int] = {}
        if self.own:
            _probe(self.address)
            # this pool reports a lost cluster itself, in one line: not the client's log tracebacks
            for name in ("distributed.client", "distributed.comm", "distributed.core", "distributed.batched"):
                self._quiet[name] = logging.getLogger(name).level
                logging.getLogger(name).setLevel(logging.CRITICAL)
        try:
            self.client = Client(self.address, timeout=30) if self.own else scheduler
        except BaseException:
            self._restore_logging()
            raise
        self.retries, self.lost_after = retries, lost_after
        self.capacity = max(1, sum(self.client.nthreads().values()))
        self._no_workers_since: float | None = None
        self._checked = 0.0
        self._futures: set[Any] = set()
        self.description = f"dask ({len(self.client.nthreads())} workers at {self.address})"

    def submit(self, fn: Callable[..., Any], *args: Any) -> Any:
        try:
            future = self.client.submit(fn, *args, pure=False, retries=self.retries)
        except Exception as exc:  # noqa: BLE001 - a closed client or a lost scheduler
            raise WorkersLost(f"the Dask cluster at {self.address} cannot take work ({_one_line(exc)})") from None
        self._futures.add(future)
        return future

    def share(self, value: Any) -> Any:
        """``value`` as the result of a task: the scheduler recomputes it when it is lost."""
        return self.submit(_identity, value)

    def wait(self, handles: Sequence[Any], timeout: float) -> list[Any]:
        deadline = time.monotonic() + timeout
        while True:
            done = [h for h in handles if h.done()]
            if done or time.monotonic() >= deadline:
                break
            time.sleep(0.05)
        if not done:
            self._check_cluster()
        return done

    def _check_cluster(self) -> None:
        now = time.monotonic()
        if now - self._checked < 2.0:
            return
        self._checked = now
        if self.client.status not in ("running", "connecting"):
            raise WorkersLost(f"the Dask cluster at {self.address} was lost (client {self.client.status})")
        try:
            workers = len(self.client.nthreads())
        except Exception as exc:  # noqa: BLE001 - whatever the comm raises, the cluster is unreachable
            raise WorkersLost(f"the Dask cluster at {self.address} was lost ({_one_line(exc)})") from None
        if workers:
            self._no_workers_since = None
        elif self._no_workers_since is None:
            self._no_workers_since = now
        elif now - self._no_workers_since > self.lost_after:
            raise WorkersLost(f"the Dask cluster at {self.address} has had no worker for "
                              f"{self.lost_after:g} s")

    def result(self, handle: Any) -> Any:
        from distributed.scheduler import KilledWorker
        self._futures.discard(handle)
        try:
            return handle.result()
        except KilledWorker as exc:
            raise TaskLost(_one_line(exc)) from None
        except (OSError, TimeoutError, CancelledError) as exc:
            raise WorkersLost(f"the Dask cluster at {self.address} was lost ({_one_line(exc)})") from None

    def close(self) -> None:
        if self.own:
            with contextlib.suppress(Exception):  # closing a client of a lost cluster
                self.client.close(timeout=5)
        self._restore_logging()

    def _restore_logging(self) -> None:
        for name, level in self._quiet.items():
            logging.getLogger(name).setLevel(level)
        self._quiet = {}

    def terminate(self) -> None:
        """Cancel this campaign's tasks (the cluster goes on) and close an own client."""
        with contextlib.suppress(Exception):   # a lost cluster cancels nothing
            self.client.cancel(list(self._futures), force=True)
        self._futures.clear()
        self.close()


# -- driving a pool -----------------------------------------------------------------------------------

Task = tuple[Hashable, Callable[..., Any], tuple]


def run_tasks(pool: Pool, tasks: Sequence[Task], on_result: Callable[[Hashable, Any], None], *,
              resubmits: int = 3, poll: float = 0.25, window: int | None = None) -> None:
    """Run ``tasks`` (key, function, arguments) on ``pool`` and call ``on_result(key, result)``
    in this thread as each finishes. At most ``window`` tasks (default 4 x the pool's capacity)
    are submitted at a time, so a stop leaves little to cancel. A stop signal raises
    :class:`~ascentopt.interrupts.Interrupted` within ``poll`` seconds (plus one in-process
    task); a lost cluster :class:`WorkersLost`; either way the pool is terminated first. The pool
    is closed normally at the end."""
    queue = list(tasks)
    queue.reverse()
    window = window or 4 * max(pool.capacity, 1)
    running: dict[Any, Task] = {}
    lost: dict[Hashable, int] = {}
    try:
        while queue or running:
            interrupts.check()
            while queue and len(running) < window:
                task = queue.pop()
                running[pool.submit(task[1], *task[2])] = task
            for handle in pool.wait(list(running), poll):
                interrupts.check()
                task = running.pop(handle)
                try:
                    value = pool.result(handle)
                except TaskLost as exc:
                    lost[task[0]] = lost.get(task[0], 0) + 1
                    if lost[task[0]] > resubmits:
                        raise WorkersLost(f"task {task[0]!r} lost its worker {lost[task[0]]} times ({exc})") from None
                    running[pool.submit(task[1], *task[2])] = task
                    continue
                on_result(task[0], value)
        interrupts.check()
    except BaseException as exc:
        if isinstance(exc, WorkersLost) and interrupts.requested() is not None:
            pool.terminate()         # a signal to the process group also killed the workers
            raise interrupts.Interrupted(interrupts.requested() or signal.SIGINT) from None
        pool.terminate()
        raise
    pool.close()
