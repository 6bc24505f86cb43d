#!/usr/bin/env python3
"""rostest (CAD mode): homing, the Appendix A tf tree, and the CAD workspace centre.

Homing: the tool tip goes 15 mm above the workspace centre while the handle is held at the
haptic origin (HOMING). tf: every transform of Appendix A is connected to iiwa_link_0.
CAD mode: /kuka/ws_center is the CAD chain, off the sim world's true hole by exactly the
error the sim world sets (none in the nominal world).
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

from camera.chain import CadConfig, compute_chain, mm_to_m
from camera.csv_files import read_matrix
from camera.markers import MarkerConfig
from camera.sim_world import SimWorld
from teleop_msgs.msg import HapticState, KukaState

FRAMES = [
    *(f"iiwa_link_{i}" for i in range(1, 8)),
    "iiwa_link_ee",
    "tool_tip",
    "camera_link",
    "camera_rgb_optical_frame",
    "camera_depth_optical_frame",
    "qr_divot",
    "qr_divot_corrected",
    "qr_cut",
    "ws_center",
    "sigma7_base",
    "sigma7_handle",
    "chai3d_world",
]


class HomingTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_homing")
        cls.kuka = Latest("/kuka/state", KukaState)
        cls.haptic = Latest("/HapticDev/state", HapticState)
        cls.handle = Latest("/HapticDev/pose", PoseStamped)
        cls.tf = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf)
        cls.centre = rospy.wait_for_message("/kuka/ws_center", PoseStamped, timeout=120.0)
        wait_for(
            lambda: cls.kuka.msg is not None and cls.kuka.msg.mode == KukaState.AT_HOME,
            240.0,
            "the robot at home (/kuka/state AT_HOME)",
        )
        rospy.sleep(1.0)

    def test_tool_tip_is_15_mm_above_the_workspace_centre(self):
        tool = point(self.kuka.msg.tool_pose.position)
        target = point(self.centre.pose.position) + [0.0, 0.0, 0.015]
        self.assertLess(np.linalg.norm(tool - target), 1e-3, f"tool {tool} vs home {target}")
        # tool z down (Appendix B): the tool's z axis in iiwa_link_0 points to -z
        t = self.tf.lookup_transform("iiwa_link_0", "tool_tip", rospy.Time(0), rospy.Duration(5))
        q = t.transform.rotation
        z_axis_z = 1.0 - 2.0 * (q.x * q.x + q.y * q.y)
        self.assertLess(z_axis_z, -0.999)

    def test_handle_is_held_at_the_haptic_origin_while_homing(self):
        wait_for(
            lambda: self.haptic.msg is not None and self.haptic.msg.robot_home,
            60.0,
            "the haptic station to see the robot at home",
        )
        self.assertEqual(self.haptic.msg.state, HapticState.HOMING)
        handle = point(self.handle.msg.pose.position)
        self.assertLess(np.linalg.norm(handle), 1e-3, f"handle at {handle}")

    def test_every_appendix_a_frame_connects_to_the_robot_base(self):
        missing = []
        for frame in FRAMES:
            try:
                self.tf.lookup_transform("iiwa_link_0", frame, rospy.Time(0), rospy.Duration(10))
            except tf2_ros.TransformException as exc:
                missing.append(f"{frame}: {exc}")
        self.assertEqual(missing, [])

    def test_tf_ws_center_is_the_published_centre(self):
        t = self.tf.lookup_transform("iiwa_link_0", "ws_center", rospy.Time(0), rospy.Duration(5))
        np.testing.assert_allclose(
            point(t.transform.translation), point(self.centre.pose.position), atol=1e-5
        )  # the tf chain is the product of the four Appendix A transforms: rounding, not 10 um

    def test_chai3d_world_is_the_sigma7_frame_flipped(self):
        t = self.tf.lookup_transform(
            "sigma7_base", "chai3d_world", rospy.Time(0), rospy.Duration(5)
        )
        q = t.transform.rotation
        # diag(1, -1, -1): a half turn about x
        np.testing.assert_allclose(np.abs([q.x, q.y, q.z, q.w]), [1, 0, 0, 0], atol=1e-9)

    def test_cad_mode_is_off_by_the_sim_worlds_error(self):
        config = Path(rospkg.RosPack().get_path("camera")) / "config"
        cad = CadConfig.load(config / "cad.yaml")
        expected = mm_to_m(compute_chain(read_matrix(config / "kukaTqr.csv"), cad).T_kuka_ws)
        world = SimWorld.load(config / "sim_world.yaml", MarkerConfig.load(config / "markers.yaml"))
        truth = world.ws_center(cad.cut_to_ws_mm)[:3, 3]
        centre = point(self.centre.pose.position)
        np.testing.assert_allclose(centre, expected[:3, 3], atol=1e-6)
        self.assertAlmostEqual(
            np.linalg.norm(centre - truth), np.linalg.norm(expected[:3, 3] - truth), places=6
        )
        self.assertLess(np.linalg.norm(centre - truth), 1e-4)  # the nominal world is CAD's


if __name__ == "__main__":
    rostest.rosrun("teleop_tests", "homing", HomingTest)
