"""``birs dashboard``: the Voila supervisor dashboard alone, to join robots that run elsewhere.

Voila serves ``notebooks/dashboard.ipynb`` bound to 127.0.0.1 (``--ip`` elsewhere, then only
with the printed token); the notebook's kernel reads the robot's endpoint from the environment
(``BIRS_ZENOH_CONNECT``, ``BIRS_ZENOH_CONFIG``, ``BIRS_ROBOT_ID``: ``birs_gui.config``). The
helpers here also serve ``birs demo``, which starts a robot beside it.

- The port is free or the command fails in one line: the default 8866 gives way to a free port
  when taken, and Voila never moves to another port by itself, so the printed URL is the one that
  answers; it is printed only once it answers (and, for the demo, once the robot listens).
- A kernel no page is connected to is shut down after ``CULL_AFTER_S`` (``birs_gui.culling``).
- The page is Voila's lab template without its CDN links (``birs_gui/voila/templates/birs``):
  nothing is asked of the internet.

Children run in their own process groups and are stopped in order, SIGTERM first, on Ctrl-C or
SIGTERM, so that no Voila kernel or robot outlives the command.
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import ipaddress
import json
import os
import secrets
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import FrameType

from birs_core.cache_folder import cache_folder
from birs_core.cli.arguments import checked
from birs_core.errors import BirsError
from birs_core.protocol.keys import DEFAULT_ENDPOINT
from birs_core.protocol.session import session_config

__all__ = [
    "CULL_AFTER_S",
    "DEFAULT_CONNECT",
    "DEFAULT_PORT",
    "Served",
    "choose_port",
    "dashboard_environment",
    "dashboard_notebook",
    "http_answers",
    "port_free",
    "register",
    "run",
    "serve_at",
    "supervise",
    "tcp_answers",
    "voila_command",
]

DEFAULT_PORT = 8866  # Voila's own default HTTP port
DEFAULT_CONNECT = DEFAULT_ENDPOINT  # where `birs robot` listens by default
_STOP_GRACE_S = 10.0  # how long a child may take to stop after SIGTERM before SIGKILL [s]
CULL_AFTER_S = 60  # a kernel no page is connected to is shut down after this [s]
CULL_EVERY_S = 10  # how often the kernels are checked [s]
# a JUPYTER_PATH entry: holds voila/templates/birs
_JUPYTER_DATA = Path(__file__).resolve().parents[2] / "birs_gui"
# a JUPYTER_CONFIG_PATH entry: holds voila.json, which leaves out the lines not for the supervisor
_JUPYTER_CONFIG = _JUPYTER_DATA / "jupyter_config"

_NOTEBOOK_SOURCE = "from birs_gui.app import dashboard\n\ndashboard()"


class DashboardError(BirsError):
    """The dashboard (or the robot beside it) could not be started."""


def dashboard_notebook() -> Path:
    """``notebooks/dashboard.ipynb`` of the checkout, else a copy written to a temporary folder."""
    here = Path(__file__).resolve().parents[2] / "notebooks" / "dashboard.ipynb"
    if here.is_file():
        return here
    folder = Path(tempfile.mkdtemp(prefix="birs-dashboard-"))
    notebook = {
        "cells": [
            {
                "cell_type": "code",
                "execution_count": None,
                "id": "birs-app",
                "metadata": {},
                "outputs": [],
                "source": _NOTEBOOK_SOURCE,
            }
        ],
        "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}},
        "nbformat": 4,
        "nbformat_minor": 5,
    }
    path = folder / "dashboard.ipynb"
    path.write_text(json.dumps(notebook), encoding="utf-8")
    return path


def voila_command(notebook: Path, port: int, *, ip: str = "127.0.0.1", token: str = "") -> list[str]:
    """Voila serving ``notebook`` on ``ip:port``, no browser, no traceback ever shown on the page.

    One kernel is kept pre-heated (the notebook already run, the Zenoh session already open), so
    a page opens without waiting for a kernel to start: the map is drawn seconds sooner. Voila
    may not try another port (the printed URL must be the one that answers); a kernel whose page
    has gone is shut down (:data:`CULL_AFTER_S`); ``token`` (required beyond loopback) guards
    every request; the kernels' output goes to :func:`kernel_log_path`, not to the terminal
    (``birs_gui.culling``).
    """
    return [
        sys.executable, "-m", "voila", str(notebook),
        f"--port={port}", "--no-browser", f"--Voila.ip={ip}", "--show_tracebacks=False",
        "--preheat_kernel=True", "--pool_size=1", "--Voila.port_retries=0", "--template=birs",
        "--VoilaConfiguration.multi_kernel_manager_class=birs_gui.culling.DisconnectedKernelCuller",
        f"--MappingKernelManager.cull_idle_timeout={CULL_AFTER_S}",
        f"--MappingKernelManager.cull_interval={CULL_EVERY_S}",
        f"--Voila.token={token}",
        f"--DisconnectedKernelCuller.kernel_log={kernel_log_path(port)}",
    ]  # fmt: skip


def notary_files() -> tuple[Path, Path]:
    """The signature database and the secret that trust the dashboard's notebook: in the per-user
    cache folder, so that the user's own Jupyter data is left alone."""
    folder = cache_folder() / "notary"
    return folder / "nbsignatures.db", folder / "notebook_secret"


def trust_notebook(notebook: Path) -> list[str]:
    """Sign ``notebook`` in :func:`notary_files`; the Voila options that look there.

    The notebook is BIRS's own, so trusting it is true; unsigned, Voila warns on the terminal
    at every page ("Notebook dashboard.ipynb is not trusted"). Signed at every start: the
    cache folder may have been emptied, and Voila pointed at a store that does not exist fails
    every page. Without nbformat (no Voila either) there is nothing to sign and no option: the
    dashboard's start says what is missing.
    """
    try:
        import nbformat
        from nbformat.sign import NotebookNotary
    except ImportError:
        return []
    database, secret = notary_files()
    database.parent.mkdir(parents=True, exist_ok=True)
    with NotebookNotary(db_file=str(database), secret_file=str(secret)) as notary:  # type: ignore[no-untyped-call]
        notary.sign(nbformat.read(notebook, as_version=4))  # type: ignore[no-untyped-call]
    return [f"--NotebookNotary.db_file={database}", f"--NotebookNotary.secret_file={secret}"]


def kernel_log_path(port: int) -> Path:
    """Where the dashboard on ``port`` writes its kernels' output: the per-user cache folder."""
    return cache_folder() / "logs" / f"dashboard-kernels-{port}.log"


def voila_environment(env: Mapping[str, str]) -> dict[str, str]:
    """``env`` with the birs Voila template on ``JUPYTER_PATH``, its logging on
    ``JUPYTER_CONFIG_PATH`` (``birs_gui.voila_log``) and the checkout importable (the culling
    kernel manager and the log filter run in the Voila server)."""
    out = dict(env)
    out["JUPYTER_PATH"] = os.pathsep.join(p for p in (str(_JUPYTER_DATA), env.get("JUPYTER_PATH", "")) if p)
    config = (str(_JUPYTER_CONFIG), env.get("JUPYTER_CONFIG_PATH", ""))
    out["JUPYTER_CONFIG_PATH"] = os.pathsep.join(p for p in config if p)
    root = str(_JUPYTER_DATA.parent)
    out["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH", "")) if p)
    return out


# -- the port and the URL ---------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Served:
    """Where the dashboard answers."""

    ip: str  # the address Voila listens on
    port: int
    token: str  # "" on loopback
    url: str  # what to open, with the token

    @property
    def probe(self) -> str:
        """A cheap URL of the same server that answers 200 once it is up (no kernel started)."""
        query = f"?token={self.token}" if self.token else ""
        return f"http://{_url_host(self.ip)}:{self.port}/voila/static/voila.js{query}"


def is_loopback(host: str) -> bool:
    """Whether ``host`` is this machine only.

    >>> is_loopback("127.0.0.1"), is_loopback("localhost"), is_loopback("0.0.0.0"), is_loopback("::1")
    (True, True, False, True)
    """
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _url_host(ip: str) -> str:
    if ip in ("0.0.0.0", "::", ""):  # every interface: name the machine
        return socket.gethostname()
    return f"[{ip}]" if ":" in ip else ip


def serve_at(ip: str, port: int) -> Served:
    """The dashboard's address: beyond loopback a fresh token guards it and the URL carries it."""
    token = "" if is_loopback(ip) else secrets.token_urlsafe(24)
    url = f"http://{_url_host(ip)}:{port}/" + (f"?token={token}" if token else "")
    return Served(ip, port, token, url)


def port_free(host: str, port: int, *, reuse_address: bool) -> bool:
    """Whether a TCP server could listen on ``host:port`` now, binding as that server does.

    ``reuse_address``: the server sets SO_REUSEADDR, as Voila's (tornado's) does and Zenoh's does
    not. Such a server may listen where only TIME-WAIT sockets hold the port (the connections
    of a dashboard just stopped, for a minute after Ctrl-C), so the probe binds the same way; a
    live listener still holds it either way.
    """
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        if reuse_address:
            probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind((host, port))
        except OSError as exc:
            if exc.errno in (errno.EADDRINUSE, errno.EACCES):
                return False
            raise DashboardError(f"cannot listen on {host}:{port}: {exc.strerror or exc}") from None
    return True


def free_port(host: str) -> int:
    """A TCP port nothing listens on at ``host``, chosen by the system."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        probe.bind((host, 0))
        port: int = probe.getsockname()[1]
    return port


def choose_port(
    requested: int | None, host: str, default: int, what: str, option: str, *, reuse_address: bool
) -> tuple[int, str]:
    """The port to use and a note for the user ("" if none).

    A port asked for and taken is a one-line :class:`DashboardError`; the default, taken, gives
    way to a free port, with a note saying so. ``reuse_address``: as :func:`port_free`.
    """
    if requested is not None:
        if not port_free(host, requested, reuse_address=reuse_address):
            raise DashboardError(
                f"port {requested} on {host} is in use (another dashboard or demo?): choose another "
                f"with {option}, or leave {option} out to take a free one"
            )
        return requested, ""
    if port_free(host, default, reuse_address=reuse_address):
        return default, ""
    port = free_port(host)
    return port, f"birs: port {default} is in use (another dashboard or demo?): the {what} uses {port}"


def http_answers(url: str) -> bool:
    """Whether ``url`` answers 200 within a second."""
    try:
        with urllib.request.urlopen(url, timeout=1.0) as reply:
            return int(reply.status) == 200
    except (OSError, urllib.error.URLError, ValueError):
        return False


def tcp_answers(host: str, port: int) -> bool:
    """Whether something accepts TCP connections on ``host:port``."""
    try:
        with socket.create_connection((host, port), timeout=1.0):
            return True
    except OSError:
        return False


def dashboard_environment(
    base: Mapping[str, str], *, connect: str | None, zenoh_config: Path | None, robot_id: str | None
) -> dict[str, str]:
    """``base`` plus the variables ``birs_gui.config.DashboardConfig.from_env`` reads.

    >>> dashboard_environment({}, connect="tcp/127.0.0.1:7450", zenoh_config=None, robot_id="r2")
    {'BIRS_ZENOH_CONNECT': 'tcp/127.0.0.1:7450', 'BIRS_ROBOT_ID': 'r2'}
    """
    env = dict(base)
    for name, value in (
        ("BIRS_ZENOH_CONNECT", connect),
        ("BIRS_ZENOH_CONFIG", None if zenoh_config is None else str(zenoh_config.resolve())),
        ("BIRS_ROBOT_ID", robot_id),
    ):
        if value is not None:
            env[name] = value
        else:
            env.pop(name, None)
    return env


def port_number(text: str) -> int:
    """A TCP port 1..65535, for argparse."""
    return checked(text, int, lambda port: 0 < port < 65536, "is not a TCP port (1-65535)")


@contextlib.contextmanager
def _interruptible() -> Iterator[None]:
    """Ctrl-C and SIGTERM both raise KeyboardInterrupt while children run (even where a parent
    shell started us with SIGINT ignored), so both stop them the same way."""

    def on_signal(signum: int, frame: FrameType | None) -> None:
        raise KeyboardInterrupt

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


def _stop(process: subprocess.Popen[bytes]) -> None:
    """SIGTERM to the child's process group (Voila would ask to confirm a SIGINT), then SIGKILL."""
    if process.poll() is not None:
        return
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGTERM)
    try:
        process.wait(_STOP_GRACE_S)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
        process.wait()


def supervise(
    commands: Sequence[tuple[str, list[str]]],
    env: Mapping[str, str],
    url: str,
    ready: Callable[[], bool] | None = None,
) -> int:
    """Start each ``(name, argv)`` in its own process group; once ``ready()`` print ``url``; wait for Ctrl-C.

    If a child exits by itself the others are stopped too and its exit code returned (before the
    URL is printed: nothing is printed that does not answer); Ctrl-C (or SIGTERM) stops them all,
    the last started first, and returns 0.
    """
    processes: list[tuple[str, subprocess.Popen[bytes]]] = []
    names = " and ".join(n for n, _ in commands)
    with _interruptible():
        try:
            for name, argv in commands:
                try:
                    processes.append(
                        (
                            name,
                            subprocess.Popen(
                                argv, env=dict(env), stdin=subprocess.DEVNULL, start_new_session=True
                            ),
                        )
                    )
                except OSError as exc:
                    raise DashboardError(f"cannot start the {name}: {exc}") from exc
            print(f"birs: starting the {names}...", file=sys.stderr, flush=True)
            announced = False
            while True:
                for name, process in processes:
                    code = process.poll()
                    if code is not None:
                        print(f"birs: the {name} exited with code {code}", file=sys.stderr, flush=True)
                        return code or 1
                if not announced and (ready is None or ready()):
                    print(f"BIRS dashboard: {url}  (Ctrl-C stops the {names})", flush=True)
                    announced = True
                time.sleep(0.2)
        except KeyboardInterrupt:
            print("birs: stopping", file=sys.stderr, flush=True)
            return 0
        finally:
            for _, process in reversed(processes):
                _stop(process)


def add_port_argument(parser: argparse.ArgumentParser) -> None:
    """``--port N`` and ``--ip ADDRESS``: where the dashboard's HTTP server listens."""
    parser.add_argument(
        "--port",
        type=port_number,
        metavar="N",
        help=f"HTTP port of the dashboard; taken, it is an error (default: {DEFAULT_PORT}, or a free port when taken)",
    )
    parser.add_argument(
        "--ip",
        default="127.0.0.1",
        metavar="ADDRESS",
        help="address the dashboard listens on (default: %(default)s); beyond loopback it requires "
        "the token the printed URL carries",
    )


def dashboard_server(
    args: argparse.Namespace, env: Mapping[str, str]
) -> tuple[Served, list[str], dict[str, str]]:
    """Where the dashboard answers, its Voila command and environment, from ``--port``/``--ip``."""
    port, note = choose_port(args.port, args.ip, DEFAULT_PORT, "dashboard", "--port", reuse_address=True)
    if note:
        print(note, file=sys.stderr, flush=True)
    served = serve_at(args.ip, port)
    notebook = dashboard_notebook()
    command = voila_command(notebook, port, ip=args.ip, token=served.token) + trust_notebook(notebook)
    return served, command, voila_environment(env)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``birs dashboard``."""
    parser = subparsers.add_parser(
        "dashboard",
        help="serve the supervisor dashboard (Voila) for robots that run elsewhere",
        description=(
            "Serve the Voila supervisor dashboard on http://127.0.0.1:PORT/ (beyond loopback with --ip, "
            "then guarded by a token the printed URL carries). It joins the robots "
            f"reachable at --connect (default {DEFAULT_CONNECT}) or through a Zenoh configuration "
            "file, and follows them as they come and go. Ctrl-C stops it."
        ),
    )
    add_port_argument(parser)
    parser.add_argument(
        "--zenoh-config",
        type=Path,
        metavar="FILE",
        help="Zenoh JSON5 configuration file (a router, TLS: e.g. DIR/supervisor.json5 of birs secure "
        "init); its endpoints replace --connect, BIRS's safe defaults hold for what it does not set",
    )
    parser.add_argument(
        "--connect",
        default=DEFAULT_CONNECT,
        metavar="ENDPOINT",
        help="Zenoh endpoint of the robot (default: %(default)s)",
    )
    parser.add_argument("--robot-id", metavar="ID", help="the robot to follow when several are up")
    parser.set_defaults(func=run)


def check_zenoh_config(path: Path | None, connect: str) -> None:
    """Refuse a missing, broken or unsafe Zenoh configuration in one line, before Voila starts."""
    if path is not None:
        session_config(path, default_connect=(connect,), insecure_flag=None)


def run(args: argparse.Namespace) -> int:
    """Serve the dashboard until Ctrl-C."""
    check_zenoh_config(args.zenoh_config, args.connect)
    env = dashboard_environment(
        os.environ, connect=args.connect, zenoh_config=args.zenoh_config, robot_id=args.robot_id
    )
    served, command, env = dashboard_server(args, env)
    return supervise([("dashboard", command)], env, served.url, lambda: http_answers(served.probe))
