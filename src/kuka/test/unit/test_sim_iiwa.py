"""SimIiwaServer at the socket level: the exact replies of the KST protocol, modes, faults."""

import socket

import numpy as np
import pytest

from kuka.robot_model import load_robot_model
from kuka.sim_iiwa import DEFAULT_INITIAL_JOINTS_DEG, SimIiwaError, SimIiwaServer
from kuka.sim_kst_session import parse_numbers, split_command

MODEL = load_robot_model("LBR7R800", "media_flange")
ZERO_JP = "jp_0_0_0_0_0_0_0_"


class Raw:
    """A bare line-oriented connection: send one command, read one reply line."""

    def __init__(self, port):
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=5.0)
        self.file = self.sock.makefile("rb")

    def ask(self, line, replies=1):
        self.sock.sendall(line.encode("ascii") + b"\n")
        got = [self.file.readline().decode("ascii").rstrip("\n") for _ in range(replies)]
        return got[0] if replies == 1 else got

    def close(self):
        self.file.close()
        self.sock.close()


@pytest.fixture
def server():
    with SimIiwaServer(MODEL, port=0) as s:
        yield s


@pytest.fixture
def raw(server):
    r = Raw(server.port)
    yield r
    r.close()


def test_defaults_bind_loopback_in_idle_at_the_bent_pose(server):
    assert server.host == "127.0.0.1" and server.port > 0
    assert server.mode == "idle"
    np.testing.assert_allclose(server.joints, np.radians(DEFAULT_INITIAL_JOINTS_DEG))


def test_values_replies_have_the_kst_format(raw):
    reply = raw.ask("getJointsPositions")
    assert reply.endswith("_") and reply.count("_") == 7
    assert all(len(f.split(".")[1]) == 4 for f in reply[:-1].split("_"))  # 1e-4
    assert raw.ask("Eef_pos").count("_") == 6


def test_ptp_sequence_answers_done_then_done_at_the_end(raw, server):
    assert raw.ask("jRelVel_1.0_") == "done"
    target = "jp_0.01_0.5236_0_-1.0472_0_1.0472_0_"
    assert raw.ask(target) == "done"
    assert server.mode == "idle"  # a jp while idle only sets the PTP target
    assert raw.ask("doPTPinJS", replies=2) == ["done", "done"]
    assert server.mode == "idle"
    np.testing.assert_allclose(server.joints[0], 0.01, atol=1e-12)


@pytest.mark.parametrize(
    "line",
    [
        "hello",
        "",
        "jp_0_0_0_0_0_0_",  # 6 values
        "jp_0_0_0_0_0_0_0_0_",  # 8 values
        "jp_0_0_0_nan_0_0_0_",
        "jp_0_0_0_inf_0_0_0_",
        "jp_0_0_0_x_0_0_0_",
        "jp_3.0_0_0_0_0_0_0_",  # beyond +-170 deg
        "jp_0_0_0_0_0_0_3.1_",  # beyond +-175 deg
        "jRelVel_0_",
        "jRelVel_1.5_",
        "jRelVel_nan_",
        "jRelVel_",
        "doPTPinJS",  # no target and no velocity yet
        "stopDirectServoJoints",  # not in servo
        "getJointsPositions_1_",
    ],
)
def test_nak_for_malformed_beyond_limits_or_wrong_mode(raw, server, line):
    before = server.joints
    assert raw.ask(line) == "nak"
    np.testing.assert_array_equal(server.joints, before)
    assert raw.ask("getJointsPositions").count("_") == 7  # still serving


def test_ptp_needs_a_target_and_a_velocity(raw):
    assert raw.ask(ZERO_JP) == "done"
    assert raw.ask("doPTPinJS") == "nak"  # no jRelVel yet
    assert raw.ask("jRelVel_1_") == "done"
    assert raw.ask("doPTPinJS", replies=2) == ["done", "done"]  # the target was kept
    assert raw.ask("doPTPinJS") == "nak"  # and consumed by the motion


def test_servo_mode_refuses_ptp_and_a_second_start(raw, server):
    assert raw.ask("startDirectServoJoints") == "done"
    assert server.mode == "servo"
    assert raw.ask("startDirectServoJoints") == "nak"
    assert raw.ask("jRelVel_1_") == "done"
    assert raw.ask("doPTPinJS") == "nak"
    assert raw.ask("jp_0_0_0_0_0_0_3.1_") == "nak"  # beyond the limits in servo too
    assert raw.ask("stopDirectServoJoints") == "done"
    assert server.mode == "idle"


def test_survives_a_client_disconnect_and_serves_the_next(server):
    first = Raw(server.port)
    assert first.ask("startDirectServoJoints") == "done"
    first.close()  # gone without `stopDirectServoJoints` or `end`
    second = Raw(server.port)
    assert second.ask("getJointsPositions").count("_") == 7
    assert server.mode == "idle"
    assert second.ask("startDirectServoJoints") == "done"
    second.sock.sendall(b"end\n")
    assert second.file.readline() == b""  # `end` closes without a reply
    second.close()
    third = Raw(server.port)
    assert third.ask("getJointsPositions").count("_") == 7
    third.close()
    assert server.clients_served == 3


def test_fault_nak_after(server):
    server.fault = {"nak_after": 3}
    r = Raw(server.port)
    assert r.ask("getJointsPositions") != "nak"
    assert r.ask("getJointsPositions") != "nak"
    assert r.ask("getJointsPositions") == "nak"
    assert r.ask("startDirectServoJoints") == "nak"
    r.close()


def test_fault_drop_after(server):
    server.fault = {"drop_after": 2}
    r = Raw(server.port)
    assert r.ask("getJointsPositions") != ""
    assert r.ask("getJointsPositions") == ""  # closed: readline returns b""
    r.close()
    assert server.commands_received == 2


def test_commands_are_counted(raw, server):
    for _ in range(3):
        raw.ask("getJointsPositions")
    assert server.commands_received == 3


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"initial_joints": [0.0] * 6}, "initial_joints"),
        ({"initial_joints": [0, 0, 0, 0, 0, 0, 3.1]}, "initial_joints"),
        ({"initial_joints": [0, 0, 0, np.nan, 0, 0, 0]}, "initial_joints"),
        ({"rate": 0.0}, "rate"),
        ({"servo_step_limit": -0.1}, "servo_step_limit"),
        ({"port": -1}, "port"),
        ({"fault": {"explode_after": 1}}, "fault"),
        ({"fault": {"nak_after": 0}}, "fault"),
    ],
)
def test_bad_parameters_are_refused(kwargs, match):
    with pytest.raises(SimIiwaError, match=match):
        SimIiwaServer(MODEL, **{"port": 0, **kwargs})


def test_port_in_use_is_a_clear_error(server):
    other = SimIiwaServer(MODEL, port=server.port)
    with pytest.raises(SimIiwaError, match=f"{server.port}.*in use"):
        other.start()
    other.stop()


def test_stop_is_idempotent():
    s = SimIiwaServer(MODEL, port=0)
    s.start()
    s.stop()
    s.stop()


def test_command_parsing_helpers():
    assert split_command("jp_1_2_") == ("jp", ["1", "2"])
    assert split_command("jRelVel_0.5") == ("jRelVel", ["0.5"])
    assert split_command("doPTPinJS") == ("doPTPinJS", [])
    assert parse_numbers(["1", "2"], 2).tolist() == [1.0, 2.0]
    assert parse_numbers(["1", "nan"], 2) is None
    assert parse_numbers(["1"], 2) is None
