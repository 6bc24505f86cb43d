#!/usr/bin/env python3
"""PointCloud_reader.py (thesis 6.3.5): /camera/save_cloud writes the next /camera/cloud to .ply.

~folder (default $ROS_HOME/clouds, i.e. ~/.ros/clouds unless ROS_HOME is set), ~binary (true:
binary_little_endian, false: ascii), ~timeout (5 s: how long a request waits for a cloud).
Points are in the cloud's own frame, metres. The node subscribes to /camera/cloud only while a
request waits: a camera driver builds a cloud only for a subscriber (the simulated one does),
and keeping one subscribed at 10 Hz cost the system about a sixth of a core for clouds that
nobody saved (bench_cpu_budget.py).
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
        self.lock = threading.Lock()  # one request at a time
        rospy.Service("/camera/save_cloud", SaveCloud, self.on_save)

    def next_cloud(self):
        """The next /camera/cloud, or None after ~timeout (subscribed only meanwhile)."""
        got, box = threading.Event(), []

        def on_cloud(msg):
            if not got.is_set():
                box.append(msg)
                got.set()

        sub = rospy.Subscriber(
            "/camera/cloud", PointCloud2, on_cloud, queue_size=1, buff_size=2**25
        )
        try:
            got.wait(self.p["timeout"])
        finally:
            sub.unregister()
        return box[0] if box else None

    def on_save(self, req):
        with self.lock:
            msg = self.next_cloud()
        if msg is None:
            return SaveCloudResponse(
                success=False, message=f"no cloud on /camera/cloud within {self.p['timeout']} s"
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
        "timeout": rospy.get_param("~timeout", 5.0),
    }
    timeout = p["timeout"]
    if isinstance(timeout, bool) or not isinstance(timeout, int | float) or not 0 < timeout <= 600:
        rospy.logfatal(f"PointCloud_reader: ~timeout = {timeout!r}: allowed range (0, 600] s")
        sys.exit(1)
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
