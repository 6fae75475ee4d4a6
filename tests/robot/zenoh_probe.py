"""What one Zenoh client can do with a robot: run inside a test's network namespace, prints JSON.

    python zenoh_probe.py CONFIG ROBOT_ID WAIT_S [COMMAND JSON]...

opens a session with the Zenoh JSON5 file CONFIG as BIRS opens one (``session_config``), waits
up to WAIT_S for the robot's liveliness token, queries its building, then sends each command
(``site`` and its payload, ...) and waits up to WAIT_S for the robot's event answering it (by
the command's ``id``). It prints ``{"alive", "peers", "building", "answers": {id: kind}}``.
"""

from __future__ import annotations

import json
import sys
import threading
from pathlib import Path
from typing import Any

import zenoh

from birs_core.protocol import keys
from birs_core.protocol.session import session_config


def probe(
    config: Path, robot_id: str, wait_s: float, commands: list[tuple[str, dict[str, Any]]]
) -> dict[str, Any]:
    """Everything the session could do, as plain data."""
    alive = threading.Event()
    answers: dict[str, str] = {}
    answered = threading.Condition()

    def on_event(sample: zenoh.Sample) -> None:
        event = json.loads(sample.payload.to_bytes())
        with answered:
            if event.get("id") is not None:
                answers[str(event["id"])] = str(event["kind"])
                answered.notify_all()

    with zenoh.open(session_config(config, insecure=True)) as session:
        token = session.liveliness().declare_subscriber(
            keys.alive(robot_id), lambda s: alive.set(), history=True
        )
        events = session.declare_subscriber(keys.events(robot_id), on_event)
        result: dict[str, Any] = {"alive": alive.wait(wait_s)}
        result["peers"] = len(list(session.info.peers_zid()))
        replies = list(session.get(keys.building(robot_id), timeout=wait_s))
        result["building"] = any(r.ok is not None for r in replies)
        for name, payload in commands:
            session.put(keys.cmd(robot_id, name), json.dumps(payload))
            with answered:
                answered.wait_for(lambda p=payload: str(p["id"]) in answers, wait_s)  # type: ignore[misc]
        result["answers"] = dict(answers)
        events.undeclare()
        token.undeclare()
    return result


def main(argv: list[str]) -> int:
    config, robot_id, wait_s, *rest = argv
    commands = [(rest[i], json.loads(rest[i + 1])) for i in range(0, len(rest), 2)]
    print(json.dumps(probe(Path(config), robot_id, float(wait_s), commands)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
