"""Where a campaign's batches are flown: this process, local worker processes
(``concurrent.futures.ProcessPoolExecutor``) or a Dask ``distributed`` cluster.

Each runner returns the samples in completion order; the campaign sorts them by index, so the
outcome does not depend on where or in what order they were flown.
"""

from __future__ import annotations

import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any, TextIO

from .samples import Payload, fly_batch, prepare

__all__ = ["Progress", "run_local", "run_dask"]

Batch = list[tuple[int, dict[str, float]]]


class Progress:
    """A one-line progress bar on stderr (built in: no dependency)."""

    def __init__(self, total: int, enabled: bool, label: str = "montecarlo", stream: TextIO | None = None):
        self.total, self.enabled, self.label = total, enabled, label
        self.stream = stream or sys.stderr
        self.done, self.started, self.shown = 0, time.perf_counter(), 0.0

    def update(self, count: int) -> None:
        self.done += count
        now = time.perf_counter()
        if self.enabled and (now - self.shown > 0.2 or self.done >= self.total):
            self.shown = now
            width = 30
            filled = int(width * self.done / max(self.total, 1))
            self.stream.write(f"\r{self.label} {self.done:>{len(str(self.total))}}/{self.total} "
                              f"[{'#' * filled}{'.' * (width - filled)}] {now - self.started:6.1f} s")
            self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()


# -- local processes ---------------------------------------------------------------------------

_LOCAL_PAYLOAD: list[Payload] = []


def _init_local(payload: Payload) -> None:
    """Worker initialiser: keep the payload and build its simulator before the first batch."""
    _LOCAL_PAYLOAD[:] = [payload]
    prepare(payload)


def _local_batch(jobs: Batch) -> list[dict]:
    return fly_batch(_LOCAL_PAYLOAD[0], jobs)


def run_local(payload: Payload, batches: list[Batch], workers: int, bar: Progress) -> list[dict]:
    """Fly the batches in ``workers`` local processes (1: in this process)."""
    outcomes: list[dict] = []
    if workers <= 1:
        for batch in batches:
            outcomes += fly_batch(payload, batch)
            bar.update(len(batch))
        return outcomes
    with ProcessPoolExecutor(max_workers=workers, initializer=_init_local, initargs=(payload,)) as pool:
        futures = {pool.submit(_local_batch, batch): len(batch) for batch in batches}
        for future in as_completed(futures):
            outcomes += future.result()
            bar.update(futures[future])
    return outcomes


# -- a Dask cluster ----------------------------------------------------------------------------

def run_dask(payload: Payload, batches: list[Batch], scheduler: Any, bar: Progress) -> tuple[list[dict], str]:
    """Fly the batches on a Dask cluster: ``scheduler`` is an address (a client is opened and
    closed here) or a ``Client``/cluster. Returns the samples and a description of the cluster."""
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:   # pragma: no cover - the extra is not installed
        raise RuntimeError("a Dask scheduler needs the 'distributed' extra: "
                           "pip install 'ascentopt[distributed]'") from None
    own = not hasattr(scheduler, "submit")
    address = getattr(scheduler, "scheduler_address", scheduler)
    if own:
        _probe(address)
    client = Client(address, timeout=30) if own else scheduler
    try:
        shared = client.scatter(payload, broadcast=True)
        futures = client.map(fly_batch, [shared] * len(batches), batches, pure=False)
        sizes = {f.key: len(b) for f, b in zip(futures, batches)}
        outcomes: list[dict] = []
        for future in dask_completed(futures):
            outcomes += future.result()
            bar.update(sizes[future.key])
        info = client.scheduler_info()
    finally:
        if own:
            client.close()
    return outcomes, f"dask ({len(info.get('workers', {}))} workers at {info.get('address', address)})"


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
