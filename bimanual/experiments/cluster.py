"""Jobs on a Dask cluster, bounded in time and optionally over TLS: ``--scheduler ADDRESS``.

:class:`ClusterExecutor` is the executor of ``experiment sweep --scheduler``. Before it
submits anything it checks the address (``tcp://HOST:PORT`` or ``tls://HOST:PORT``; any
other scheme is one line) and asks the scheduler who it is, within ``timeout_s`` (default
10 s): a port that accepts TCP but is not a Dask scheduler, or a scheduler that does not
answer, is one line too, not a hang. Dask's own connect timeout
(``distributed.comm.timeouts.connect``) is set to the same value while the client connects.

Jobs go to the workers in batches of at most ``batch`` (sizes from
:func:`bimanual.experiments.parallel.batch_sizes` for the workers' threads at submission),
so that the scheduler handles one task per batch; each job still yields its own result.

While runs are pending it watches the workers: when the scheduler has had no worker for
``no_workers_s`` (default 60 s), it stops with :class:`WorkersGone`, which names the
scheduler; the runs finished until then are already journalled, so a rerun resumes.

``tls://`` uses Dask's security configuration: the certificate authority, the client's
certificate and its key from :class:`TLSFiles` (``--tls-ca-file``, ``--tls-cert``,
``--tls-key``) or, without them, from the user's Dask configuration
(``distributed.comm.tls.ca-file``, ``distributed.comm.tls.client.cert`` and ``.key``).

Dask's defaults suit short tasks; a sweep's tasks are seconds of Python-bound simulation,
to which the workers' statistical profiler (every 10 ms) and their frequent health checks
add about two fifths of CPU time (a quarter in the task's own thread; 7 % without them).
:data:`SWEEP_WORKER_CONFIG` is the configuration for sweep workers (set it in their
Dask configuration, or as ``DASK_DISTRIBUTED__...`` environment variables where they
start); ``benchmarks/sweep.py`` measures both.

``distributed`` is imported only when a run starts (the ``studies`` extra).
"""

from __future__ import annotations

import asyncio
import os
import queue
import stat
import threading
import time
import uuid
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from bimanual.experiments.extras import require
from bimanual.experiments.parallel import Job, batched, jobs_in, unbatched
from spatial_graph.errors import ConfigurationError

__all__ = [
    "CONNECT_TIMEOUT_S",
    "NO_WORKERS_S",
    "SWEEP_WORKER_CONFIG",
    "ClusterExecutor",
    "TLSFiles",
    "WorkersGone",
    "check_address",
    "security_for",
]

#: The Dask configuration for the processes of a sweep's cluster (module docs): no
#: statistical profiler in the workers, event-loop health checks every second instead of
#: every 20 ms, the nanny's memory check every second (100 ms), the system monitor's
#: samples every 2 s (500 ms).
SWEEP_WORKER_CONFIG: dict[str, object] = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
}
#: Seconds to wait for the scheduler to answer (connection, TLS and Dask handshake).
CONNECT_TIMEOUT_S = 10.0
#: Seconds the scheduler may have no worker while runs are pending before the sweep stops.
NO_WORKERS_S = 60.0
_SCHEMES = ("tcp", "tls")


class WorkersGone(ConfigurationError):
    """The scheduler has had no worker for too long, or cannot be reached any more, while
    runs were pending (code ``config``); ``pending`` is how many runs were not done."""

    def __init__(self, message: str, pending: int) -> None:
        super().__init__(message)
        self.pending = pending


@dataclass(frozen=True)
class TLSFiles:
    """The PEM files of a TLS connection to a scheduler: the certificate authority that
    signed the scheduler's certificate (``ca_file``), this client's certificate (``cert``)
    and its private key (``key``; ``None`` when it is in ``cert``)."""

    ca_file: str | None = None
    cert: str | None = None
    key: str | None = None

    def given(self) -> bool:
        """Whether any file is named."""
        return any(v is not None for v in (self.ca_file, self.cert, self.key))


def check_address(address: object) -> str:
    """``address`` if it is ``tcp://HOST:PORT`` or ``tls://HOST:PORT``; otherwise a
    :class:`~spatial_graph.errors.ConfigurationError` that says what is expected."""
    expected = "an address like tcp://HOST:PORT or tls://HOST:PORT"
    if not isinstance(address, str) or "://" not in address:
        raise ConfigurationError(f"--scheduler expects {expected}, got {address!r}")
    scheme, _, rest = address.partition("://")
    if scheme not in _SCHEMES:
        raise ConfigurationError(
            f"--scheduler expects {expected}, got {address!r} (scheme {scheme!r})"
        )
    host, _, port = rest.rpartition(":")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ConfigurationError(
            f"--scheduler expects {expected}, got {address!r} (no HOST:PORT with a port "
            "from 1 to 65535)"
        )
    return address


def _pem(option: str, path: str) -> str:
    full = os.path.abspath(os.path.expanduser(path))
    try:
        mode = os.stat(full).st_mode
    except OSError as exc:
        raise ConfigurationError(
            f"{option} {path}: cannot read it ({exc.strerror or type(exc).__name__})"
        ) from None
    if not stat.S_ISREG(mode) or not os.access(full, os.R_OK):
        raise ConfigurationError(f"{option} {path}: not a readable file")
    return full


def security_for(address: str, tls: TLSFiles | None = None) -> Any:
    """The ``distributed.Security`` for a connection to ``address``: ``None`` for
    ``tcp://`` (no TLS file may be named then), for ``tls://`` one that requires
    encryption, from ``tls`` or else from the Dask configuration (module docs)."""
    tls = tls or TLSFiles()
    scheme = check_address(address).partition("://")[0]
    if scheme == "tcp":
        if tls.given():
            raise ConfigurationError(
                f"--tls-ca-file, --tls-cert and --tls-key are for a tls:// scheduler, got {address}"
            )
        return None
    distributed = require("distributed", "--scheduler (the Dask executor)")
    if tls.given():
        if tls.ca_file is None or tls.cert is None:
            raise ConfigurationError(
                "a tls:// scheduler needs --tls-ca-file and --tls-cert (and --tls-key "
                "unless the key is in the certificate's file)"
            )
        ca = _pem("--tls-ca-file", tls.ca_file)
        cert = _pem("--tls-cert", tls.cert)
        key = None if tls.key is None else _pem("--tls-key", tls.key)
        return distributed.Security(
            tls_ca_file=ca, tls_client_cert=cert, tls_client_key=key, require_encryption=True
        )
    sec = distributed.Security(require_encryption=True)  # distributed.comm.tls.* of the config
    if not sec.tls_ca_file or not sec.tls_client_cert:
        raise ConfigurationError(
            f"{address}: a tls:// scheduler needs certificates: give --tls-ca-file, "
            "--tls-cert and --tls-key, or set distributed.comm.tls.ca-file, "
            "distributed.comm.tls.client.cert and .key in the Dask configuration"
        )
    return sec


def _identity(address: str, timeout_s: float, security: Any) -> str:
    """Ask the scheduler at ``address`` who it is, within ``timeout_s`` (in a thread of
    its own, so that it works whether or not the caller runs an event loop); the type of
    server that answered."""
    from distributed.comm import connect
    from distributed.core import send_recv

    args = {} if security is None else security.get_connection_args("client")

    async def ask() -> Any:
        comm = await connect(address, timeout=timeout_s, **args)
        try:
            return await send_recv(comm, op="identity")
        finally:
            comm.abort()

    answer: dict[str, Any] = {}

    def target() -> None:
        try:
            answer["ok"] = asyncio.run(asyncio.wait_for(ask(), timeout_s))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller's thread
            answer["error"] = exc

    thread = threading.Thread(target=target, name="bimanual-dask-probe", daemon=True)
    thread.start()
    thread.join(timeout_s + 5.0)
    if thread.is_alive() or isinstance(answer.get("error"), TimeoutError | asyncio.TimeoutError):
        raise ConfigurationError(
            f"cannot reach the Dask scheduler at {address}: no Dask scheduler answered "
            f"within {timeout_s:g} s"
        )
    if "error" in answer:
        exc = answer["error"]
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ConfigurationError(f"cannot reach the Dask scheduler at {address}: {reason}")
    kind = answer["ok"].get("type") if isinstance(answer["ok"], dict) else None
    if kind != "Scheduler":
        raise ConfigurationError(
            f"cannot reach the Dask scheduler at {address}: the server there is not a "
            f"Dask scheduler (it says it is {kind!r})"
        )
    return str(kind)


def _run(job: Job) -> Any:
    return job()


def _left(pending: dict[Any, Job]) -> int:
    """The jobs the pending tasks stand for (a batch counts its members)."""
    return sum(jobs_in(job) for job in pending.values())


@dataclass(frozen=True)
class ClusterExecutor:
    """Run jobs on the Dask scheduler at ``address`` (``tcp://`` or ``tls://`` with
    ``tls``), waiting at most ``timeout_s`` [s] for it to answer and at most
    ``no_workers_s`` [s] while it has no worker, in batches of at most ``batch`` jobs
    (module docs)."""

    address: str
    timeout_s: float = CONNECT_TIMEOUT_S
    tls: TLSFiles | None = None
    no_workers_s: float = NO_WORKERS_S
    batch: int = 1

    def __post_init__(self) -> None:
        check_address(self.address)
        for name in ("timeout_s", "no_workers_s"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and 0 < value < 1e6):
                raise ConfigurationError(f"{name} must be a positive number of seconds")
        if not isinstance(self.batch, int) or isinstance(self.batch, bool) or self.batch < 1:
            raise ConfigurationError(f"the batch size must be at least 1, got {self.batch!r}")

    def connect(self) -> Any:
        """A ``distributed.Client`` of the scheduler, after it answered (module docs)."""
        distributed = require("distributed", "--scheduler (the Dask executor)")
        import dask

        security = security_for(self.address, self.tls)
        _identity(self.address, self.timeout_s, security)
        with dask.config.set({"distributed.comm.timeouts.connect": f"{self.timeout_s}s"}):
            try:
                return distributed.Client(
                    self.address,
                    timeout=self.timeout_s,
                    security=security,
                    set_as_default=False,
                )
            except (OSError, TimeoutError, ValueError) as exc:
                raise ConfigurationError(
                    f"cannot reach the Dask scheduler at {self.address}: {exc}"
                ) from None

    def _workers(self, client: Any, pending: int) -> int:
        try:
            return len(client.nthreads())
        except (OSError, TimeoutError) as exc:
            raise WorkersGone(
                f"lost the Dask scheduler at {self.address} ({type(exc).__name__}) with "
                f"{pending} runs not done",
                pending,
            ) from None

    def run(self, jobs: Sequence[Job]) -> Iterator[tuple[Job, BaseException | None, Any]]:
        """Submit ``jobs`` to the cluster in batches; yields ``(job, exception, result)``
        as each batch finishes; raises :class:`WorkersGone` (module docs)."""
        if not jobs:
            return
        client = self.connect()
        yield from unbatched(self._run_tasks(client, jobs))

    def _threads(self, client: Any) -> int:
        """The worker threads of the cluster now (at least 1: batches for one worker when
        none has joined yet)."""
        try:
            return max(1, sum(client.nthreads().values()))
        except (OSError, TimeoutError):
            return 1

    def _run_tasks(
        self, client: Any, jobs: Sequence[Job]
    ) -> Iterator[tuple[Job, BaseException | None, Any]]:
        """Submit ``jobs`` as batches on ``client``; yields each batch as it finishes and
        closes the client at the end."""
        if self.batch > 1:
            jobs = batched(jobs, self._threads(client), self.batch)
        tag = uuid.uuid4().hex[:12]
        pending: dict[Any, Job] = {}
        finished: queue.SimpleQueue[Any] = queue.SimpleQueue()
        poll = min(1.0, self.no_workers_s / 4)
        try:
            for i, job in enumerate(jobs):
                fut = client.submit(_run, job, key=f"bimanual-{tag}-{i}", pure=False)
                pending[fut] = job
                fut.add_done_callback(finished.put)  # called in a thread of the client's
            alone_since: float | None = None
            while pending:
                try:
                    fut = finished.get(timeout=poll)
                except queue.Empty:
                    if self._workers(client, _left(pending)):
                        alone_since = None
                        continue
                    alone_since = time.monotonic() if alone_since is None else alone_since
                    if time.monotonic() - alone_since >= self.no_workers_s:
                        raise WorkersGone(
                            f"the Dask scheduler at {self.address} has had no worker for "
                            f"{self.no_workers_s:g} s; {_left(pending)} runs not done",
                            _left(pending),
                        ) from None
                    continue
                alone_since = None
                job = pending.pop(fut)
                try:
                    result = fut.result()
                except Exception as exc:  # the job raised, or its worker died
                    yield job, exc, None
                else:
                    yield job, None, result
        finally:
            try:
                if pending:
                    client.cancel(list(pending))
                client.close(timeout=self.timeout_s)
            except (OSError, TimeoutError):
                pass  # a scheduler already gone: nothing left to cancel
