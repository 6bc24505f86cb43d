"""config/iiwa_models.yaml loads into consistent SI models."""

import numpy as np
import pytest

from kuka.robot_model import RobotModelError, load_robot_model


@pytest.mark.parametrize("robot", ["LBR7R800", "LBR14R820"])
def test_urdf_origins_and_dh_agree_on_the_stretched_height(robot):
    m = load_robot_model(robot, "media_flange")
    urdf_height = m.urdf_joint_origins[:, 2].sum() + m.flange_offset_a7 + m.flange_length
    assert urdf_height == pytest.approx(m.dh_d.sum())


def test_limits_are_converted_to_radians():
    m = load_robot_model("LBR14R820", "none")
    assert m.position_limits[0] == pytest.approx(np.radians(170))
    assert m.velocity_limits[3] == pytest.approx(np.radians(75))
    assert m.within_limits(np.zeros(7))
    assert not m.within_limits([0, 0, 0, np.radians(121), 0, 0, 0])
    assert not m.within_limits([np.nan, 0, 0, 0, 0, 0, 0])


@pytest.mark.parametrize(
    ("robot", "flange", "key"), [("LBR9", "none", "robot"), ("LBR7R800", "suction", "flange")]
)
def test_unknown_names_are_refused_by_name(robot, flange, key):
    with pytest.raises(RobotModelError, match=key):
        load_robot_model(robot, flange)
