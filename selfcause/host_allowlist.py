"""Which ``Host`` headers the explorer answers: its guard against DNS rebinding, as Jupyter's.

A page on another site can point its own domain name at 127.0.0.1 and then drive a local server
from the browser as if it were that site; the one thing that gives it away is the ``Host`` header,
which names the attacker's domain. So the app answers only requests whose host (port ignored) is

* a loopback address (``127.0.0.1``, ``::1``, any 127.x.y.z) or ``localhost``;
* the host it was told to bind (``--host``); bound to every interface (``0.0.0.0``, ``::``), also
  any IP address (a browser that sends one is on that address's own origin, which no other site
  can script) and this machine's name;
* a name allowed with ``--allow-host NAME`` (repeatable, or comma separated) or in
  ``$SELFCAUSE_ALLOW_HOSTS`` (comma or space separated); ``*`` allows every host.

Any other host is refused (the app answers 403 with one line). Nothing here imports Flask: app.py
installs the check.
"""

from __future__ import annotations

import ipaddress
import os
import re
import socket
from collections.abc import Iterable

__all__ = ["ENV_VAR", "HostAllowlist", "host_of"]

ENV_VAR = "SELFCAUSE_ALLOW_HOSTS"
"""The environment variable naming more hosts to answer (comma or space separated)."""
_WILDCARDS = ("0.0.0.0", "::", "")
_HOST = re.compile(r"^(?:\[(?P<ipv6>[0-9A-Fa-f:.]+(?:%[\w.-]+)?)\]|(?P<name>[^\s:/\[\]@]+))(?::\d{1,5})?$")
_SHOWN = 80


def host_of(header: str | None) -> str | None:
    """The host a Host header names, lower-case, without its port, brackets or trailing dot:
    ``Example.org.:8050`` -> ``example.org``, ``[::1]:8050`` -> ``::1``; None for a header that is
    not a host (empty, a path, user info, spaces)."""
    if not isinstance(header, str):
        return None
    found = _HOST.match(header.strip())
    if found is None:
        return None
    host = (found.group("ipv6") or found.group("name")).lower().rstrip(".")
    return host or None


def _address(host: str):
    try:
        return ipaddress.ip_address(host.split("%", 1)[0])
    except ValueError:
        return None


def _names(values: Iterable[str]) -> set[str]:
    """Hosts from flag or environment values, each a name or an address, with or without a port."""
    out = set()
    for value in values:
        for item in re.split(r"[,\s]+", str(value)):
            if item == "*":
                out.add("*")
            elif item:
                host = host_of(item) or host_of(f"[{item}]")  # a bare IPv6 address needs its brackets
                if host is None:
                    raise ValueError(f"allowed host: {item[:_SHOWN]!r} is not a host name or address")
                out.add(host)
    return out


class HostAllowlist:
    """The hosts an app bound to ``bind_host`` answers (see the module's rules).

    ``allowed`` are more hosts (``--allow-host``); ``environ`` supplies ``$SELFCAUSE_ALLOW_HOSTS``.
    A bad name is a one-line ValueError.
    """

    def __init__(self, bind_host: str | None = None, allowed: Iterable[str] = (),
                 environ: dict | None = None):
        environ = os.environ if environ is None else environ
        self.names = _names([*allowed, environ.get(ENV_VAR, "")])
        self.bind_host = bind_host
        self.any_address = bind_host is not None and bind_host.strip("[]") in _WILDCARDS
        if bind_host and not self.any_address:
            self.names |= _names([bind_host])
        if self.any_address:
            self.names.add(socket.gethostname().lower().rstrip("."))

    def allows(self, header: str | None) -> bool:
        """Whether a request with this Host header is answered."""
        if "*" in self.names:
            return True
        host = host_of(header)
        if host is None:
            return False
        if host == "localhost" or host in self.names:
            return True
        address = _address(host)
        if address is None:
            return False
        return address.is_loopback or self.any_address or str(address) in {
            str(a) for a in map(_address, self.names) if a is not None}

    @staticmethod
    def refusal(header: str | None) -> str:
        """The one line a refused request gets."""
        shown = str(header or "")[:_SHOWN]
        return (f"403 Forbidden: this selfcause app does not answer for the host {shown!r} (a guard "
                f"against DNS rebinding); if that name is this app's, start it with --allow-host NAME "
                f"or set {ENV_VAR}\n")
