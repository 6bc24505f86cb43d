#!/usr/bin/env python3
"""rostest: teleop_msgs messages and services round-trip through a live ROS master."""

import unittest

import rospy
import rostest
from geometry_msgs.msg import Pose

from teleop_msgs.msg import HapticState, MarkerPose, MarkerPoseArray
from teleop_msgs.srv import SaveCloud, SaveCloudResponse


class MessagesTest(unittest.TestCase):
    def test_marker_array_round_trip(self):
        received = []
        rospy.Subscriber("/test/markers", MarkerPoseArray, received.append)
        pub = rospy.Publisher("/test/markers", MarkerPoseArray, queue_size=1, latch=True)
        pose = Pose()
        pose.position.x, pose.orientation.w = 0.25, 1.0
        msg = MarkerPoseArray(
            markers=[MarkerPose(id=7, side_length=0.04, pose=pose, reprojection_error=0.3)]
        )
        msg.header.frame_id = "camera_rgb_optical_frame"
        pub.publish(msg)
        deadline = rospy.Time.now() + rospy.Duration(10)
        while not received and rospy.Time.now() < deadline:
            rospy.sleep(0.05)
        self.assertTrue(received, "no MarkerPoseArray arrived")
        got = received[0]
        self.assertEqual(got.header.frame_id, "camera_rgb_optical_frame")
        self.assertEqual(got.markers[0].id, 7)
        self.assertAlmostEqual(got.markers[0].pose.position.x, 0.25)

    def test_state_constants_are_distinct(self):
        states = {HapticState.HOMING, HapticState.MAIN_LOOP, HapticState.STOPPED}
        self.assertEqual(len(states), 3)

    def test_service_round_trip(self):
        rospy.Service(
            "/test/save_cloud",
            SaveCloud,
            lambda req: SaveCloudResponse(success=True, path=req.filename, points=3),
        )
        rospy.wait_for_service("/test/save_cloud", timeout=10)
        reply = rospy.ServiceProxy("/test/save_cloud", SaveCloud)(filename="/tmp/x.ply")
        self.assertTrue(reply.success)
        self.assertEqual((reply.path, reply.points), ("/tmp/x.ply", 3))


if __name__ == "__main__":
    rospy.init_node("test_messages")
    rostest.rosrun("teleop_tests", "messages", MessagesTest)
