#!/usr/bin/env python3
"""rostest: stopping omni_node stops the robot and brings it home after time_out.

The haptic stream ends, listener.py stops sending /Pose4kuka, and kuka_test.py stops the
servo and moves PTP home once no target has arrived for time_out (thesis 6.1, Appendix C).
"""

import unittest

import numpy as np
import rosnode
import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from std_msgs.msg import Int32
from system_helpers import Latest, point, settle, wait_for

from kuka.config import CONFIG_FILE, load_config
from teleop_msgs.msg import HapticState, KukaState


class WatchdogTest(unittest.TestCase):
    def test_robot_goes_home_when_the_haptic_node_stops(self):
        rospy.init_node("test_watchdog")
        time_out = load_config(rospy.get_param("~kuka_config", str(CONFIG_FILE))).time_out
        kuka = Latest("/kuka/state", KukaState, keep=True)
        haptic = Latest("/HapticDev/state", HapticState)
        hand = rospy.Publisher("/HapticDev/sim_hand", PoseStamped, queue_size=1, latch=True)
        buttons = rospy.Publisher("/HapticDev/sim_buttons", Int32, queue_size=1)
        wait_for(lambda: haptic.msg is not None and haptic.msg.robot_home, 240.0, "robot home")
        home = point(kuka.msg.tool_pose.position)

        def main_loop():
            buttons.publish(Int32(1))
            return haptic.msg.state == HapticState.MAIN_LOOP

        wait_for(main_loop, 30.0, "MAIN_LOOP after pressing button 1", poll=0.2)
        msg = PoseStamped()
        msg.header.frame_id = "sigma7_base"
        msg.pose.position.y, msg.pose.orientation.w = 0.02, 1.0  # 16 mm sideways at the tool
        hand.publish(msg)

        def tool():
            return point(kuka.msg.tool_pose.position)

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
