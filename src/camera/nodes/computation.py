#!/usr/bin/env python3
"""computation.py (thesis 6.3.6, Appendix A): the target hole T_KUKA^WS in the robot frame.

Camera mode (~camera_calibration true): T_DIVOT^CUT is the measured /camera/relative_pose
(asked for once on /camera/calibrate at start when ~calibrate_at_start); CAD mode: CAD's 65 mm.
Writes ~output_csv (KukaTWS.csv, 4x4 mm), publishes /kuka/ws_center (latched, ~world_frame, m)
and the static tf iiwa_link_0 -> qr_divot -> qr_divot_corrected -> qr_cut -> ws_center
(qr_divot_corrected = qr_divot in CAD mode: R_axis corrects the camera only). Logs the
fixed-point fit's residuals with T_KUKA^DIVOT when calibrate_fixed_point.py's residual file
(kukaTqr_residuals.csv next to ~kuka_t_qr) exists.
"""

import sys

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped

from camera import conversions
from camera.calibration import residual_file, residual_summary
from camera.chain import CadConfig, ChainError, compute_chain, m_to_mm, mm_to_m
from camera.csv_files import CsvFormatError, read_matrix, read_points, write_matrix
from teleop_msgs.srv import Calibrate

FRAMES = ("qr_divot", "qr_divot_corrected", "qr_cut", "ws_center")


def read_params():
    return {
        "camera_calibration": bool(rospy.get_param("~camera_calibration", True)),
        "kuka_t_qr": rospy.get_param("~kuka_t_qr"),
        "cad_config": rospy.get_param("~cad_config"),
        "output_csv": rospy.get_param("~output_csv"),
        "world_frame": rospy.get_param("~world_frame", "iiwa_link_0"),
        "calibrate_at_start": bool(rospy.get_param("~calibrate_at_start", True)),
        "calibrate_frames": int(rospy.get_param("~calibrate_frames", 0)),
    }


class Computation:
    def __init__(self, p):
        self.p = p
        self.T_kuka_divot = read_matrix(p["kuka_t_qr"])  # mm
        residuals = residual_file(p["kuka_t_qr"])
        if residuals.is_file():
            self.fit_quality = residual_summary(read_points(residuals))
        else:
            self.fit_quality = f"no fixed-point residuals ({residuals} missing)"
        rospy.loginfo(f"computation: T_KUKA^DIVOT from {p['kuka_t_qr']}: {self.fit_quality}")
        self.cad = CadConfig.load(p["cad_config"])
        self.tf = tf2_ros.StaticTransformBroadcaster()
        self.pub = rospy.Publisher("/kuka/ws_center", PoseStamped, queue_size=1, latch=True)
        if p["camera_calibration"]:
            rospy.Subscriber(
                "/camera/relative_pose", PoseStamped, self.on_relative_pose, queue_size=1
            )
        else:
            self.publish(None)

    def request_calibration(self):
        rospy.loginfo("computation: camera mode, calling /camera/calibrate")
        rospy.wait_for_service("/camera/calibrate")
        res = rospy.ServiceProxy("/camera/calibrate", Calibrate)(frames=self.p["calibrate_frames"])
        if not res.success:
            rospy.logerr(f"computation: /camera/calibrate failed: {res.message}")
        return res.success

    def on_relative_pose(self, msg):
        self.publish(m_to_mm(conversions.pose_to_transform(msg.pose)))

    def publish(self, T_divot_cut_mm):
        chain = compute_chain(self.T_kuka_divot, self.cad, T_divot_cut_mm)
        write_matrix(self.p["output_csv"], chain.T_kuka_ws)
        stamp = rospy.Time.now()
        links = (chain.T_kuka_divot, chain.R_axis, chain.T_divot_cut, chain.T_cut_ws)
        parents = (self.p["world_frame"], *FRAMES[:-1])
        self.tf.sendTransform(
            [
                conversions.transform_stamped(mm_to_m(T), a, b, stamp)
                for T, a, b in zip(links, parents, FRAMES, strict=True)
            ]
        )
        T = mm_to_m(chain.T_kuka_ws)
        self.pub.publish(conversions.pose_stamped(T, self.p["world_frame"], stamp))
        mode = "camera" if T_divot_cut_mm is not None else "CAD"
        rospy.loginfo(
            f"computation ({mode} mode): T_DIVOT^CUT t = "
            f"{np.round(chain.T_divot_cut[:3, 3], 3).tolist()} mm, ws_center = "
            f"{np.round(T[:3, 3], 5).tolist()} m in {self.p['world_frame']}, "
            f"wrote {self.p['output_csv']}; T_KUKA^DIVOT {self.fit_quality}"
        )


def main():
    rospy.init_node("computation")
    try:
        p = read_params()
        rospy.loginfo(f"computation: {p}")
        node = Computation(p)
        if p["camera_calibration"] and p["calibrate_at_start"] and not node.request_calibration():
            sys.exit(1)
    except (ChainError, CsvFormatError, KeyError) as e:
        rospy.logfatal(f"computation: {e}")
        sys.exit(1)
    except rospy.ROSInterruptException:
        return
    rospy.spin()


if __name__ == "__main__":
    main()
