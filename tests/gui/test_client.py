"""The Zenoh client against a real robot node served in this process, without a browser."""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
import zenoh

from birs_core.protocol import keys
from birs_core.protocol.weights import WeightsConfig
from birs_core.robot.config import RobotConfig
from birs_core.robot.node import RobotNode
from birs_core.robot.node import zenoh_config as robot_zenoh_config
from birs_gui.client import RobotClient, zenoh_config
from birs_gui.config import DashboardConfig
from birs_gui.state import DashboardState
from tests.gui.processes import free_port

pytestmark = pytest.mark.timeout(120)


def until(condition: Callable[[], object], timeout: float = 20.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            pytest.fail("timed out")
        time.sleep(0.05)


@pytest.fixture(scope="module")
def node(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[RobotNode, str]]:
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    config = RobotConfig(listen=(endpoint,), site=tmp_path_factory.mktemp("site") / "site.json")
    robot = RobotNode(config)
    with zenoh.open(robot_zenoh_config(config)) as session:
        robot.serve(session)
        yield robot, endpoint
        robot.close()


def test_the_default_session_is_a_peer_joining_the_robot_without_scouting() -> None:
    conf = zenoh_config(DashboardConfig(connect="tcp/127.0.0.1:7999"))
    assert json.loads(conf.get_json("mode")) == "peer"
    assert json.loads(conf.get_json("connect/endpoints")) == ["tcp/127.0.0.1:7999"]
    assert json.loads(conf.get_json("scouting/multicast/enabled")) is False


def test_a_zenoh_config_file_decides_everything(tmp_path: Path) -> None:
    path = tmp_path / "z.json5"
    path.write_text('{ mode: "client", connect: { endpoints: ["tcp/127.0.0.1:7998"] } }')
    conf = zenoh_config(DashboardConfig(zenoh_config=path))
    assert json.loads(conf.get_json("mode")) == "client"


def test_the_client_follows_the_robot_and_its_saves_are_acknowledged(node: tuple[RobotNode, str]) -> None:
    _, endpoint = node
    state = DashboardState()
    with RobotClient.open(state, DashboardConfig(connect=endpoint)) as client:
        until(lambda: state.online and state.building and state.maps and state.weights and state.pose)
        assert state.robot_id == "jackal"
        assert len(state.rooms()) == 13  # both storeys
        assert state.current_room() == "CORRIDOR OUEST"
        goal = next(r["global_id"] for r in state.rooms() if r["display_name"] == "CORRIDOR EST")
        client.request_plan(goal)
        until(lambda: state.plan is not None)
        assert state.plan is not None
        assert state.plan["rooms"] == ["CORRIDOR OUEST", "CORRIDOR CENTRAL", "CORRIDOR EST"]

        client.save_site(
            "CORRIDOR CENTRAL", hazard=True, description="works", last_scan_date=None, set_scan=False
        )
        assert state.site_state == "saving…"
        until(lambda: state.site_state == "saved")
        until(lambda: next(r for r in state.rooms() if r["display_name"] == "CORRIDOR CENTRAL")["hazard"])
        client.save_site(
            "CORRIDOR CENTRAL", hazard=False, description="", last_scan_date=None, set_scan=False
        )
        until(lambda: state.site_state == "saved" and not state.site_pending)

        client.save_weights(WeightsConfig(hazard_active=900.0))
        until(lambda: state.weights_state == "saved")
        until(lambda: state.weights is not None and state.weights["hazard"]["active"] == 900.0)
        client.save_weights(WeightsConfig())
        until(lambda: state.weights_state == "saved")

        client.request_plan("NO SUCH ROOM")
        until(lambda: state.plan_error != "")
        assert "NO SUCH ROOM" in state.plan_error


def test_the_robot_refuses_a_weight_too_large_to_add_up_naming_the_field(node: tuple[RobotNode, str]) -> None:
    _, endpoint = node
    conf = zenoh_config(DashboardConfig(connect=endpoint))
    events: list[dict[str, object]] = []
    with zenoh.open(conf) as session:
        session.declare_subscriber(
            keys.events("jackal"), lambda s: events.append(json.loads(s.payload.to_bytes()))
        )
        time.sleep(0.5)  # the subscription reaches the robot
        payload = b'{"v": 1, "id": "huge", "weights": {"material": {"glass": 1e308}}}'
        deadline = time.monotonic() + 20
        while not any(e["id"] == "huge" for e in events) and time.monotonic() < deadline:
            session.put(keys.cmd("jackal", "weights"), payload)
            time.sleep(0.5)
        answer = next(e for e in events if e["id"] == "huge")
        assert answer["kind"] == "error" and answer["command"] == "weights"
        assert answer["field"] == "weights.material.glass"
        assert "overflow" in str(answer["message"])
        reply = next(iter(session.get(keys.weights("jackal"), timeout=10.0)))
        assert json.loads(reply.ok.payload.to_bytes())["weights"]["material"]["glass"] == 12.0  # unchanged


def test_the_client_sends_a_scan_round_and_lists_its_record_once_written(node: tuple[RobotNode, str]) -> None:
    _, endpoint = node
    state = DashboardState()
    with RobotClient.open(state, DashboardConfig(connect=endpoint)) as client:
        until(lambda: state.online and state.building and state.pose)
        rooms = [r["global_id"] for r in state.rooms() if r["display_name"] in ("CORRIDOR CENTRAL", "BUREAU 101")]
        command_id = client.send_tour(rooms=rooms)
        until(lambda: state.path is not None and state.path.get("tour_order"), 60.0)
        assert state.path is not None and sorted(state.path["tour_order"]) == ["BUREAU 101", "CORRIDOR CENTRAL"]
        client.stop()
        until(lambda: any(m["command_id"] == command_id for m in state.missions), 60.0)
        record = next(m for m in state.missions if m["command_id"] == command_id)
        assert (record["kind"], record["outcome"], record["requested_by"]) == ("tour", "stopped", "dashboard")


def test_the_client_asks_what_differs_once_the_robot_has_compared_a_mission(node: tuple[RobotNode, str]) -> None:
    _, endpoint = node
    state = DashboardState()
    with RobotClient.open(state, DashboardConfig(connect=endpoint)) as client:
        until(lambda: state.online and state.building and state.pose)
        central = next(r["global_id"] for r in state.rooms() if r["display_name"] == "CORRIDOR CENTRAL")
        command_id = client.send_goal(central)
        until(lambda: any(m["command_id"] == command_id for m in state.missions), 90.0)
        mission = next(m for m in state.missions if m["command_id"] == command_id)["mission_id"]
        until(lambda: state.deviations is not None and state.deviations["mission"] == mission, 60.0)
        assert state.deviations is not None and state.deviations["bcf"]
        assert any(line.startswith("Compared with the model") for line in state.messages), state.messages


def test_show_order_answers_beside_its_buttons_with_the_order_or_why_not(node: tuple[RobotNode, str]) -> None:
    _, endpoint = node
    state = DashboardState()
    with RobotClient.open(state, DashboardConfig(connect=endpoint)) as client:
        until(lambda: state.online and state.building and state.pose)
        client.request_tour(stale_days=0.0)  # every room of the storey
        until(lambda: state.tour_preview is not None)
        assert state.tour_preview is not None and len(state.tour_preview["order"]) >= 2
        assert state.tour_note == ""
        upstairs = next(r["global_id"] for r in state.rooms() if r["display_name"] == "COULOIR ETAGE")
        client.request_tour(rooms=[upstairs])
        until(lambda: state.tour_note.startswith("no order: "))
        assert "COULOIR ETAGE not on the robot's storey" in state.tour_note and state.tour_preview is None


def test_the_client_shows_offline_when_the_robot_undeclares_its_token(node: tuple[RobotNode, str]) -> None:
    robot, endpoint = node
    state = DashboardState()
    with RobotClient.open(state, DashboardConfig(connect=endpoint)):
        until(lambda: state.online)
        robot.close()
        until(lambda: not state.online)
        assert state.robots == []
        assert state.robot_id == "jackal"  # followed again when it comes back
        assert "robot jackal is offline" in state.messages

