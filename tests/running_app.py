"""``python app.py`` as a user starts it, in a subprocess on a free loopback port (for the fault tests)."""

from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def running_app(home: Path, *args: str, data: Path | None = None, startup: float = 120.0):
    """Yield (base URL, the app's Popen) once the app answers its home page; stop it afterwards."""
    home.mkdir(parents=True, exist_ok=True)
    port = free_port()
    env = dict(os.environ, SELFCAUSE_HOME=str(home), PYTHONUNBUFFERED="1")
    if data is not None:
        env["SELFCAUSE_DATA"] = str(data)
    log = open(home / "server.log", "w")  # noqa: SIM115 - closed below
    proc = subprocess.Popen([sys.executable, str(ROOT / "app.py"), "--port", str(port), *args], cwd=ROOT,
                            env=env, stdout=log, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + startup
    try:
        while True:  # the event waited for: the server answers
            try:
                with urllib.request.urlopen(url + "/", timeout=5) as response:
                    if response.status == 200:
                        break
            except OSError:
                pass
            if proc.poll() is not None or time.monotonic() > deadline:
                raise AssertionError("the app did not start:\n" + (home / "server.log").read_text()[-3000:])
            time.sleep(0.1)
        yield url, proc
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        log.close()
