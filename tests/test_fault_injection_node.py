#!/usr/bin/env python3
"""rostest (fault_injection.test): the kuka_test.py node behind a fault proxy.

The proxy corrupts one reply during the home move: /kuka/state must say STOPPED with the
reason, no joint command beyond the joint or velocity limits may have been sent, and nothing
may be commanded while STOPPED. Then /kuka/home (allowed from STOPPED) homes again through the
proxy, teleoperation starts, and a duplicated reply stops it the same way.
"""

import sys
import time
import unittest
from pathlib import Path

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from std_srvs.srv import Trigger
from system_helpers import Latest, wait_for

sys.path.insert(0, str(Path(__file__).resolve().parent / "unit"))
from fault_proxy import FaultProxy

from kuka.controller import MAX_DT
from kuka.robot_model import load_robot_model
from teleop_msgs.msg import KukaState

MODEL = load_robot_model()


class FaultInjectionNode(unittest.TestCase):
    def check_commands(self, proxy, since=0):
        q = np.array([c[1] for c in proxy.joint_commands()[since:]])
        self.assertTrue(len(q) > 0)
        self.assertTrue(np.all(np.abs(q) <= MODEL.position_limits), "beyond the joint limits")
        steps = np.abs(np.diff(q, axis=0))
        self.assertTrue(np.all(steps <= MODEL.velocity_limits * MAX_DT + 2e-4), "step too big")

    def stopped_with_a_reason(self, kuka, proxy, what):
        wait_for(
            lambda: proxy.injected
            and kuka.msg is not None
            and kuka.msg.mode == KukaState.STOPPED
            and kuka.msg.reason,
            120.0,
            f"STOPPED with a reason after the {what}",
        )
        self.check_commands(proxy)
        sent = len(proxy.commands)
        rospy.sleep(1.0)
        later = [c for _, c in proxy.commands[sent:]]
        self.assertFalse([c for c in later if c.startswith(("jp_", "start"))], later)
        self.assertEqual(kuka.msg.mode, KukaState.STOPPED)

    def test_faults_on_the_robot_link_end_stopped_with_a_reason(self):
        rospy.init_node("test_fault_injection")
        kuka = Latest("/kuka/state", KukaState)
        wait_for(lambda: rospy.has_param("/sim_iiwa/bound_port"), 60.0, "the simulator")
        proxy = FaultProxy(rospy.get_param("/sim_iiwa/bound_port"), "corrupt").start()
        rospy.set_param("/fault_proxy/bound_port", proxy.port)
        wait_for(lambda: len(proxy.joint_commands()) > 50, 120.0, "the home move")
        proxy.arm()
        self.stopped_with_a_reason(kuka, proxy, "corrupted reply")

        proxy.fault, proxy.at, proxy.injected = "duplicate", None, False
        rospy.wait_for_service("/kuka/home", timeout=30.0)
        response = rospy.ServiceProxy("/kuka/home", Trigger)()
        self.assertTrue(response.success, response.message)
        wait_for(lambda: kuka.msg.mode == KukaState.AT_HOME, 120.0, "AT_HOME after /kuka/home")
        haptic = rospy.Publisher("/HapticDev/pose", PoseStamped, queue_size=1)
        deadline = time.monotonic() + 120.0
        while kuka.msg.mode != KukaState.REAL_TIME and time.monotonic() < deadline:
            msg = PoseStamped()
            msg.header.stamp, msg.header.frame_id = rospy.Time.now(), "sigma7_base"
            msg.pose.position.x, msg.pose.orientation.w = 0.005, 1.0
            haptic.publish(msg)
            rospy.sleep(0.01)
        self.assertEqual(kuka.msg.mode, KukaState.REAL_TIME)
        proxy.arm()
        self.stopped_with_a_reason(kuka, proxy, "duplicated reply")
        proxy.stop()


if __name__ == "__main__":
    rostest.rosrun("teleop_tests", "fault_injection", FaultInjectionNode)
