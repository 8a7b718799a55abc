"""The Dask cluster a sweep runs on, secured with TLS: a LocalCluster of its own, or a running scheduler.

    >>> from selfcause.sweeps.cluster import open_client, tls_security
    >>> with open_client(workers=2) as client:            # TLS with a certificate made for it
    ...     client.scheduler.address                       # 'tls://127.0.0.1:...'
    >>> security = tls_security("ca.pem", "cert.pem", "key.pem")
    >>> with open_client("tls://head:8786", security=security) as client: ...

Whoever can connect to a Dask scheduler can run any code in its workers, so no sweep's cluster
takes plain connections. The LocalCluster a sweep starts uses :meth:`distributed.security.Security.temporary`:
a key and self-signed certificate made in memory for this cluster alone, which its scheduler,
workers and this process present to each other (mutual TLS), so another local process, which
does not hold them, cannot connect. A running scheduler (``--scheduler tls://HOST:PORT``, e.g.
one started on several machines by hand) is reached with the certificate files given
(:func:`tls_security`, the ``--tls-*`` flags of ``selfcause sweep``) or, without them, with
Dask's own TLS configuration (``distributed.comm.tls.*``).

Worker processes of the LocalCluster are spawned, never forked: Dask's
``distributed.worker.multiprocessing-method`` is forced to ``spawn`` while the cluster lives,
because a process that has run Numba's OpenMP kernels cannot fork safely, and this process warms
Numba's cache before starting them.
"""

from __future__ import annotations

import contextlib
import logging
import os
from collections.abc import Iterator
from pathlib import Path

from selfcause.sweeps.grid import SweepError

__all__ = ["CONNECT_TIMEOUT", "TLS_FLAGS", "dashboard_link", "open_client", "tls_security"]

CONNECT_TIMEOUT = 5.0
"""Seconds to wait for a --scheduler before giving up (an unreachable one fails fast)."""
TLS_FLAGS = ("--tls-ca-file", "--tls-cert", "--tls-key")
"""The flags naming a scheduler's TLS files, as `dask scheduler` and `dask worker` name them."""


def tls_security(ca_file: str | os.PathLike | None, cert: str | os.PathLike | None,
                 key: str | os.PathLike | None):
    """A :class:`distributed.security.Security` that requires TLS and presents ``cert``/``key``,
    trusting ``ca_file``, in every role (client, scheduler, worker): what `dask scheduler` and
    `dask worker` take as --tls-ca-file, --tls-cert and --tls-key. SweepError names a missing or
    unreadable file, or a flag given without the others."""
    from distributed.security import Security

    given = dict(zip(TLS_FLAGS, (ca_file, cert, key), strict=True))
    missing = [flag for flag, value in given.items() if value is None]
    if missing:
        raise SweepError(f"{missing[0]}: give {', '.join(TLS_FLAGS)} together (the scheduler's TLS files)")
    for flag, value in given.items():
        path = Path(os.fsdecode(value))
        try:
            with path.open("rb") as fh:
                head = fh.read(64 * 1024)
        except OSError as exc:
            raise SweepError(f"{flag}: {path}: cannot read it ({exc.strerror or exc})") from None
        if b"-----BEGIN " not in head:
            raise SweepError(f"{flag}: {path}: not a PEM file (no -----BEGIN line)")
    ca, cert, key = (os.fsdecode(Path(value).absolute()) for value in given.values())
    return Security(require_encryption=True, tls_ca_file=ca,
                    tls_client_cert=cert, tls_client_key=key,
                    tls_scheduler_cert=cert, tls_scheduler_key=key,
                    tls_worker_cert=cert, tls_worker_key=key)


def _connect(scheduler: str, security):
    from distributed import Client
    from distributed.security import Security

    security = security if security is not None else Security()  # Dask's TLS configuration, if any
    if scheduler.startswith("tls://") and not (security.tls_ca_file and security.tls_client_cert):
        raise SweepError(f"--scheduler: {scheduler} takes TLS connections; give {', '.join(TLS_FLAGS)} "
                         f"(or Dask's distributed.comm.tls configuration)")
    try:
        return Client(scheduler, timeout=CONNECT_TIMEOUT, set_as_default=False, security=security)
    except Exception as exc:  # OSError, TimeoutError, ValueError for a bad address, ssl errors...
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise SweepError(f"--scheduler: cannot reach {scheduler} ({reason})") from None


@contextlib.contextmanager
def open_client(scheduler: str | None = None, workers: int | None = None, threads_per_worker: int = 1,
                security=None) -> Iterator:
    """A distributed Client: to ``scheduler``, or to a LocalCluster of ``workers`` spawned processes.

    ``security`` (a :class:`distributed.security.Security`) secures the connection to
    ``scheduler`` (default: Dask's configuration) or the LocalCluster (default: a certificate
    made for it, :meth:`Security.temporary`). Each local worker runs one task at a time with
    NUMBA_NUM_THREADS = threads_per_worker in its environment; ``workers`` defaults to cores //
    threads_per_worker.
    """
    import dask
    from distributed import Client, LocalCluster
    from distributed.security import Security

    if scheduler is not None:
        with _connect(scheduler, security) as client:
            yield client
        return
    if workers is None:
        workers = max(1, (os.cpu_count() or 1) // threads_per_worker)
    from selfcause.model.sim import warm_up

    warm_up()  # fill Numba's cache once, so the workers load it instead of all compiling at once
    security = security if security is not None else Security.temporary()
    with (dask.config.set({"distributed.worker.multiprocessing-method": "spawn"}),
          LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                       dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR,
                       preload=["selfcause.sweeps.run"], security=security, protocol="tls://",
                       env={"NUMBA_NUM_THREADS": str(threads_per_worker)}) as cluster,
          Client(cluster, set_as_default=False, security=security) as client):
        yield client


def dashboard_link(client, local: bool) -> str | None:
    """The scheduler's dashboard address, if it serves one (its pages need bokeh: the [cluster] extra)."""
    import importlib.util

    if local and importlib.util.find_spec("bokeh") is None:
        return None
    try:
        if "dashboard" not in client.scheduler_info().get("services", {}):
            return None
        return client.dashboard_link
    except Exception:
        return None
