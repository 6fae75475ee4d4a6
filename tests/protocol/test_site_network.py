"""``birs secure``: the site authority, the certificates it signs and the Zenoh configs it writes.

What these files let a robot and its clients do over a network is checked with real processes
in tests/robot/test_secure_network.py; here, what the files hold and who may read them.
"""

from __future__ import annotations

import base64
import ipaddress
import json
import stat
from pathlib import Path
from typing import Any

import pytest
from cryptography import x509
from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

from birs_core.cli import main as birs
from birs_core.protocol.site_network import ROBOT_NAME, load_site


def _config(path: Path) -> Any:
    return json.loads(
        "".join(line for line in path.read_text().splitlines(True) if not line.startswith("//"))
    )


def _cert(config: dict[str, Any], side: str) -> x509.Certificate:
    return x509.load_pem_x509_certificate(
        base64.b64decode(config["transport"]["link"]["tls"][f"{side}_certificate_base64"])
    )


def _mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


@pytest.fixture
def site(tmp_path: Path) -> Path:
    folder = tmp_path / "site"
    assert (
        birs(
            [
                "secure",
                "init",
                str(folder),
                "--host",
                "robot.site",
                "--host",
                "192.168.1.20",
                "--port",
                "7600",
            ]
        )
        == 0
    )
    return folder


def test_init_writes_the_robots_and_two_peoples_configs_readable_by_the_owner_only(site: Path) -> None:
    for name in ("robot", "supervisor", "viewer"):
        assert _mode(site / f"{name}.json5") == 0o600
    assert _mode(site / "authority" / "ca.key") == 0o600
    assert _mode(site / "authority") == 0o700 and _mode(site) == 0o700


def test_the_authoritys_key_is_in_no_config_that_people_get(site: Path) -> None:
    ca_key = (site / "authority" / "ca.key").read_bytes()
    body = b"".join(ca_key.splitlines()[1:-1])  # the key without its PEM armour
    for config in site.glob("*.json5"):
        text = config.read_bytes()
        assert base64.b64encode(ca_key) not in text and body not in text
    assert not any(p.name == "ca.key" for p in site.rglob("*") if p.parent.name != "authority")


def test_every_certificate_is_signed_by_the_site_authority_for_its_role(site: Path) -> None:
    ca = x509.load_pem_x509_certificate((site / "authority" / "ca.crt").read_bytes())
    robot = _cert(_config(site / "robot.json5"), "listen")
    robot.verify_directly_issued_by(ca)
    names = robot.extensions.get_extension_for_class(x509.SubjectAlternativeName).value
    assert "robot.site" in names.get_values_for_type(x509.DNSName)
    assert ipaddress.ip_address("192.168.1.20") in names.get_values_for_type(x509.IPAddress)
    for person in ("supervisor", "viewer"):
        cert = _cert(_config(site / f"{person}.json5"), "connect")
        cert.verify_directly_issued_by(ca)
        assert cert.subject.get_attributes_for_oid(NameOID.COMMON_NAME)[0].value == person
        usage = cert.extensions.get_extension_for_class(x509.ExtendedKeyUsage).value
        assert list(usage) == [ExtendedKeyUsageOID.CLIENT_AUTH]  # a person cannot pose as the robot


def test_the_configs_use_mutual_tls_and_the_robot_allows_each_role_by_name(site: Path) -> None:
    robot = _config(site / "robot.json5")
    assert robot["listen"]["endpoints"] == ["tls/0.0.0.0:7600"]
    assert robot["transport"]["link"]["tls"]["enable_mtls"] is True
    acl = robot["access_control"]
    assert acl["enabled"] is True and acl["default_permission"] == "deny"
    rules = {rule["id"]: rule for rule in acl["rules"]}
    assert rules["command"]["messages"] == ["put"] and rules["command"]["key_exprs"] == ["birs/*/cmd/**"]
    assert "put" not in rules["observe-in"]["messages"]  # watching never lets a command in
    subjects = {s["id"]: s["cert_common_names"] for s in acl["subjects"]}
    assert subjects == {"supervisors": ["supervisor"], "viewers": ["viewer"]}
    policies = {p["id"]: p["rules"] for p in acl["policies"]}
    assert "command" in policies["supervisors"] and "command" not in policies["viewers"]
    supervisor = _config(site / "supervisor.json5")
    assert supervisor["connect"]["endpoints"] == ["tls/robot.site:7600", "tls/192.168.1.20:7600"]
    assert supervisor["listen"]["endpoints"] == [] and supervisor["scouting"]["multicast"]["enabled"] is False


def test_a_person_added_then_revoked_is_in_then_out_of_the_robots_access_control(site: Path) -> None:
    assert birs(["secure", "add", str(site), "alice", "--role", "supervisor"]) == 0
    assert _mode(site / "alice.json5") == 0o600
    subjects = {
        s["id"]: s["cert_common_names"] for s in _config(site / "robot.json5")["access_control"]["subjects"]
    }
    assert subjects["supervisors"] == ["alice", "supervisor"]
    assert birs(["secure", "revoke", str(site), "alice"]) == 0
    assert not (site / "alice.json5").exists()
    subjects = {
        s["id"]: s["cert_common_names"] for s in _config(site / "robot.json5")["access_control"]["subjects"]
    }
    assert subjects["supervisors"] == ["supervisor"]
    assert load_site(site).revoked == ["alice"]


def test_a_revoked_name_is_never_issued_again(site: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert birs(["secure", "revoke", str(site), "viewer"]) == 0
    capsys.readouterr()
    assert birs(["secure", "add", str(site), "viewer"]) == 2
    assert "revoked" in capsys.readouterr().err
    assert "viewers" not in {s["id"] for s in _config(site / "robot.json5")["access_control"]["subjects"]}


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["add", "{site}", "../etc"], "person name"),
        (["add", "{site}", ROBOT_NAME], "person name"),
        (["add", "{site}", "supervisor"], "already has a certificate"),
        (["revoke", "{site}", "nobody"], "not a person of this site"),
        (["init", "{site}"], "already holds a site authority"),
        (["add", "{missing}", "bob"], "run birs secure init first"),
        (["init", "{missing}", "--host", "bad host!"], "not a host name"),
        (["init", "{site}/certs"], "not an empty folder"),
        (["init", "{site}/people.json"], "not an empty folder"),
    ],
)
def test_bad_requests_are_one_line_errors(
    site: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    capsys.readouterr()
    args = [a.format(site=site, missing=tmp_path / "missing") for a in argv]
    assert birs(["secure", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_a_corrupt_people_record_is_a_one_line_error(site: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (site / "people.json").write_text("[" * 100_000, encoding="utf-8")
    capsys.readouterr()
    assert birs(["secure", "add", str(site), "bob"]) == 2
    assert "not a BIRS site network record" in capsys.readouterr().err
