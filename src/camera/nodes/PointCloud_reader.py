#!/usr/bin/env python3
"""PointCloud_reader.py (thesis 6.3.5): /camera/save_cloud writes the latest /camera/cloud to .ply.

~folder (default $ROS_HOME/clouds, i.e. ~/.ros/clouds unless ROS_HOME is set), ~binary (true:
binary_little_endian, false: ascii). Points are in the cloud's own frame, metres.
"""

import os
import sys
import threading
import time

import rospkg
import rospy
from sensor_msgs.msg import PointCloud2

from camera import conversions
from camera.ply import write_ply
from teleop_msgs.srv import SaveCloud, SaveCloudResponse


class PointCloudReader:
    def __init__(self, p):
        self.p = p
        self.latest = None
        self.lock = threading.Lock()
        rospy.Subscriber("/camera/cloud", PointCloud2, self.on_cloud, queue_size=1, buff_size=2**25)
        rospy.Service("/camera/save_cloud", SaveCloud, self.on_save)

    def on_cloud(self, msg):
        with self.lock:
            self.latest = msg

    def on_save(self, req):
        with self.lock:
            msg = self.latest
        if msg is None:
            return SaveCloudResponse(
                success=False, message="no cloud received on /camera/cloud yet"
            )
        name = req.filename or time.strftime("cloud_%Y%m%d_%H%M%S.ply")
        path = name if os.path.isabs(name) else os.path.join(self.p["folder"], name)
        if not path.endswith(".ply"):
            path += ".ply"
        try:
            xyz, rgb = conversions.cloud_to_numpy(msg)
            write_ply(path, xyz, rgb, binary=self.p["binary"])
        except (OSError, ValueError) as e:
            return SaveCloudResponse(success=False, message=f"{path}: {e}")
        rospy.loginfo(f"PointCloud_reader: {len(xyz)} points ({msg.header.frame_id}) -> {path}")
        return SaveCloudResponse(
            success=True,
            message=f"{len(xyz)} points in {msg.header.frame_id}",
            path=os.path.abspath(path),
            points=len(xyz),
        )


def main():
    rospy.init_node("PointCloud_reader")
    p = {
        "folder": os.path.expanduser(
            rospy.get_param("~folder", "") or os.path.join(rospkg.get_ros_home(), "clouds")
        ),
        "binary": bool(rospy.get_param("~binary", True)),
    }
    try:
        os.makedirs(p["folder"], exist_ok=True)
    except OSError as e:
        rospy.logfatal(f"PointCloud_reader: ~folder = {p['folder']!r}: {e}")
        sys.exit(1)
    rospy.loginfo(f"PointCloud_reader: {p}")
    PointCloudReader(p)
    rospy.spin()


if __name__ == "__main__":
    main()
