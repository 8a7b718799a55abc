"""The app answers only its own Host names (a guard against DNS rebinding, as Jupyter's): the rules,
the WSGI app gunicorn loads (``app:server``) through Flask's test client, and the running app over
real HTTP with ``--allow-host`` and ``$SELFCAUSE_ALLOW_HOSTS``."""

from __future__ import annotations

import http.client
import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest
from running_app import running_app

from selfcause.host_allowlist import HostAllowlist, host_of

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize(("header", "host"), [
    ("localhost", "localhost"), ("LocalHost:8050", "localhost"), ("127.0.0.1:8050", "127.0.0.1"),
    ("[::1]:8050", "::1"), ("[::1]", "::1"), ("example.org.", "example.org"), ("", None), (None, None),
    ("a b", None), ("user@localhost", None), ("localhost:80x", None), ("/etc", None), ("::1", None)])
def test_host_of_a_header(header, host):
    assert host_of(header) == host


@pytest.mark.parametrize("header", [
    "localhost", "localhost:8050", "127.0.0.1", "127.0.0.1:8050", "127.1.2.3:9", "[::1]:8050", "[::1]",
    "LOCALHOST:8050", "localhost.:8050"])
def test_loopback_hosts_are_answered_with_or_without_a_port(header):
    assert HostAllowlist("127.0.0.1", environ={}).allows(header)


@pytest.mark.parametrize("header", [
    "evil.example", "evil.example:8050", "localhost.evil.example", "127.0.0.1.evil.example", "10.0.0.5:8050",
    "[2001:db8::1]:8050", "", None, "localhost:8050@evil.example", "evil.example/localhost"])
def test_other_hosts_are_refused(header):
    assert not HostAllowlist("127.0.0.1", environ={}).allows(header)


def test_the_bound_host_and_the_allowed_names_are_answered():
    hosts = HostAllowlist("10.0.0.5", ["lab.example, other.example:8050"], environ={
        "SELFCAUSE_ALLOW_HOSTS": "env.example  [2001:db8::1]"})
    for header in ("10.0.0.5:8050", "lab.example", "other.example:1", "ENV.example", "[2001:db8::1]:8050",
                   "localhost"):
        assert hosts.allows(header), header
    assert not hosts.allows("10.0.0.6:8050")
    assert not hosts.allows("evil.example")


def test_bound_to_every_interface_any_address_and_this_machines_name_are_answered():
    hosts = HostAllowlist("0.0.0.0", environ={})
    assert hosts.allows("192.168.1.5:8050")
    assert hosts.allows(f"{socket.gethostname()}:8050")
    assert not hosts.allows("evil.example:8050")


def test_a_star_answers_every_host_and_a_bad_name_is_refused_in_one_line():
    assert HostAllowlist("127.0.0.1", ["*"], environ={}).allows("evil.example")
    with pytest.raises(ValueError, match="not a host name"):
        HostAllowlist("127.0.0.1", ["a/b"], environ={})


# --- the WSGI app gunicorn loads --------------------------------------------------------------------

CLIENT = """
import json, sys
import app
client = app.server.test_client()
out = {}
for host in sys.argv[1:]:
    page = client.get("/", headers={"Host": host})
    update = client.post("/_dash-update-component", headers={"Host": host}, json={})
    out[host] = [page.status_code, update.status_code, page.get_data(as_text=True)]
print(json.dumps(out))
"""


def test_app_server_refuses_other_hosts_and_answers_the_allowed(tmp_path):
    env = {**os.environ, "SELFCAUSE_HOME": str(tmp_path / "home"), "SELFCAUSE_ALLOW_HOSTS": "lab.example"}
    hosts = ["localhost", "127.0.0.1:8050", "lab.example:8050", "evil.example", "evil.example:8050"]
    result = subprocess.run([sys.executable, "-c", CLIENT, *hosts], capture_output=True, text=True,
                            timeout=600, cwd=ROOT, env=env)
    assert result.returncode == 0, result.stderr[-3000:]
    out = json.loads(result.stdout.splitlines()[-1])
    for host in hosts[:3]:
        assert out[host][0] == 200, host
        assert out[host][1] != 403, host
    for host in hosts[3:]:
        status, update, body = out[host]
        assert (status, update) == (403, 403), host
        assert body.count("\n") == 1
        assert body.startswith("403 Forbidden")
        assert "--allow-host" in body


# --- the running app, over real HTTP ---------------------------------------------------------------


def get(url: str, path: str, host: str, method: str = "GET") -> tuple[int, str]:
    """``method path`` to the app at ``url`` with this Host header: (status, body)."""
    address = url.removeprefix("http://")
    connection = http.client.HTTPConnection(*address.split(":"), timeout=60)
    try:
        connection.request(method, path, body=b"{}" if method == "POST" else None,
                           headers={"Host": host, "Content-Type": "application/json"})
        response = connection.getresponse()
        return response.status, response.read().decode("utf-8", "replace")
    finally:
        connection.close()


def test_the_running_app_answers_only_its_hosts(tmp_path, monkeypatch):
    monkeypatch.setenv("SELFCAUSE_ALLOW_HOSTS", "env.example")
    with running_app(tmp_path / "home", "--no-worker", "--allow-host", "lab.example") as (url, _app):
        port = url.rsplit(":", 1)[1]
        for host in ("127.0.0.1", f"127.0.0.1:{port}", f"localhost:{port}", f"[::1]:{port}",
                     f"lab.example:{port}", "env.example"):
            assert get(url, "/", host)[0] == 200, host
            assert get(url, "/assets/style.css", host)[0] == 200, host
        for host in (f"evil.example:{port}", "evil.example", f"localhost.evil.example:{port}",
                     f"127.0.0.1.evil.example:{port}"):
            for path, method in (("/", "GET"), ("/explore", "GET"), ("/assets/style.css", "GET"),
                                 ("/_dash-layout", "GET"), ("/_dash-update-component", "POST")):
                status, body = get(url, path, host, method)
                assert status == 403, (host, path)
                assert body.count("\n") == 1
                assert "DNS rebinding" in body


def test_a_bad_allowed_host_is_refused_before_the_app_starts(tmp_path):
    result = subprocess.run([sys.executable, str(ROOT / "app.py"), "--allow-host", "a/b", "--no-worker"],
                            capture_output=True, text=True, timeout=120, cwd=ROOT,
                            env={**os.environ, "SELFCAUSE_HOME": str(tmp_path / "home")})
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1
    assert "--allow-host" in result.stderr


def test_selfcause_serve_takes_the_same_flag():
    result = subprocess.run([sys.executable, "-m", "selfcause", "serve", "--help"], capture_output=True,
                            text=True, timeout=120, cwd=ROOT)
    assert result.returncode == 0, result.stderr
    assert "--allow-host NAME" in result.stdout
    assert "SELFCAUSE_ALLOW_HOSTS" in result.stdout
