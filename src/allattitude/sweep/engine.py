"""The sweep engine: Dask distributed clients, content-addressed keys, progress and case files.

A sweep runs on a :class:`distributed.Client`: one given by the caller, one connected to an
existing scheduler (``scheduler="tcp://HOST:PORT"``), or a :class:`distributed.LocalCluster`
with one single-threaded worker process per core on 127.0.0.1, started and closed here.
Nothing here imports the CLI or ``report/``.

Results are keyed by :func:`content_key`, a SHA-256 of the case's full description (problem,
parameters, solver options, guess, package version): the same inputs always give the same key,
so a rerun into the same output directory reuses what an earlier run finished.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import math
import os
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Iterator

from .. import __version__
from ..errors import InputError, WorkLimitError

__all__ = ["content_key", "open_client", "Progress", "ProgressCallback", "worker_name", "write_atomic",
           "DEFAULT_TIMEOUT_S", "check_sweep_size", "DEFAULT_MAX_CASES", "DEFAULT_MAX_SAMPLES"]

#: Seconds to wait for a given scheduler to answer (connection and handshake), unless the environment
#: variable :data:`SCHEDULER_TIMEOUT_ENV` says otherwise.
DEFAULT_TIMEOUT_S = 10.0
SCHEDULER_TIMEOUT_ENV = "ALLATTITUDE_SCHEDULER_TIMEOUT_S"
#: Default limit on the tasks of one sweep (atlas cases, dispersion chunks); see :func:`check_sweep_size`.
DEFAULT_MAX_CASES = 100_000
#: Default limit on the samples of one dispersion sweep (the client holds their table: ~300 bytes each).
DEFAULT_MAX_SAMPLES = 10_000_000
MAX_CASES_ENV = "ALLATTITUDE_MAX_CASES"
MAX_SAMPLES_ENV = "ALLATTITUDE_MAX_SAMPLES"


def check_sweep_size(what: str, count: float, unit: str, how: str, *, samples: bool = False) -> None:
    """Refuse at once a sweep of more tasks (or samples) than the limit, before anything is planned.

    Parameters
    ----------
    what : str
        Where, for the message (``"grid"``, ``"--grid 'h_m=0:1:1e6'"``, ``"dispersions"``).
    count : float
        Cases, tasks or samples the sweep would have (may be huge).
    unit : str
        What is counted, plural (``"cases"``, ``"tasks"``, ``"samples"``).
    how : str
        How ``count`` was reached, for the message (``"1000 x 1000 ="``), and the advice to shrink it.
    samples : bool
        Check against the sample limit (``ALLATTITUDE_MAX_SAMPLES``, default 10^7) instead of the
        task limit (``ALLATTITUDE_MAX_CASES``, default 10^5).

    Raises
    ------
    WorkLimitError
        Saying how big the sweep is, the limit and the environment variable that raises it.
    """
    default, env = (DEFAULT_MAX_SAMPLES, MAX_SAMPLES_ENV) if samples else (DEFAULT_MAX_CASES, MAX_CASES_ENV)
    if count <= default:
        return  # within the default: the environment is not read
    from .._validate import _env_limit

    limit = _env_limit(env, default)
    if count <= limit:
        return
    raise WorkLimitError(f"{what}: {how + ' ' if how else ''}{count:.3g} {unit}, above the limit of {limit} {unit}; refused before "
                         f"anything is planned: use fewer, or set the environment variable {env}")


def _canonical(obj: Any) -> Any:
    """JSON-able canonical form (floats by repr, so that the key sees every digit)."""
    if isinstance(obj, dict):
        return {str(k): _canonical(v) for k, v in sorted(obj.items(), key=lambda kv: str(kv[0]))}
    if isinstance(obj, (list, tuple)):
        return [_canonical(v) for v in obj]
    if isinstance(obj, bool) or obj is None or isinstance(obj, (int, str)):
        return obj
    if isinstance(obj, float):
        return repr(obj)
    try:
        import numpy as np

        if isinstance(obj, np.ndarray):
            return [_canonical(v) for v in obj.tolist()]
        if isinstance(obj, np.generic):
            return _canonical(obj.item())
    except ImportError:  # pragma: no cover - numpy is a dependency
        pass
    return repr(obj)


def content_key(kind: str, description: dict[str, Any]) -> str:
    """Hex SHA-256 (24 digits) of ``kind``, ``description`` and the package version.

    Parameters
    ----------
    kind : str
        What is keyed ("atlas-case", "dispersion-chunk").
    description : dict
        Everything the result depends on (nested dicts, lists, numbers, strings, arrays).

    Returns
    -------
    str
    """
    doc = {"kind": kind, "version": __version__, "description": _canonical(description)}
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:24]


def worker_name() -> str:
    """``address`` of the Dask worker running the caller, else ``local:<pid>``."""
    try:
        from distributed import get_worker

        return str(get_worker().address)
    except (ImportError, ValueError):
        return f"local:{os.getpid()}"


def write_atomic(path: str, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename (never half a file)."""
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
    os.replace(tmp, path)


@contextlib.contextmanager
def open_client(client: Any = None, scheduler: str | None = None, workers: int | None = None) -> Iterator[Any]:
    """A Dask client for one sweep.

    Parameters
    ----------
    client : distributed.Client, optional
        Used as it is (not closed).
    scheduler : str, optional
        Address of an existing scheduler (``tcp://HOST:PORT``); its cluster is used unchanged.
    workers : int, optional
        Worker processes of the local cluster (default: one per core); not with ``scheduler``.

    Yields
    ------
    distributed.Client

    Raises
    ------
    InputError
        ``workers`` < 1, ``workers`` given with ``scheduler``, or no Dask scheduler answering at
        ``scheduler`` within :func:`scheduler_timeout_s` (:func:`probe_scheduler`).
    """
    if client is not None:
        yield client
        return
    from distributed import Client, LocalCluster

    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise InputError(f"workers: expected a positive integer, got {workers!r}")
    if scheduler is not None:
        if workers is not None:
            raise InputError("workers: give either a scheduler address or a local worker count, not both")
        if not isinstance(scheduler, str) or "://" not in scheduler:
            raise InputError(f"scheduler: expected an address such as tcp://HOST:PORT, got {scheduler!r}")
        timeout_s = scheduler_timeout_s()
        probe_scheduler(scheduler, timeout_s)
        try:
            c = Client(scheduler, timeout=timeout_s)
        except Exception as exc:  # noqa: BLE001 - whatever answered there, one typed line (never a traceback)
            raise InputError(f"scheduler {scheduler} (--scheduler): cannot connect ({type(exc).__name__}: "
                             f"{' '.join(str(exc).split())[:200] or 'no answer'})") from None
        try:
            yield c
        finally:
            c.close()
        return
    n = workers if workers is not None else max(1, os.cpu_count() or 1)
    with _sigint_blocked():
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address=None, worker_dashboard_address=None,
                               silence_logs=logging.CRITICAL)
    try:
        c = Client(cluster)
        try:
            yield c
        finally:
            c.close()
    finally:
        cluster.close()


@contextlib.contextmanager
def _sigint_blocked() -> Iterator[None]:
    """SIGINT ignored by the worker processes a local cluster starts now; Ctrl-C stays the command's.

    A terminal's Ctrl-C reaches every process of the group.  A signal ignored when a process is
    spawned stays ignored in it (Python and asyncio then install no handler of their own), so the
    workers print no KeyboardInterrupt tracebacks and the command alone answers (one line).  SIGINT
    is also blocked meanwhile: on Linux a blocked signal is never discarded, so a Ctrl-C during the
    start is delivered to the command when it is done.
    """
    import signal
    import threading

    if not hasattr(signal, "pthread_sigmask") or threading.current_thread() is not threading.main_thread():
        yield
        return
    old_mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    old_handler = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old_handler)
        signal.pthread_sigmask(signal.SIG_SETMASK, old_mask)


def scheduler_timeout_s() -> float:
    """Seconds to wait for a given scheduler: :data:`DEFAULT_TIMEOUT_S`, or ``ALLATTITUDE_SCHEDULER_TIMEOUT_S``."""
    raw = os.environ.get(SCHEDULER_TIMEOUT_ENV, "").strip()
    if not raw:
        return DEFAULT_TIMEOUT_S
    try:
        v = float(raw)
    except ValueError:
        v = math.nan
    if not (math.isfinite(v) and 0 < v <= 3600):
        raise InputError(f"environment variable {SCHEDULER_TIMEOUT_ENV}={raw!r}: expected seconds in (0, 3600]")
    return v


def probe_scheduler(address: str, timeout_s: float) -> None:
    """InputError unless a Dask scheduler answers at ``tcp://HOST:PORT``, within ``timeout_s`` in all.

    A Dask scheduler speaks first: on a new connection it sends its handshake, a message whose
    first 8 bytes are its length.  The probe connects (bounded), sends nothing and reads those 8
    bytes: an HTTP server (which waits for a request), a closed port, a host or listener that
    does not answer, or a length no handshake has are each one line, before distributed reads
    the bytes as a frame length (an HTTP reply is an exabyte-long frame).  Other schemes (tls://,
    ws://, inproc://) are left to distributed, bounded by the same timeout.
    """
    import socket
    import struct

    scheme, _, rest = address.partition("://")
    if scheme != "tcp":
        return
    host, _, port_text = rest.rstrip("/").rpartition(":")
    host = host.strip("[]")  # [::1]:8786
    where = f"scheduler {address} (--scheduler)"
    if not host or not port_text.isdigit() or not 0 < int(port_text) < 65536:
        raise InputError(f"{where}: expected tcp://HOST:PORT with a port from 1 to 65535")
    deadline = time.monotonic() + timeout_s
    try:
        sock = socket.create_connection((host, int(port_text)), timeout=timeout_s)
    except socket.timeout:
        raise InputError(f"{where}: no Dask scheduler answered within {timeout_s:g} s (the connection timed out)") \
            from None
    except ConnectionRefusedError:
        raise InputError(f"{where}: connection refused (nothing listens there)") from None
    except OSError as exc:
        raise InputError(f"{where}: cannot connect ({exc.strerror or exc})") from None
    data = b""
    try:
        with sock:
            while len(data) < 8:
                sock.settimeout(max(deadline - time.monotonic(), 0.01))
                chunk = sock.recv(8 - len(data))
                if not chunk:
                    break
                data += chunk
    except socket.timeout:
        raise InputError(f"{where}: no Dask scheduler answered within {timeout_s:g} s (something accepted the "
                         "connection and said nothing: an HTTP server, or a host that does not answer)") from None
    except OSError as exc:
        raise InputError(f"{where}: the connection failed ({exc.strerror or exc})") from None
    if len(data) < 8:
        raise InputError(f"{where}: no Dask scheduler answered (the connection was closed without a handshake)")
    (length,) = struct.unpack("<Q", data)  # little-endian, as distributed writes it on x86 and ARM
    if not 0 < length < 10_000_000:  # a handshake is a few hundred bytes
        raise InputError(f"{where}: no Dask scheduler answered (what answered sent {data!r}, not a Dask handshake)")


#: ``callback(progress)`` after each finished task (and once at the start).
ProgressCallback = Callable[["Progress"], None]


@dataclass
class Progress:
    """Counts of a running sweep, handed to a progress callback.

    Attributes
    ----------
    total : int
        Cases (or chunks) in the sweep.
    done, failed, reused : int
        Finished (failed ones included), failed, taken from an earlier run.
    running : int
        Submitted and not finished (at most the cluster's worker threads run at once).
    started : float
        ``time.perf_counter()`` at the start.
    last : dict
        The row (or chunk summary) that finished last.
    """

    total: int
    done: int = 0
    failed: int = 0
    reused: int = 0
    running: int = 0
    started: float = field(default_factory=time.perf_counter)
    last: dict[str, Any] = field(default_factory=dict)

    @property
    def elapsed_s(self) -> float:
        return time.perf_counter() - self.started

    @property
    def eta_s(self) -> float:
        """Remaining time at the rate of the computed (not reused) tasks so far (NaN before one)."""
        computed = self.done - self.reused
        if computed <= 0:
            return math.nan
        return self.elapsed_s / computed * (self.total - self.done)
