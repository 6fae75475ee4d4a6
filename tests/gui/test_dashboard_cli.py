"""``birs demo`` and ``birs dashboard``: both processes up on 127.0.0.1, both gone after Ctrl-C."""

from __future__ import annotations

import asyncio
import contextlib
import datetime as dt
import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from tornado.websocket import websocket_connect

from birs_core.cache_folder import cache_folder
from birs_core.cli import build_parser
from birs_core.cli import demo as demo_cli
from birs_core.cli.dashboard import (
    CULL_AFTER_S,
    DEFAULT_PORT,
    DashboardError,
    dashboard_environment,
    port_free,
    serve_at,
    voila_command,
    voila_environment,
)
from birs_core.cli.demo import robot_command, robot_endpoint
from tests.gui.processes import free_port, stop, wait_for_port

pytestmark = [pytest.mark.slow, pytest.mark.timeout(180)]

REPO = Path(__file__).resolve().parents[2]


def children(pid: int) -> list[int]:
    """Every descendant of ``pid`` (from /proc)."""
    found: list[int] = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            ppid = int(stat.rsplit(")", 1)[1].split()[1])
            if ppid == pid:
                found += [int(entry.name), *children(int(entry.name))]
    return found


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_both_commands_are_registered_with_their_options() -> None:
    parser = build_parser()
    args = parser.parse_args(["demo", "model.ifc", "--port", "9000", "--robot-id", "r2"])
    assert (str(args.model), args.port, args.robot_id) == ("model.ifc", 9000, "r2")
    args = parser.parse_args(["dashboard", "--port", "9001", "--zenoh-config", "z.json5"])
    assert (args.port, str(args.zenoh_config)) == (9001, "z.json5")
    with pytest.raises(SystemExit):
        parser.parse_args(["demo", "--robot-id", "bad/id"])
    with pytest.raises(SystemExit):
        parser.parse_args(["dashboard", "--port", "70000"])


def test_voila_is_bound_to_localhost_and_told_where_the_robot_is() -> None:
    argv = voila_command(Path("nb.ipynb"), 8999)
    assert "--Voila.ip=127.0.0.1" in argv and "--port=8999" in argv and "--no-browser" in argv
    assert "--Voila.port_retries=0" in argv  # Voila may not move to another port than the one printed
    assert "--template=birs" in argv and "--Voila.token=" in argv
    assert f"--MappingKernelManager.cull_idle_timeout={CULL_AFTER_S}" in argv
    # the kernels' output (a traceback when one is stopped while it starts) goes to the user's cache
    kernel_log = cache_folder() / "logs" / "dashboard-kernels-8999.log"
    assert f"--DisconnectedKernelCuller.kernel_log={kernel_log}" in argv
    env = dashboard_environment({"BIRS_ROBOT_ID": "old", "PATH": "/bin"}, connect="tcp/127.0.0.1:1",
                                zenoh_config=None, robot_id=None)  # fmt: skip
    assert env == {"PATH": "/bin", "BIRS_ZENOH_CONNECT": "tcp/127.0.0.1:1"}
    assert robot_command("b.ifc", "r", "tcp/127.0.0.1:2")[3:] == ["robot", "b.ifc", "--robot-id", "r", "--listen",
                                                                  "tcp/127.0.0.1:2"]  # fmt: skip


def test_a_missing_zenoh_config_is_one_line_and_exit_code_2(tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "birs_core", "dashboard", "--zenoh-config", str(tmp_path / "none.json5")],
        capture_output=True, text=True, timeout=60, check=False,
    )  # fmt: skip
    assert result.returncode == 2
    assert result.stderr.strip().endswith("none.json5: no such Zenoh configuration file")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_demo_serves_the_dashboard_and_stops_robot_and_voila_on_ctrl_c(tmp_path: Path, sig: int) -> None:
    port, zenoh_port = free_port(), free_port()
    log = tmp_path / "demo.log"
    argv = [
        sys.executable,
        "-m",
        "birs_core",
        "demo",
        "--port",
        str(port),
        "--endpoint",
        f"tcp/127.0.0.1:{zenoh_port}",
    ]
    with log.open("wb") as out:
        demo = subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                start_new_session=True, cwd=tmp_path)  # fmt: skip
    try:
        wait_for_port(port, 60.0, demo)
        wait_for_port(zenoh_port, 60.0, demo)
        deadline = time.monotonic() + 60
        while "BIRS dashboard:" not in log.read_text() and time.monotonic() < deadline:
            time.sleep(0.2)
        assert f"BIRS dashboard: http://127.0.0.1:{port}/" in log.read_text()
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/voila/static/voila.js", timeout=30) as response:
            assert response.status == 200
        # a page: Voila hands it the pre-heated kernel and starts the next, which is still answering
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=60) as response:
            assert response.status == 200
            page = response.read().decode("utf-8", "replace")
        ask_the_kernel_as_the_page_does(port, page)
        spawned = children(demo.pid)
        assert len(spawned) >= 2
        os.kill(demo.pid, sig)
        assert demo.wait(40) == 0
        deadline = time.monotonic() + 10
        while any(alive(p) for p in spawned) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not [p for p in spawned if alive(p)]
        text = log.read_text(errors="replace")
        assert "Traceback" not in text  # stopped while a kernel answers
        # issue 25, item 14: no line that is not for the supervisor; the one URL is BIRS's own
        assert "is not trusted" not in text and "websocket_ping_timeout" not in text, text
        assert "Voilà is running at" not in text and text.count(f"http://127.0.0.1:{port}/") == 1, text
    finally:
        stop(demo)


def ask_the_kernel_as_the_page_does(port: int, page: str) -> None:
    """Open the websocket of the kernel Voila gave ``page`` and wait for its answer to a
    kernel_info_request, as the page's script does: by then the server has logged what a page's
    connection makes it log."""
    kernel = re.search(r'"kernelId": "([0-9a-f-]+)"', page)
    assert kernel is not None, page[:500]
    url = f"ws://127.0.0.1:{port}/api/kernels/{kernel.group(1)}/channels?session_id=birs-test"
    header = {"msg_id": "info-1", "msg_type": "kernel_info_request", "session": "birs-test",
              "username": "test", "version": "5.3", "date": dt.datetime.now(dt.UTC).isoformat()}  # fmt: skip
    request = {"header": header, "parent_header": {}, "metadata": {}, "content": {}, "channel": "shell"}

    async def ask() -> None:
        connection = await websocket_connect(url)
        try:
            await connection.write_message(json.dumps(request))
            while True:
                message = await asyncio.wait_for(connection.read_message(), 60.0)
                assert message is not None, "the kernel's websocket closed before it answered"
                if isinstance(message, str) and json.loads(message)["msg_type"] == "kernel_info_reply":
                    return
        finally:
            connection.close()
            while await asyncio.wait_for(connection.read_message(), 30.0) is not None:
                pass  # until the server's close frame: the socket is closed before the loop ends

    asyncio.run(ask())


@contextlib.contextmanager
def listening(port: int, *, reuse_address: bool = False) -> Iterator[bool]:
    """Hold ``127.0.0.1:port`` with a listening socket (SO_REUSEADDR as tornado's, if asked); yields
    False when someone else holds it already."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as holder:
        if reuse_address:
            holder.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            holder.bind(("127.0.0.1", port))
        except OSError:
            yield False
            return
        holder.listen()
        yield True


def time_wait_sockets(port: int) -> int:
    """How many TCP sockets on 127.0.0.1:``port`` are in TIME-WAIT (``/proc/net/tcp`` state 06)."""
    local = f"0100007F:{port:04X}"
    rows = Path("/proc/net/tcp").read_text().splitlines()[1:]
    return sum(1 for row in rows if row.split()[1] == local and row.split()[3] == "06")


@contextlib.contextmanager
def left_in_time_wait() -> Iterator[int]:
    """A port on 127.0.0.1 that only a TIME-WAIT socket holds, as after a server's Ctrl-C.

    The side that closes first keeps TIME-WAIT: here the server's accepted socket, whose local
    port is the listening port, closes before its client. The server sets SO_REUSEADDR as
    tornado's does: Linux lets a new listener past a TIME-WAIT socket only when both set it.
    """
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as server:
        server.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        server.bind(("127.0.0.1", 0))
        server.listen()
        port: int = server.getsockname()[1]
        with socket.create_connection(("127.0.0.1", port), timeout=5.0) as client:
            accepted, _ = server.accept()
            accepted.close()  # the server's side first: it goes through FIN-WAIT to TIME-WAIT
            assert client.recv(1) == b""  # the client saw the server's FIN
    deadline = time.monotonic() + 10  # the client's FIN reaches the server's socket
    while not time_wait_sockets(port) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert time_wait_sockets(port), f"no TIME-WAIT socket on port {port}"
    yield port


def test_a_port_only_a_time_wait_socket_holds_is_free_as_the_server_binds_it() -> None:
    """Right after Ctrl-C the old dashboard's connections linger in TIME-WAIT for a minute; Voila
    (tornado) binds with SO_REUSEADDR and would listen there, so the check must not refuse it."""
    with left_in_time_wait() as port:
        assert port_free("127.0.0.1", port, reuse_address=True)
        # Zenoh's listener does not reuse the address: for the robot's endpoint the port is taken
        with pytest.raises(DashboardError, match=f"port {port} on 127.0.0.1 is in use"):
            robot_endpoint(f"tcp/127.0.0.1:{port}")
        with listening(port, reuse_address=True) as held:
            assert held and not port_free("127.0.0.1", port, reuse_address=True)  # a live listener holds it


def test_a_port_asked_for_and_taken_is_one_line_and_exit_code_2() -> None:
    port = free_port()
    with listening(port):
        result = subprocess.run(
            [sys.executable, "-m", "birs_core", "dashboard", "--port", str(port)],
            capture_output=True, text=True, timeout=60, check=False,
        )  # fmt: skip
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1
    assert f"port {port} on 127.0.0.1 is in use" in result.stderr and "--port" in result.stderr
    assert "Traceback" not in result.stderr


def test_a_taken_zenoh_endpoint_asked_for_is_refused_and_the_default_gives_way(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    port = free_port()
    with listening(port):
        with pytest.raises(DashboardError, match=f"port {port} on 127.0.0.1 is in use"):
            robot_endpoint(f"tcp/127.0.0.1:{port}")
        monkeypatch.setattr(demo_cli, "DEFAULT_CONNECT", f"tcp/127.0.0.1:{port}")
        endpoint, host, chosen = robot_endpoint(None)
    assert host == "127.0.0.1" and chosen != port and endpoint == f"tcp/127.0.0.1:{chosen}"
    assert f"port {port} is in use" in capsys.readouterr().err
    with pytest.raises(DashboardError, match="expected tcp/HOST:PORT"):
        robot_endpoint("udp/1.2.3.4")


def test_beyond_loopback_the_dashboard_needs_a_token_that_the_url_carries() -> None:
    local = serve_at("127.0.0.1", 8866)
    assert local.token == "" and local.url == "http://127.0.0.1:8866/"
    site = serve_at("192.0.2.7", 8866)
    assert len(site.token) >= 32 and site.url == f"http://192.0.2.7:8866/?token={site.token}"
    assert serve_at("192.0.2.7", 8866).token != site.token  # fresh each time
    argv = voila_command(Path("nb.ipynb"), 8866, ip="192.0.2.7", token=site.token)
    assert f"--Voila.token={site.token}" in argv and "--Voila.ip=192.0.2.7" in argv


def test_voila_refuses_a_request_without_the_token(tmp_path: Path) -> None:
    port = free_port()
    token = serve_at("192.0.2.7", port).token
    env = voila_environment({**os.environ, "BIRS_ZENOH_CONNECT": f"tcp/127.0.0.1:{free_port()}"})
    argv = voila_command(
        REPO / "notebooks" / "dashboard.ipynb", port, token=token
    )  # on loopback: tests stay here
    with (tmp_path / "voila.log").open("wb") as log:
        voila = subprocess.Popen(argv, env=env, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                 start_new_session=True)  # fmt: skip
    try:
        wait_for_port(port, 60.0, voila)
        static = f"http://127.0.0.1:{port}/voila/static/voila.js"
        with urllib.request.urlopen(f"{static}?token={token}", timeout=30) as response:
            assert response.status == 200
        opener = urllib.request.build_opener(NoRedirect)
        with pytest.raises(urllib.error.HTTPError) as refused:
            opener.open(f"http://127.0.0.1:{port}/", timeout=30)
        refused.value.close()
        assert refused.value.code in (302, 401, 403)
        with pytest.raises(urllib.error.HTTPError) as wrong:
            opener.open(f"http://127.0.0.1:{port}/?token=not-{token}", timeout=30)
        wrong.value.close()
        assert wrong.value.code in (302, 401, 403)
    finally:
        stop(voila)


class NoRedirect(urllib.request.HTTPRedirectHandler):
    """Report a redirect (to a login page) as what it is."""

    def redirect_request(self, *args: object, **kwargs: object) -> None:
        return None


def test_with_the_default_port_taken_the_demo_prints_a_url_that_answers_once_the_robot_is_up(
    tmp_path: Path, browser: Any
) -> None:
    zenoh_port = free_port()
    log = tmp_path / "demo.log"
    with listening(DEFAULT_PORT):  # taken: by us, or already by another dashboard
        with log.open("wb") as out:
            demo = subprocess.Popen(
                [sys.executable, "-m", "birs_core", "demo", "--endpoint", f"tcp/127.0.0.1:{zenoh_port}"],
                stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True, cwd=tmp_path,
            )  # fmt: skip
        try:
            deadline = time.monotonic() + 120
            while "BIRS dashboard:" not in log.read_text() and time.monotonic() < deadline:
                assert demo.poll() is None, log.read_text()
                time.sleep(0.5)
            text = log.read_text()
            printed = re.findall(r"BIRS dashboard: (http://127\.0\.0\.1:(\d+)/)", text)
            assert len(printed) == 1, text
            url, port = printed[0]
            assert int(port) != DEFAULT_PORT
            assert f"port {DEFAULT_PORT} is in use" in text
            assert "site status of" in text
            assert text.index("serving birs/") < text.index("BIRS dashboard:")  # printed once the robot is up
            with urllib.request.urlopen(url, timeout=60) as response:
                assert response.status == 200
                page = response.read().decode("utf-8", "replace")
            assert "dashboard.ipynb" in page or "voila" in page.lower()
            assert "cdn.jsdelivr.net" not in page  # no Font Awesome from a CDN
            context = browser.new_context()
            try:
                tab = context.new_page()
                tab.goto(url)  # the dashboard itself, in Chromium, from the printed URL
                tab.wait_for_selector(".birs-connection-online", timeout=90_000)
                tab.wait_for_selector(".birs-map img.leaflet-image-layer", timeout=60_000)
            finally:
                context.close()
        finally:
            stop(demo)
