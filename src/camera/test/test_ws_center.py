#!/usr/bin/env python3
"""rostest: /kuka/ws_center from the simulated camera vs the sim world's ground truth."""

import os
import unittest
from pathlib import Path

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import PointCloud2

from camera.chain import CadConfig, compute_chain, mm_to_m
from camera.csv_files import read_matrix
from camera.markers import MarkerConfig
from camera.sim_world import SimWorld
from teleop_msgs.msg import MarkerPoseArray
from teleop_msgs.srv import SaveCloud

CONFIG = Path(__file__).resolve().parents[1] / "config"


class WsCenterTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_ws_center")
        cls.mode = rospy.get_param("~mode")
        cls.output_csv = rospy.get_param("~output_csv")
        cls.cad = CadConfig.load(CONFIG / "cad.yaml")
        cls.world = SimWorld.load(
            CONFIG / "sim_world.yaml", MarkerConfig.load(CONFIG / "markers.yaml")
        )
        cls.truth = cls.world.ws_center(cls.cad.cut_to_ws_mm)[:3, 3]

    def ws_center(self):
        msg = rospy.wait_for_message("/kuka/ws_center", PoseStamped, timeout=240.0)
        self.assertEqual(msg.header.frame_id, "iiwa_link_0")
        return np.array([msg.pose.position.x, msg.pose.position.y, msg.pose.position.z])

    def test_ws_center_against_ground_truth(self):
        p = self.ws_center()
        error = np.linalg.norm(p - self.truth)
        if self.mode in ("camera", "markerless"):
            self.assertLess(error, 0.5e-3, f"{self.mode} mode {p} vs truth {self.truth}")
        else:
            # CAD mode is the CAD chain; the nominal sim world puts the blocks where CAD says
            # (per-trial worlds with errors: experiments.world_model).
            cad = mm_to_m(compute_chain(read_matrix(CONFIG / "kukaTqr.csv"), self.cad).T_kuka_ws)[
                :3, 3
            ]
            np.testing.assert_allclose(p, cad, atol=1e-6)
            self.assertLess(error, 1e-4)
        # KukaTWS.csv holds the same pose in mm.
        np.testing.assert_allclose(read_matrix(self.output_csv)[:3, 3] / 1000.0, p, atol=1e-5)

    def test_markers_and_cloud_are_published(self):
        if self.mode == "markerless":
            self.assertNotIn("/camera/markers", dict(rospy.get_published_topics()))
        else:
            self.check_markers()
        self.check_cloud()

    def check_markers(self):
        markers = rospy.wait_for_message("/camera/markers", MarkerPoseArray, timeout=240.0)
        self.assertEqual(markers.header.frame_id, "camera_rgb_optical_frame")
        self.assertEqual(sorted(m.id for m in markers.markers), [0, 1])

    def check_cloud(self):
        cloud = rospy.wait_for_message("/camera/cloud", PointCloud2, timeout=240.0)
        self.assertEqual(cloud.header.frame_id, "camera_depth_optical_frame")
        self.assertGreater(cloud.width * cloud.height, 100000)
        rospy.wait_for_service("/camera/save_cloud", timeout=240.0)
        res = rospy.ServiceProxy("/camera/save_cloud", SaveCloud)(filename="test.ply")
        self.assertTrue(res.success, res.message)
        self.assertTrue(os.path.isfile(res.path))
        # The depth noise drops different pixels in each frame: the saved cloud is a later one.
        n = cloud.width * cloud.height
        self.assertLess(abs(res.points - n), 0.02 * n, f"saved {res.points} vs received {n}")


if __name__ == "__main__":
    rostest.rosrun("camera", "test_ws_center", WsCenterTest)
