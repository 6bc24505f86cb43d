#!/usr/bin/env python3
"""rostest: stopping omni_node stops the robot and brings it home after time_out.

The haptic stream ends, listener.py stops sending /Pose4kuka, and kuka_test.py stops the
servo and moves home (a guarded joint trajectory) once no target has arrived for time_out
(thesis 6.1, Appendix C).
"""

import unittest

import numpy as np
import rosnode
import rospy
import rostest
from system_helpers import Latest, SimHand, point, settle, tool_tip, wait_for

from kuka.config import CONFIG_FILE, load_config
from teleop_msgs.msg import HapticState, KukaState


class WatchdogTest(unittest.TestCase):
    def test_robot_goes_home_when_the_haptic_node_stops(self):
        rospy.init_node("test_watchdog")
        time_out = load_config(rospy.get_param("~kuka_config", str(CONFIG_FILE))).time_out
        kuka = Latest("/kuka/state", KukaState, keep=True)
        haptic = Latest("/HapticDev/state", HapticState)
        hand = SimHand()
        hand.start_main_loop(haptic)
        home = point(kuka.msg.tool_pose.position)
        hand.hold([0.0, 0.02, 0.0])  # 16 mm sideways at the tool

        def tool():
            return tool_tip(kuka)

        moved = settle(tool, 60.0, 5e-5, what="the tool following the handle")
        self.assertGreater(np.linalg.norm(moved - home), 0.01)
        self.assertEqual(kuka.msg.mode, KukaState.REAL_TIME)

        rosnode.kill_nodes(["/omni_node"])
        killed = rospy.Time.now()
        wait_for(lambda: kuka.msg.mode == KukaState.HOMING, 30.0, "HOMING after the stream ended")
        waited = (rospy.Time.now() - killed).to_sec()
        self.assertGreater(waited, 0.5 * time_out, "went home before time_out")
        wait_for(lambda: kuka.msg.mode == KukaState.AT_HOME, 120.0, "AT_HOME again")
        np.testing.assert_allclose(tool(), home, atol=1e-3)
        modes = [m.mode for m in kuka.messages()]
        self.assertNotIn(KukaState.STOPPED, modes)
        self.assertNotIn(KukaState.EMERGENCY, modes)


if __name__ == "__main__":
    rostest.rosrun("teleop_tests", "watchdog", WatchdogTest)
