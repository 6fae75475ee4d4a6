"""The Zenoh session configuration of every BIRS process: the robot, the CLI and the dashboard.

A Zenoh configuration file sets what it names, and Zenoh's own defaults fill in the rest: a
peer that multicasts its presence to 224.0.0.224:7446 and listens on every interface. A file
that only sets access control would thus put the robot on the site's Wi-Fi for anyone to find.
So BIRS's safe defaults come first and hold for every setting a file leaves unset: peer mode,
multicast and gossip scouting off, listening on the caller's default (loopback for a robot,
nowhere for a client). ``listen``/``connect`` given on the command line replace the endpoints.

Then :func:`check_exposure` refuses a session that can be reached from beyond the machine
without authentication: a listener on anything but loopback that is not TLS with mutual
authentication, or multicast or gossip scouting turned on, unless the caller passes ``insecure``.
docs/security.md says what each setting protects against.
"""

from __future__ import annotations

import ipaddress
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import zenoh

from birs_core.protocol.errors import ProtocolError

__all__ = [
    "SECURE_PROTOCOLS",
    "SessionConfigError",
    "check_exposure",
    "exposure",
    "is_loopback",
    "scouting_on",
    "session_config",
    "unauthenticated_listeners",
]

SECURE_PROTOCOLS = ("tls", "quic")
"""Zenoh link protocols that carry ``transport/link/tls`` (and so can authenticate both ends)."""
_LOCAL_PROTOCOLS = ("unixsock-stream", "unixpipe")  # reachable from this machine only
_HOW_TO_SECURE = (
    "secure it with TLS and mutual authentication (birs secure init DIR --host NAME, then "
    "--zenoh-config DIR/robot.json5; docs/security.md), listen on 127.0.0.1 only"
)


class SessionConfigError(ProtocolError):
    """A Zenoh configuration that Zenoh refuses or that would expose the robot unauthenticated."""


def _get(conf: zenoh.Config, key: str) -> Any:
    return json.loads(conf.get_json(key))


def _set(conf: zenoh.Config, key: str, value: object) -> None:
    conf.insert_json5(key, json.dumps(value))


def _endpoints(value: Any, mode: str) -> list[str] | None:
    """The endpoints a file set for ``mode`` (a list, or Zenoh's per-mode dict); None: unset."""
    if isinstance(value, dict):
        value = value.get(mode)
    if isinstance(value, list) and all(isinstance(e, str) for e in value):
        return list(value)
    return None


_ZENOH_DEFAULT_LISTEN = json.loads(zenoh.Config().get_json("listen/endpoints"))


def session_config(
    file: Path | None = None,
    *,
    default_listen: Sequence[str] = (),
    default_connect: Sequence[str] = (),
    listen: Sequence[str] | None = None,
    connect: Sequence[str] | None = None,
    retry_period_s: float | None = None,
    insecure: bool = False,
    insecure_flag: str | None = "--insecure",
) -> zenoh.Config:
    """The Zenoh configuration of a BIRS process; :class:`SessionConfigError` when refused.

    ``file`` (a Zenoh JSON5 file) sets what it names; everything it leaves unset takes BIRS's
    default: peer mode, no multicast or gossip scouting, ``default_listen`` and
    ``default_connect`` as endpoints, and (when ``retry_period_s`` is given) a connection
    retried at that fixed period. ``listen`` and ``connect``, when given, replace the endpoints.
    ``insecure`` lets the session be reached unauthenticated from beyond the machine;
    ``insecure_flag`` is the option the refusal names, None when the caller has none.

    >>> conf = session_config(default_listen=["tcp/127.0.0.1:7447"])
    >>> conf.get_json("listen/endpoints"), conf.get_json("scouting/multicast/enabled")
    ('["tcp/127.0.0.1:7447"]', 'false')
    """
    if file is not None and not file.is_file():
        raise SessionConfigError(f"{file}: no such Zenoh configuration file")
    try:
        conf = zenoh.Config() if file is None else zenoh.Config.from_file(str(file))
        mode = _get(conf, "mode") or "peer"
        _set(conf, "mode", mode)
        for key in ("scouting/multicast/enabled", "scouting/gossip/enabled"):
            if _get(conf, key) is None:
                _set(conf, key, False)
        file_listen = _get(conf, "listen/endpoints")
        file_listen = None if file_listen == _ZENOH_DEFAULT_LISTEN else _endpoints(file_listen, mode)
        file_connect = _endpoints(_get(conf, "connect/endpoints"), mode) or None  # [] is Zenoh's default
        if listen is None:
            listen = file_listen if file_listen is not None else () if mode == "client" else default_listen
        _set(conf, "listen/endpoints", list(listen))
        if connect is None:
            connect = file_connect or default_connect
        _set(conf, "connect/endpoints", list(connect))
        if retry_period_s is not None and _get(conf, "connect/retry") is None:
            period_ms = max(1, round(retry_period_s * 1000))
            _set(conf, "connect/retry", {"period_init_ms": period_ms, "period_max_ms": period_ms,
                                         "period_increase_factor": 1.0})  # fmt: skip
    except (zenoh.ZError, ValueError) as exc:
        where = "" if file is None else f" ({file})"
        raise SessionConfigError(f"Zenoh configuration refused{where}: {' '.join(str(exc).split())}") from exc
    if not insecure:
        check_exposure(conf, insecure_flag)
    return conf


def is_loopback(endpoint: str) -> bool:
    """Whether a Zenoh endpoint can be reached from this machine only.

    >>> [is_loopback(e) for e in ("tcp/127.0.0.1:7447", "tls/[::1]:7447", "tcp/localhost:1",
    ...                           "tcp/0.0.0.0:7447", "tcp/[::]:0", "udp/10.0.0.2:7447")]
    [True, True, True, False, False, False]
    """
    protocol, _, address = endpoint.partition("/")
    if protocol in _LOCAL_PROTOCOLS:
        return True
    address = address.split("#", 1)[0].split("?", 1)[0]
    host = address.rsplit(":", 1)[0] if ":" in address else address
    host = host.removeprefix("[").removesuffix("]")
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False  # a host name: it may resolve to any interface


def _mutual_tls(conf: zenoh.Config) -> bool:
    """Whether TLS links require a certificate of the site's authority from the other end."""
    tls = "transport/link/tls/"

    def has(name: str) -> bool:
        return bool(_get(conf, tls + name) or _get(conf, tls + name + "_base64"))

    return _get(conf, tls + "enable_mtls") is True and all(
        has(name) for name in ("root_ca_certificate", "listen_certificate", "listen_private_key")
    )


def unauthenticated_listeners(conf: zenoh.Config) -> list[str]:
    """The endpoints ``conf`` listens on beyond loopback without TLS (or QUIC) and mutual authentication.

    >>> unauthenticated_listeners(session_config(listen=["tcp/127.0.0.1:7447", "tcp/0.0.0.0:7448"], insecure=True))
    ['tcp/0.0.0.0:7448']
    """
    mtls = _mutual_tls(conf)
    return [
        endpoint
        for endpoint in _get(conf, "listen/endpoints") or ()
        if not (is_loopback(endpoint) or (endpoint.partition("/")[0] in SECURE_PROTOCOLS and mtls))
    ]


def scouting_on(conf: zenoh.Config) -> list[str]:
    """Which of multicast and gossip scouting ``conf`` turns on, in that order."""
    return [name for name in ("multicast", "gossip") if _get(conf, f"scouting/{name}/enabled") is True]


def exposure(conf: zenoh.Config) -> str | None:
    """How a session of ``conf`` can be reached unauthenticated from beyond this machine, in a few words; None: it cannot.

    What :func:`check_exposure` refuses, said once more where ``--insecure`` accepted it.

    >>> exposure(session_config(listen=["tcp/0.0.0.0:7447"], insecure=True))
    'listens on tcp/0.0.0.0:7447 without authentication: anyone on that network can command the robot'
    >>> exposure(session_config(listen=["tcp/127.0.0.1:7447"], insecure=True)) is None
    True
    """
    parts = []
    listeners = unauthenticated_listeners(conf)
    if listeners:
        parts.append(
            f"listens on {', '.join(listeners)} without authentication: anyone on that network can command the robot"
        )
    scouting = scouting_on(conf)
    if scouting:
        parts.append(f"{' and '.join(scouting)} scouting on: it announces itself to the network")
    return "; ".join(parts) or None


def check_exposure(conf: zenoh.Config, insecure_flag: str | None = "--insecure") -> None:
    """:class:`SessionConfigError` if ``conf`` can be reached unauthenticated beyond this machine.

    That is a listener on anything but loopback that is not TLS (or QUIC) with mutual
    authentication, multicast scouting, which answers anyone on the network, or gossip scouting,
    which tells every peer met where this process listens and connects it to the peers they know.
    """
    unless = f", or pass {insecure_flag} to accept the risk" if insecure_flag else ""
    for endpoint in unauthenticated_listeners(conf)[:1]:
        raise SessionConfigError(
            f"refusing to listen on {endpoint} without authentication: anyone on that network could "
            f"command the robot; {_HOW_TO_SECURE}{unless}"
        )
    scouting = scouting_on(conf)
    if "multicast" in scouting:
        raise SessionConfigError(
            "refusing multicast scouting: it announces this process to everyone on the network; "
            f"set scouting/multicast/enabled to false, {_HOW_TO_SECURE}{unless}"
        )
    if "gossip" in scouting:
        raise SessionConfigError(
            "refusing gossip scouting: it tells every peer this process meets where it listens, and "
            f"connects it to the peers they know; set scouting/gossip/enabled to false, {_HOW_TO_SECURE}{unless}"
        )
