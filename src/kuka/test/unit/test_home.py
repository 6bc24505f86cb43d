"""Home pose of Appendix B: q3 = q5 = q7 = 0, tool down, both cases of Figure B.2."""

import math

import numpy as np
import pytest

from kuka.dh import dh_fkine
from kuka.home import HOME_OFFSET_Z, HomeError, home_from_joints, home_joints
from kuka.kinematics import tool_in_flange
from kuka.mapping import tool_axes
from kuka.robot_model import load_robot_model

TOOL = tool_in_flange(0.2497)


@pytest.mark.parametrize("robot", ["LBR7R800", "LBR14R820"])
@pytest.mark.parametrize(
    ("center_line", "distance"),
    [([3, -1, 0], 0.69), ([1, 0, 0], 0.6), ([0, 1, 0], 0.6), ([0, -1, 0], 0.55), ([2, 1, 0], 0.7)],
)
def test_forward_case_reaches_the_target_tool_down_x_along_the_centre_line(
    robot, center_line, distance
):
    model = load_robot_model(robot)
    u = np.array(center_line, dtype=float) / np.linalg.norm(center_line)
    target = distance * u + [0, 0, 0.09 + HOME_OFFSET_Z]
    home = home_joints(model, target, center_line, TOOL)
    assert home.forward
    q = home.joints
    assert q[2] == q[4] == 0.0
    assert q[6] == pytest.approx(0.0, abs=1e-12)
    T = dh_fkine(model, q, TOOL)  # independent of the KDL chain
    np.testing.assert_allclose(T[:3, 3], target, atol=1e-9)
    np.testing.assert_allclose(T[:3, :3], tool_axes(center_line).T, atol=1e-9)
    np.testing.assert_allclose(home.tool_pose, T)


@pytest.mark.parametrize("robot", ["LBR7R800", "LBR14R820"])
def test_backward_case_of_figure_b2(robot):
    model = load_robot_model(robot)
    center_line = [-1.0, 0.5, 0.0]
    u = np.array(center_line) / np.linalg.norm(center_line)
    target = 0.65 * u + [0, 0, 0.1]
    home = home_joints(model, target, center_line, TOOL)
    assert not home.forward
    assert abs(home.joints[0]) < math.pi / 2  # joint 1 stays in its range
    assert home.joints[1] < 0  # leaning backwards
    T = dh_fkine(model, home.joints, TOOL)
    np.testing.assert_allclose(T[:3, 3], target, atol=1e-9)
    np.testing.assert_allclose(T[:3, 2], [0, 0, -1], atol=1e-9)
    np.testing.assert_allclose(T[:3, 0], -u, atol=1e-9)  # the other tool frame, documented


def test_target_slightly_off_the_centre_line_turns_q7_to_keep_tool_x_on_it():
    model = load_robot_model("LBR7R800")
    home = home_joints(model, [0.6588, -0.22, 0.104], [3, -1, 0], TOOL)
    assert home.joints[6] != 0.0 and abs(home.joints[6]) < math.radians(1)
    np.testing.assert_allclose(home.tool_position, [0.6588, -0.22, 0.104], atol=1e-9)
    np.testing.assert_allclose(home.tool_rotation, tool_axes([3, -1, 0]).T, atol=1e-9)


@pytest.mark.parametrize(
    ("target", "message"),
    [
        ([1.2, 0.0, 0.1], "out of reach"),
        ([-0.6, 0.0, 0.1], "ahead of the base"),
        ([0.05, 0.0, 0.3], "out of reach|limits"),
    ],
)
def test_unreachable_home_is_a_clear_error(target, message):
    with pytest.raises(HomeError, match=message):
        home_joints(load_robot_model("LBR7R800"), target, [1, 0, 0], TOOL)


def test_tool_too_long_is_reported():
    with pytest.raises(HomeError, match="tool_length too big"):
        home_joints(load_robot_model("LBR7R800"), [0.75, 0, 0.0], [1, 0, 0], tool_in_flange(0.5))


def test_given_home_pos_is_checked_with_clearance():
    model = load_robot_model("LBR7R800")
    q = np.radians([-18, 60, 0, -60, 0, 60, 0])
    home = home_from_joints(model, q, TOOL)
    np.testing.assert_allclose(home.tool_pose, dh_fkine(model, q, TOOL))
    with pytest.raises(HomeError, match="clearance"):
        home_from_joints(model, np.radians([0, 118, 0, 0, 0, 0, 0]), TOOL)
