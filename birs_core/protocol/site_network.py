"""A site network's folder: its authority, its people and the Zenoh configurations they get.

``birs secure init DIR`` writes::

    DIR/authority/ca.key, ca.crt  the site's certificate authority: keep it off people's laptops
    DIR/people.json               hosts, port, every person's role, the names revoked
    DIR/robot.json5               for the robot: TLS listener, mutual authentication, access control
    DIR/<name>.json5              for one person (supervisor.json5, viewer.json5 at first)
    DIR/certs/<name>.crt          every certificate, public, for inspection

Each ``.json5`` is a complete Zenoh configuration that carries its own key and certificates
inline (``*_base64``), so a person gets one file and ``--zenoh-config`` takes it as it is; it
holds a private key and is written 0600. The robot's access control allows by common name:
a supervisor may query, subscribe and command (put on ``birs/*/cmd/**``); a viewer may query
and subscribe only; anyone else, including a revoked person whose certificate is still signed,
may do nothing. Revoking a person rewrites ``robot.json5``; the robot reads it when it starts.
"""

from __future__ import annotations

import base64
import json
import os
import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from birs_core.protocol import keys
from birs_core.protocol.certificates import Issued, issue, new_authority, write_private
from birs_core.protocol.errors import ProtocolError

__all__ = [
    "DEFAULT_PORT",
    "ROBOT_NAME",
    "ROLES",
    "SiteNetwork",
    "SiteNetworkError",
    "add_person",
    "init_site",
    "load_site",
    "revoke_person",
]

DEFAULT_PORT = 7447
ROLES = ("supervisor", "viewer")
ROBOT_NAME = "birs-robot"  # the robot certificate's common name; no person may take it
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,62}")
_HOST = re.compile(r"[A-Za-z0-9.:_-]{1,253}")
_LOCAL_HOSTS = ("localhost", "127.0.0.1", "::1")  # the robot's certificate always names them
_FORMAT = 1

_OBSERVE_IN = ["declare_subscriber", "query", "declare_liveliness_subscriber", "liveliness_query"]
_OBSERVE_OUT = ["put", "delete", "reply", "declare_subscriber", "declare_queryable", "liveliness_token"]


class SiteNetworkError(ProtocolError):
    """A site folder that cannot be created, read or changed as asked."""


@dataclass(slots=True)
class SiteNetwork:
    """What ``people.json`` records."""

    folder: Path
    hosts: list[str]
    port: int
    people: dict[str, str] = field(default_factory=dict)  # name -> role
    revoked: list[str] = field(default_factory=list)

    @property
    def authority(self) -> Issued:
        """The site's certificate authority, read from ``authority/``."""
        try:
            return Issued(
                (self.folder / "authority" / "ca.key").read_bytes(),
                (self.folder / "authority" / "ca.crt").read_bytes(),
            )
        except OSError as exc:
            raise SiteNetworkError(f"{self.folder}: cannot read the site authority: {exc.strerror}") from exc

    def config_path(self, name: str) -> Path:
        """The Zenoh configuration of ``name`` (``robot.json5`` for the robot)."""
        return self.folder / f"{'robot' if name == ROBOT_NAME else name}.json5"


def _b64(pem: bytes) -> str:
    return base64.b64encode(pem).decode("ascii")


def _check_name(name: str) -> str:
    if not _NAME.fullmatch(name) or name.startswith("birs-") or name == "robot":
        raise SiteNetworkError(
            f"person name {name!r}: 1-63 letters, digits, '.', '-' or '_', not 'robot' or 'birs-...'"
        )
    return name


def _check_hosts(hosts: Iterable[str]) -> list[str]:
    checked = []
    for host in hosts:
        if not _HOST.fullmatch(host):
            raise SiteNetworkError(f"host {host!r} is not a host name or an IP address")
        if host not in checked:
            checked.append(host)
    return checked or ["localhost"]


def _write_json5(path: Path, comment: str, config: dict[str, Any]) -> None:
    text = "".join(f"// {line}\n" for line in comment.splitlines()) + json.dumps(config, indent=2) + "\n"
    write_private(path, text.encode("utf-8"))


def _base(tls: dict[str, Any]) -> dict[str, Any]:
    return {
        "mode": "peer",
        "scouting": {"multicast": {"enabled": False}, "gossip": {"enabled": False}},
        "transport": {"link": {"tls": tls}},
    }


def _person_config(site: SiteNetwork, name: str, issued: Issued, ca_pem: bytes) -> dict[str, Any]:
    config = _base(
        {
            "root_ca_certificate_base64": _b64(ca_pem),
            "connect_certificate_base64": _b64(issued.cert_pem),
            "connect_private_key_base64": _b64(issued.key_pem),
            "enable_mtls": True,
        }
    )
    config["listen"] = {"endpoints": []}
    config["connect"] = {"endpoints": [f"tls/{host}:{site.port}" for host in site.hosts]}
    return config


def _robot_config(site: SiteNetwork, issued: Issued, ca_pem: bytes) -> dict[str, Any]:
    config = _base(
        {
            "root_ca_certificate_base64": _b64(ca_pem),
            "listen_certificate_base64": _b64(issued.cert_pem),
            "listen_private_key_base64": _b64(issued.key_pem),
            "connect_certificate_base64": _b64(issued.cert_pem),
            "connect_private_key_base64": _b64(issued.key_pem),
            "enable_mtls": True,
        }
    )
    config["listen"] = {"endpoints": [f"tls/0.0.0.0:{site.port}"]}
    config["connect"] = {"endpoints": []}
    config["access_control"] = _access_control(site)
    return config


def _access_control(site: SiteNetwork) -> dict[str, Any]:
    """Deny by default; allow each role what it may do, matched by certificate common name."""
    everything = [f"{keys.ROOT}/**"]
    rules = [
        {"id": "observe-in", "permission": "allow", "flows": ["ingress"], "messages": _OBSERVE_IN,
         "key_exprs": everything},
        {"id": "observe-out", "permission": "allow", "flows": ["egress"], "messages": _OBSERVE_OUT,
         "key_exprs": everything},
        {"id": "command", "permission": "allow", "flows": ["ingress"], "messages": ["put"],
         "key_exprs": [f"{keys.ROOT}/*/cmd/**"]},
    ]  # fmt: skip
    grants = {"supervisor": ["observe-in", "observe-out", "command"], "viewer": ["observe-in", "observe-out"]}
    subjects, policies = [], []
    for role in ROLES:
        names = sorted(n for n, r in site.people.items() if r == role)
        if names:  # Zenoh refuses a subject that matches nobody
            subjects.append({"id": f"{role}s", "cert_common_names": names})
            policies.append({"id": f"{role}s", "rules": grants[role], "subjects": [f"{role}s"]})
    return {
        "enabled": True,
        "default_permission": "deny",
        "rules": rules,
        "subjects": subjects,
        "policies": policies,
    }


def _save(site: SiteNetwork) -> None:
    record = {"v": _FORMAT, "hosts": site.hosts, "port": site.port, "people": site.people,
              "revoked": site.revoked}  # fmt: skip
    tmp = site.folder / ".people.json.tmp"
    tmp.write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
    os.replace(tmp, site.folder / "people.json")


def _write_robot(site: SiteNetwork) -> None:
    authority = site.authority
    robot = issue(authority, ROBOT_NAME, hosts=tuple(dict.fromkeys([*site.hosts, *_LOCAL_HOSTS])))
    (site.folder / "certs" / "robot.crt").write_bytes(robot.cert_pem)
    people = ", ".join(f"{n} ({r})" for n, r in sorted(site.people.items())) or "nobody"
    _write_json5(
        site.config_path(ROBOT_NAME),
        "BIRS robot: birs robot --zenoh-config robot.json5 (holds the robot's private key: keep it 0600)\n"
        f"Who may do what: {people}. Rewritten by birs secure add/revoke; restart the robot to apply.",
        _robot_config(site, robot, authority.cert_pem),
    )


def _write_person(site: SiteNetwork, name: str) -> None:
    authority = site.authority
    person = issue(authority, name)
    (site.folder / "certs" / f"{name}.crt").write_bytes(person.cert_pem)
    role = site.people[name]
    _write_json5(
        site.config_path(name),
        f"BIRS {role} {name}: birs dashboard --zenoh-config {name}.json5\n"
        "Holds this person's private key: give it to them only, keep it 0600.",
        _person_config(site, name, person, authority.cert_pem),
    )


def init_site(folder: Path, hosts: Iterable[str] = (), port: int = DEFAULT_PORT) -> SiteNetwork:
    """Create the site's authority, the robot's and two people's (supervisor, viewer) files."""
    if not 0 < port < 65536:
        raise SiteNetworkError(f"port {port} is not a TCP port (1-65535)")
    site = SiteNetwork(folder, _check_hosts(hosts), port, {"supervisor": "supervisor", "viewer": "viewer"})
    if (folder / "authority").exists() or (folder / "people.json").exists():
        raise SiteNetworkError(
            f"{folder} already holds a site authority: to reissue everything, use a new folder"
        )
    if folder.exists() and (not folder.is_dir() or any(folder.iterdir())):
        raise SiteNetworkError(f"{folder} exists and is not an empty folder: name a new one")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "authority").mkdir(mode=0o700)
        (folder / "certs").mkdir(exist_ok=True)
        os.chmod(folder, 0o700)
        authority = new_authority(str(folder.resolve().name))
        write_private(folder / "authority" / "ca.key", authority.key_pem)
        (folder / "authority" / "ca.crt").write_bytes(authority.cert_pem)
        (folder / "certs" / "ca.crt").write_bytes(authority.cert_pem)
        for name in site.people:
            _write_person(site, name)
        _write_robot(site)
        _save(site)
    except OSError as exc:
        raise SiteNetworkError(f"{folder}: cannot write the site network: {exc}") from exc
    return site


def load_site(folder: Path) -> SiteNetwork:
    """The site network recorded in ``folder/people.json``."""
    path = folder / "people.json"
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
        site = SiteNetwork(
            folder,
            _check_hosts(record["hosts"]),
            int(record["port"]),
            {str(n): str(r) for n, r in record["people"].items()},
            [str(n) for n in record["revoked"]],
        )
    except OSError as exc:
        raise SiteNetworkError(
            f"{path}: cannot read it ({exc.strerror}); run birs secure init first"
        ) from exc
    except (ValueError, KeyError, TypeError, AttributeError, RecursionError) as exc:
        raise SiteNetworkError(f"{path}: not a BIRS site network record") from exc
    if record.get("v") != _FORMAT or any(r not in ROLES for r in site.people.values()):
        raise SiteNetworkError(f"{path}: not a BIRS site network record (format {_FORMAT})")
    return site


def add_person(folder: Path, name: str, role: str) -> Path:
    """Issue ``name`` a certificate for ``role``; returns their Zenoh configuration file."""
    site = load_site(folder)
    _check_name(name)
    if role not in ROLES:
        raise SiteNetworkError(f"role {role!r}: one of {', '.join(ROLES)}")
    if name in site.revoked:
        raise SiteNetworkError(f"{name} was revoked and their certificate may still exist: choose a new name")
    if name in site.people:
        raise SiteNetworkError(f"{name} already has a certificate ({site.people[name]}); revoke it first")
    site.people[name] = role
    try:
        _write_person(site, name)
        _write_robot(site)
        _save(site)
    except OSError as exc:
        raise SiteNetworkError(f"{folder}: cannot write {name}'s files: {exc}") from exc
    return site.config_path(name)


def revoke_person(folder: Path, name: str) -> None:
    """Take ``name`` out of the robot's access control for good and delete their file here."""
    site = load_site(folder)
    if name not in site.people:
        raise SiteNetworkError(f"{name} is not a person of this site ({', '.join(sorted(site.people))})")
    del site.people[name]
    site.revoked.append(name)
    try:
        _write_robot(site)
        _save(site)
        site.config_path(name).unlink(missing_ok=True)
    except OSError as exc:
        raise SiteNetworkError(f"{folder}: cannot revoke {name}: {exc}") from exc
