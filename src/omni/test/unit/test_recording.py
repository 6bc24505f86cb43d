"""Session recording: the bag's topics, its name by date and configuration, the commands."""

from datetime import datetime

import pytest

from omni.recording import (
    CAMERA_THROTTLED,
    SESSION_TOPICS,
    RecordingError,
    bag_path,
    configuration_name,
    record_command,
    throttle_command,
)


def test_configuration_names_are_the_thesis_four():
    assert configuration_name(camera_calibration=False, haptic_feedback=False) == "NCNH"
    assert configuration_name(camera_calibration=True, haptic_feedback=False) == "SCNH"
    assert configuration_name(camera_calibration=False, haptic_feedback=True) == "SHNC"
    assert configuration_name(camera_calibration=True, haptic_feedback=True) == "SHSC"
    assert configuration_name(camera_calibration="markerless", haptic_feedback=True) == "SHML"
    assert configuration_name(camera_calibration="markerless", haptic_feedback=False) == "MLNH"


def test_bag_is_named_by_date_configuration_and_robot(tmp_path):
    path = bag_path(tmp_path, "SHSC", "LBR7R800", now=datetime(2026, 12, 16, 3, 4, 5))
    assert path == tmp_path / "2026-12-16_03-04-05_SHSC_LBR7R800.bag"


def test_bad_output_dir_or_names_are_named(tmp_path):
    with pytest.raises(RecordingError, match="output_dir.*not an existing directory"):
        bag_path(tmp_path / "missing", "SHSC", "LBR7R800")
    with pytest.raises(RecordingError, match="robot"):
        bag_path(tmp_path, "SHSC", "../x")
    with pytest.raises(RecordingError, match="camera_rate"):
        throttle_command(0.0)


def test_the_bag_holds_what_replay_and_analysis_need():
    needed = {
        "/HapticDev/pose",
        "/HapticDev/force",
        "/HapticDev/state",
        "/Pose4kuka",
        "/kuka/workspace_status",
        "/joint_states",
        "/kuka/state",
        "/tf",
        "/tf_static",
        "/omni/markers",
        "/omni/scene_markers",
        "/kuka/ws_center",
        CAMERA_THROTTLED,
    }
    assert needed <= set(SESSION_TOPICS)
    assert "/camera/rgb/image_raw" not in SESSION_TOPICS  # only its throttled copy
    cmd = record_command("/tmp/x.bag")
    assert cmd[:2] == ["rosbag", "record"] and cmd[cmd.index("-O") + 1] == "/tmp/x.bag"
    assert cmd[-len(SESSION_TOPICS) :] == list(SESSION_TOPICS)
    assert throttle_command(0.5)[2:5] == ["/camera/rgb/image_raw", "0.5", CAMERA_THROTTLED]
    with pytest.raises(RecordingError, match="topic-tools"):
        throttle_command(1.0, program="/nonexistent/throttle")
