"""Local by default: after a plain `source devel/setup.bash` (no ROS_IP / ROS_HOSTNAME) the
master and the nodes listen on loopback only; ROS_IP turns that off (two machines)."""

import os
import signal
import socket
import subprocess
import time
import xmlrpc.client
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SETUP = ROOT / "devel" / "setup.bash"


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def listening(port):
    """Local addresses (hex ip) listening on TCP `port` (from /proc/net/tcp)."""
    found = []
    for line in Path("/proc/net/tcp").read_text().splitlines()[1:]:
        local, state = line.split()[1], line.split()[3]
        ip, p = local.split(":")
        if state == "0A" and int(p, 16) == port:
            found.append(ip)
    return found


def shell_env(extra):
    env = {k: v for k, v in os.environ.items() if k not in ("ROS_IP", "ROS_HOSTNAME")}
    env.update(extra)
    return env


def test_setup_bash_sets_loopback_only_when_no_address_is_given():
    def hostname(extra):
        out = subprocess.run(
            ["bash", "-c", f'source {SETUP}; echo "${{ROS_HOSTNAME:-}}"'],
            env=shell_env(extra),
            capture_output=True,
            text=True,
            check=True,
        )
        return out.stdout.strip()

    assert hostname({"ROS_MASTER_URI": "http://localhost:11311"}) == "localhost"
    assert hostname({"ROS_MASTER_URI": "http://127.0.0.1:11311"}) == "localhost"
    assert hostname({"ROS_MASTER_URI": "http://127.0.0.1:11311", "ROS_IP": "10.0.0.5"}) == ""
    assert hostname({"ROS_MASTER_URI": "http://robot-pc:11311"}) == ""  # two machines


@pytest.mark.skipif(not SETUP.is_file(), reason="not built")
def test_master_and_a_node_bind_to_loopback_after_plain_setup_bash(tmp_path):
    port = free_port()
    uri = f"http://localhost:{port}"
    env = shell_env({"ROS_MASTER_URI": uri, "ROS_HOME": str(tmp_path)})
    script = f"source {SETUP}; exec rosmaster --core -p {port}"
    master = subprocess.Popen(
        ["bash", "-c", script], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    node = None
    try:
        deadline = time.monotonic() + 60
        while not listening(port) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert listening(port) == ["0100007F"], "the master must listen on 127.0.0.1 only"
        node = subprocess.Popen(
            ["bash", "-c", f"source {SETUP}; exec rosrun kuka sim_iiwa.py _port:=0"],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        api = xmlrpc.client.ServerProxy(uri)
        node_uri = None
        while time.monotonic() < deadline:
            code, _, value = api.lookupNode("/test", "/sim_iiwa")
            if code == 1:
                node_uri = value
                break
            time.sleep(0.2)
        assert node_uri is not None and node_uri.startswith("http://localhost:")
        node_port = int(node_uri.rstrip("/").rsplit(":", 1)[1])
        assert listening(node_port) == ["0100007F"], "the node must listen on 127.0.0.1 only"
    finally:
        for p in (node, master):
            if p is not None:
                p.send_signal(signal.SIGINT)
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
