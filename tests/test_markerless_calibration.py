#!/usr/bin/env python3
"""rostest (markerless mode): the whole sequence without markers on the simulated system.

kuka_test.py moves to the markerless calibration pose and calls /camera/calibrate, which
computation.py serves in markerless mode: it fuses depth images of the simulated Acusense,
registers the work block's CAD model and publishes the workspace centre; the robot homes 15 mm
above it and the main loop starts when the operator presses button 1. The centre must lie
within 0.5 mm of the sim world's true hole, and no marker is detected on the way.
"""

import unittest
from pathlib import Path

import numpy as np
import rospkg
import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from system_helpers import Latest, SimHand, point, wait_for

from camera.chain import CadConfig
from camera.markers import MarkerConfig
from camera.sim_world import SimWorld
from teleop_msgs.msg import HapticState, KukaState

CALIBRATION_POSITION = np.array([679.5, -234.6, 209.2]) / 1000.0  # full_system.launch default


class MarkerlessCalibrationTest(unittest.TestCase):
    def test_markerless_centre_home_and_main_loop(self):
        rospy.init_node("test_markerless_calibration")
        config = Path(rospkg.RosPack().get_path("camera")) / "config"
        cad = CadConfig.load(config / "cad.yaml")
        world = SimWorld.load(config / "sim_world.yaml", MarkerConfig.load(config / "markers.yaml"))
        truth = world.ws_center(cad.cut_to_ws_mm)[:3, 3]
        kuka = Latest("/kuka/state", KukaState, keep=True)
        haptic = Latest("/HapticDev/state", HapticState)

        centre = rospy.wait_for_message("/kuka/ws_center", PoseStamped, timeout=400.0)
        error = np.linalg.norm(point(centre.pose.position) - truth)
        self.assertLess(error, 0.5e-3, f"markerless centre {error * 1e3:.3f} mm off the truth")
        # The registration ran at the calibration pose.
        near = [
            np.linalg.norm(point(m.tool_pose.position) - CALIBRATION_POSITION) < 2e-3
            for m in kuka.messages()
        ]
        self.assertTrue(any(near), "the tool never stood at the markerless calibration pose")

        wait_for(
            lambda: kuka.msg is not None and kuka.msg.mode == KukaState.AT_HOME,
            300.0,
            "the robot at home after the markerless calibration",
        )
        home = point(centre.pose.position) + [0.0, 0.0, 0.015]
        np.testing.assert_allclose(point(kuka.msg.tool_pose.position), home, atol=1e-3)
        SimHand().start_main_loop(haptic)
        wait_for(
            lambda: kuka.msg.mode == KukaState.REAL_TIME, 60.0, "the robot in the real-time loop"
        )
        topics = dict(rospy.get_published_topics())
        self.assertNotIn("/camera/markers", topics, "markerless mode must run no marker detector")


if __name__ == "__main__":
    rostest.rosrun("teleop_tests", "markerless_calibration", MarkerlessCalibrationTest)
