"""The ROS engine notices a system that stopped: roslaunch exits 0 when a required node dies,
so the engine reads its log and its exit, and fails the trial naming the node."""

import subprocess
import sys

import pytest

from experiments.lockstep import TrialStoppedError
from experiments.ros_engine import RosEngine


def test_a_died_required_node_stops_the_trial(tmp_path):
    log = tmp_path / "roslaunch.log"
    log.write_text(
        "...\n[kuka_test-4] process has died\nREQUIRED process [kuka_test-4] has died!\n"
    )
    alive = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        with pytest.raises(TrialStoppedError, match=r"required node kuka_test-4 died"):
            RosEngine._wait(RosEngine.__new__(RosEngine), alive, tmp_path, log, None)
    finally:
        alive.kill()


def test_a_launch_that_ends_before_the_result_stops_the_trial(tmp_path):
    log = tmp_path / "roslaunch.log"
    log.write_text("shutting down processing monitor...\n")
    ended = subprocess.Popen([sys.executable, "-c", "pass"])
    ended.wait()
    engine = RosEngine.__new__(RosEngine)
    engine.timeout = 60.0
    with pytest.raises(TrialStoppedError, match="roslaunch ended before the trial finished"):
        engine._wait(ended, tmp_path, log, None)


def test_a_written_result_ends_the_wait(tmp_path):
    (tmp_path / "result.yaml").write_text("duration_s: 1.0\n")
    log = tmp_path / "roslaunch.log"
    log.write_text("")
    RosEngine._wait(RosEngine.__new__(RosEngine), None, tmp_path, log, None)
