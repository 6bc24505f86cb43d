"""Table 2's rotation conversions and the numpy DH forward kinematics."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from kuka.dh import dh_fkine
from kuka.robot_model import load_robot_model
from kuka.rotations import (
    QuaterniontoRotation,
    Rot2Quaternions,
    RotationError,
    RPY2Quaternions,
    abc_to_rotation,
    rotation_to_abc,
)

angle = st.floats(-np.pi, np.pi)


@given(angle, st.floats(-1.5, 1.5), angle)
def test_abc_round_trip(a, b, c):
    np.testing.assert_allclose(rotation_to_abc(abc_to_rotation([a, b, c])), [a, b, c], atol=1e-9)


@given(st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(lambda v: np.linalg.norm(v) > 0.1))
def test_quaternion_round_trip(v):
    q = np.array(v) / np.linalg.norm(v)
    q = q if q[0] >= 0 else -q
    R = QuaterniontoRotation(q)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    back = Rot2Quaternions(R)
    # q and -q are the same rotation; at qw == 0 either sign may come back
    assert min(np.linalg.norm(back - q), np.linalg.norm(back + q)) < 1e-9


def test_known_rotations():
    # KUKA ABC (pi/2, 0, 0) is a quarter turn about z: qw = qz = sqrt(1/2)
    np.testing.assert_allclose(RPY2Quaternions([np.pi / 2, 0, 0]), [0.5**0.5, 0, 0, 0.5**0.5])
    # tool facing down (flange z along -z): half turn about x
    np.testing.assert_allclose(
        abc_to_rotation([0, 0, np.pi]), np.diag([1.0, -1.0, -1.0]), atol=1e-12
    )
    with pytest.raises(RotationError, match="quaternion"):
        QuaterniontoRotation([0, 0, 0, 0])


@pytest.mark.parametrize("robot", ["LBR7R800", "LBR14R820"])
def test_dh_zero_pose_is_the_stretched_arm(robot):
    m = load_robot_model(robot, "media_flange")
    T = dh_fkine(m, np.zeros(7))
    np.testing.assert_allclose(T[:3, 3], [0, 0, m.dh_d.sum()], atol=1e-12)
    np.testing.assert_allclose(T[:3, :3], np.eye(3), atol=1e-12)


def test_dh_joint_2_swings_the_arm_towards_plus_x():
    """KUKA's joint convention (thesis Figure 6.2): positive A2 tilts the arm towards +x."""
    m = load_robot_model("LBR7R800", "none")
    T = dh_fkine(m, [0, np.pi / 2, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(T[:3, 3], [m.dh_d[2:].sum(), 0, m.dh_d[0]], atol=1e-12)
