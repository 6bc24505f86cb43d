#!/usr/bin/env python3
"""rostest (camera mode): the thesis's calibration sequence on the simulated robot and camera.

kuka_test.py moves to the calibration pose, the simulated Acusense sees both markers,
RGB_reader.py averages their relative pose over 10 frames, computation.py publishes the
workspace centre, and the robot homes 15 mm above it. The calibrated centre must lie within
0.5 mm of the sim world's true hole; the marker frames join the tf tree while seen.
"""

import unittest
from pathlib import Path

import numpy as np
import rospkg
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PoseStamped
from system_helpers import Latest, point, wait_for

from camera.chain import CadConfig
from camera.markers import MarkerConfig
from camera.sim_world import SimWorld
from teleop_msgs.msg import KukaState, MarkerPoseArray


class CalibrationTest(unittest.TestCase):
    def test_camera_mode_centre_and_homing(self):
        rospy.init_node("test_calibration")
        config = Path(rospkg.RosPack().get_path("camera")) / "config"
        markers = MarkerConfig.load(config / "markers.yaml")
        cad = CadConfig.load(config / "cad.yaml")
        truth = SimWorld.load(config / "sim_world.yaml", markers).ws_center(cad.cut_to_ws_mm)
        tf = tf2_ros.Buffer()
        tf2_ros.TransformListener(tf)
        kuka = Latest("/kuka/state", KukaState)

        seen = rospy.wait_for_message("/camera/markers", MarkerPoseArray, timeout=300.0)
        while len(seen.markers) < 2:
            seen = rospy.wait_for_message("/camera/markers", MarkerPoseArray, timeout=60.0)
        for m in seen.markers:
            tf.lookup_transform("iiwa_link_0", f"marker_{m.id}", rospy.Time(0), rospy.Duration(5))

        centre = rospy.wait_for_message("/kuka/ws_center", PoseStamped, timeout=300.0)
        error = np.linalg.norm(point(centre.pose.position) - truth[:3, 3])
        self.assertLess(error, 0.5e-3, f"camera-mode centre {error * 1e3:.3f} mm off the truth")

        wait_for(
            lambda: kuka.msg is not None and kuka.msg.mode == KukaState.AT_HOME,
            300.0,
            "the robot at home after the calibration",
        )
        home = point(centre.pose.position) + [0.0, 0.0, 0.015]
        np.testing.assert_allclose(point(kuka.msg.tool_pose.position), home, atol=1e-3)


if __name__ == "__main__":
    rostest.rosrun("teleop_tests", "calibration", CalibrationTest)
