"""Issue 20 item 3: a --scheduler address where no Dask scheduler answers (an HTTP server, a closed
port, a listener that never answers) is one typed line within a bounded time, never a traceback or a
huge allocation.  Only addresses on 127.0.0.1 are used."""

from __future__ import annotations

import contextlib
import http.server
import socket
import subprocess
import sys
import threading

import pytest

#: a hang guard, not a timing assertion: the refusals take a few seconds at most
HANG_S = 90


@contextlib.contextmanager
def _http_server():
    srv = http.server.ThreadingHTTPServer(("127.0.0.1", 0), http.server.SimpleHTTPRequestHandler)
    t = threading.Thread(target=srv.serve_forever, daemon=True)
    t.start()
    try:
        yield srv.server_address[1]
    finally:
        srv.shutdown()
        srv.server_close()


@contextlib.contextmanager
def _closed_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()  # nothing listens there now: connections are refused
    yield port


@contextlib.contextmanager
def _silent_listener():
    """Accepts connections (the kernel's backlog) and never says anything: a host that does not answer."""
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen(8)
    try:
        yield s.getsockname()[1]
    finally:
        s.close()


@pytest.mark.parametrize("where, needle", [
    (_http_server, "no Dask scheduler answered"),
    (_closed_port, "connection refused"),
    (_silent_listener, "no Dask scheduler answered"),
])
def test_a_scheduler_address_without_dask_is_one_line(where, needle, tmp_path):
    with where() as port:
        address = f"tcp://127.0.0.1:{port}"
        p = subprocess.run([sys.executable, "-m", "allattitude", "sweep", "atlas", "min-time-reversal",
                            "--grid", "h_m=5000", "--scheduler", address, "--out", str(tmp_path / "out")],
                           capture_output=True, text=True, timeout=HANG_S,
                           env={**__import__("os").environ, "ALLATTITUDE_SCHEDULER_TIMEOUT_S": "3"})
    lines = p.stderr.splitlines()
    assert p.returncode == 2 and len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
    assert address in lines[0] and needle in lines[0] and "--scheduler" in lines[0], lines[0]
    assert not (tmp_path / "out").exists()


def test_a_real_scheduler_passes_the_probe(cluster):
    from allattitude.sweep.engine import open_client

    with open_client(scheduler=cluster.scheduler_address) as c:
        assert c.submit(sum, [1, 2]).result() == 3
