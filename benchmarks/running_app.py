"""The app as a user starts it (``python app.py``), in a subprocess on a free loopback port.

The one way the tests (fault, load and browser tests) and the benchmarks start the app and talk
to it: pytest finds this module through its ``pythonpath`` setting, a benchmark run as a script
(``python benchmarks/bench_x.py``) beside it.
"""

from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Sequence
from pathlib import Path

from checkout import ROOT


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _answers(url: str) -> bool:
    try:
        with urllib.request.urlopen(url, timeout=5) as response:
            return response.status == 200
    except OSError:
        return False


@contextlib.contextmanager
def serving(command: Sequence[str | Path], log: Path, *, cwd: Path, env: dict[str, str], page: str = "/",
            startup: float = 120.0):
    """Run ``command --port <a free port>`` (its output in ``log``) and wait until it answers ``page``;
    yield (base URL, its Popen); stop it afterwards (SIGTERM, then SIGKILL after 30 s)."""
    port = free_port()
    url = f"http://127.0.0.1:{port}"
    with Path(log).open("w") as out:
        proc = subprocess.Popen([*map(str, command), "--port", str(port)], cwd=cwd, env=env, stdout=out,
                                stderr=subprocess.STDOUT)
        try:
            deadline = time.monotonic() + startup
            while not _answers(url + page):  # the event waited for: the server answers
                if proc.poll() is not None or time.monotonic() > deadline:
                    raise AssertionError("the app did not start:\n" + log.read_text()[-3000:])
                time.sleep(0.1)
            yield url, proc
        finally:
            proc.terminate()
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


@contextlib.contextmanager
def running_app(home: Path, *args: str, data: Path | None = None, startup: float = 120.0):
    """``python app.py *args`` with this user store (and shipped folder, when given), its log in
    home/server.log; yield (base URL, the app's Popen) once it answers its home page; stop it afterwards."""
    home.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, SELFCAUSE_HOME=str(home), PYTHONUNBUFFERED="1")
    if data is not None:
        env["SELFCAUSE_DATA"] = str(data)
    with serving([sys.executable, ROOT / "app.py", *args], home / "server.log", cwd=ROOT, env=env,
                 startup=startup) as (url, proc):
        yield url, proc


def rss_tree(pid: int) -> int:
    """Resident bytes of a process and all its descendants (from /proc)."""
    total, stack, seen = 0, [pid], set()
    while stack:
        current = stack.pop()
        if current in seen:
            continue
        seen.add(current)
        try:
            with Path(f"/proc/{current}/status").open() as fh:
                for line in fh:
                    if line.startswith("VmRSS:"):
                        total += int(line.split()[1]) * 1024
            for task in Path(f"/proc/{current}/task").iterdir():
                stack.extend(int(c) for c in (task / "children").read_text().split())
        except (OSError, ValueError):
            continue
    return total


def callback_output(url: str, component_property: str) -> str:
    """The ``output`` string Dash knows the callback writing ``component_property`` by."""
    import json

    with urllib.request.urlopen(url + "/_dash-dependencies", timeout=30) as response:
        for dependency in json.loads(response.read()):
            if component_property in dependency["output"].strip(".").split("..."):
                return dependency["output"]
    raise AssertionError(f"no callback writes {component_property}")


def dash_post(url: str, output: str, inputs: dict, state: dict | None = None, timeout: float = 600):
    """Call one Dash callback as the browser does; returns (HTTP status, parsed JSON or text)."""
    import json
    import urllib.error

    def spec(key):
        component, prop = key.rsplit(".", 1)
        return {"id": component, "property": prop}

    outputs = [spec(o) for o in output.strip(".").split("...")]
    body = {"output": output, "outputs": outputs if output.startswith("..") else outputs[0],
            "inputs": [dict(spec(k), value=v) for k, v in inputs.items()],
            "state": [dict(spec(k), value=v) for k, v in (state or {}).items()],
            "changedPropIds": [next(iter(inputs))]}
    request = urllib.request.Request(url + "/_dash-update-component", data=json.dumps(body).encode(),
                                     headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(request, timeout=timeout) as response:
            text = response.read().decode()
            return response.status, (json.loads(text) if text else None)
    except urllib.error.HTTPError as exc:
        return exc.code, exc.read().decode(errors="replace")
