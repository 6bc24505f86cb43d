#!/usr/bin/env python3
"""rostest: the simulated operator drills the hole, with or without haptic feedback (~feedback).

With feedback the virtual guide corrects the operator's aiming error: the deepest tool tip
ends on the hole axis. Without it (thesis 7.1's NH configurations) the guide exerts no force
and the aiming error stays in the hole.
"""

import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped, WrenchStamped
from std_msgs.msg import String
from system_helpers import Latest, point, wait_for

from experiments.operator import OperatorParams
from teleop_msgs.msg import KukaState


class HapticGuideTest(unittest.TestCase):
    def test_descent_ends_on_the_hole_axis_only_with_feedback(self):
        rospy.init_node("test_haptic_guide")
        feedback = rospy.get_param("~feedback")
        aim_error = rospy.get_param("/sim_operator/aim_error", OperatorParams().aim_error)
        phase = Latest("/sim_operator/phase", String)
        samples, forces = [], []

        def on_kuka(msg):
            if msg.measured and phase.msg is not None and phase.msg.data == "DRILL":
                samples.append(point(msg.tool_pose.position))

        def on_force(msg):
            if phase.msg is not None and phase.msg.data in ("APPROACH", "DESCEND"):
                forces.append(np.linalg.norm(point(msg.wrench.force)))

        rospy.Subscriber("/kuka/state", KukaState, on_kuka, queue_size=100)
        rospy.Subscriber("/HapticDev/force", WrenchStamped, on_force, queue_size=1000)
        centre = point(rospy.wait_for_message("/kuka/ws_center", PoseStamped, 120.0).pose.position)
        wait_for(lambda: phase.msg is not None and phase.msg.data == "DONE", 600.0, "DONE")
        self.assertTrue(samples, "no tool sample while drilling")
        deepest = min(samples, key=lambda p: p[2])
        off_axis = np.linalg.norm((deepest - centre)[:2])
        depth = centre[2] - deepest[2]
        self.assertGreater(depth, 0.004, f"drilled only {depth * 1e3:.2f} mm deep")
        if feedback:
            self.assertLess(off_axis, 0.5e-3, f"{off_axis * 1e3:.2f} mm off the hole axis")
            self.assertGreater(max(forces), 0.5, "the guide never pushed")
        else:
            self.assertGreater(off_axis, 0.5 * aim_error, "something corrected the aim")
            self.assertLess(max(forces), 0.5, f"a force of {max(forces):.2f} N without feedback")


if __name__ == "__main__":
    rostest.rosrun("teleop_tests", "haptic_guide", HapticGuideTest)
