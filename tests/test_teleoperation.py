#!/usr/bin/env python3
"""rostest: a handle motion moves the tool by the scaling factor along Appendix C's axes.

The test is the operator: it presses button 1 once the robot is home, then holds the
simulated handle (through the hand impedance) at displacements along each haptic axis, with
haptic feedback off so only the mapping acts (viscosity slows the handle, it does not bias it).
"""

import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from system_helpers import Latest, SimHand, point, settle, tool_tip

from kuka.config import CONFIG_FILE, load_config
from kuka.setup_ros import setupROS
from teleop_msgs.msg import HapticState, KukaState

STEP = 0.01  # m of handle displacement


class TeleoperationTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_teleoperation")
        cls.kuka = Latest("/kuka/state", KukaState)
        cls.haptic = Latest("/HapticDev/state", HapticState)
        cls.hand = SimHand()
        centre = rospy.wait_for_message("/kuka/ws_center", PoseStamped, timeout=120.0)
        config = load_config(rospy.get_param("~kuka_config", str(CONFIG_FILE)))
        cls.mapping = setupROS(config, point(centre.pose.position)).mapping
        cls.hand.start_main_loop(cls.haptic, kuka=cls.kuka)

    def tool(self):
        return tool_tip(self.kuka)

    def test_each_haptic_axis_moves_the_tool_along_its_mapped_axis(self):
        self.hand.hold([0.0, 0.0, 0.0])
        home = settle(self.tool, 60.0, 2e-5, what="the tool at the handle origin")
        np.testing.assert_allclose(home, self.mapping.anchor, atol=1e-3)
        for axis in range(3):
            d = np.zeros(3)
            d[axis] = STEP
            self.hand.hold(d)
            moved = settle(self.tool, 60.0, 2e-5, what=f"the tool after a handle step {d}")
            expected = self.mapping.scaling_factor * self.mapping.vector_haptic_to_robot(d)
            np.testing.assert_allclose(moved - home, expected, atol=1e-3, err_msg=f"step {d}")
            self.assertEqual(self.kuka.msg.mode, KukaState.REAL_TIME)


if __name__ == "__main__":
    rostest.rosrun("teleop_tests", "teleoperation", TeleoperationTest)
