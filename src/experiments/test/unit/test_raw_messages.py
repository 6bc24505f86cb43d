"""raw_messages reads what rospy's own serialiser wrote."""

from io import BytesIO

import pytest
import rospy
from sensor_msgs.msg import JointState

from experiments.raw_messages import RawMessageError, joint_state, status
from teleop_msgs.msg import WorkspaceStatus


def serialised(msg):
    buff = BytesIO()
    msg.serialize(buff)
    return buff.getvalue()


def test_joint_state_stamp_and_positions():
    msg = JointState(
        name=[f"iiwa_joint_{i}" for i in range(1, 8)], position=[0.1 * i for i in range(7)]
    )
    msg.header.stamp = rospy.Time(1765852800, 123456789)
    msg.header.frame_id = "iiwa_link_0"
    msg.velocity = [9.0] * 7
    stamp, position = joint_state(serialised(msg))
    assert stamp == pytest.approx(1765852800.123456789, abs=1e-6)
    assert position == tuple(0.1 * i for i in range(7))


def test_joint_state_without_names():
    msg = JointState(position=[1.5, -2.0])
    assert joint_state(serialised(msg))[1] == (1.5, -2.0)


@pytest.mark.parametrize(
    ("rules", "error"), [(0, ""), (WorkspaceStatus.RULE_SPHERE | 1, ""), (8, "behind the base")]
)
def test_workspace_status_rules_and_error(rules, error):
    msg = WorkspaceStatus(rules_applied=rules, error=error, inside=not rules, samples=70001)
    msg.header.frame_id = "iiwa_link_0"
    msg.raw.x, msg.constrained.z = 0.5, 0.1
    assert status(serialised(msg)) == (rules, bool(error), 70001)


def test_truncated_bytes_raise():
    data = serialised(JointState(name=["a"], position=[1.0]))
    with pytest.raises(RawMessageError):
        joint_state(data[:-12])  # velocity and effort lengths, half of the position
    with pytest.raises(RawMessageError):
        status(b"\0" * 10)
