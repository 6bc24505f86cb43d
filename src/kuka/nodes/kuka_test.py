#!/usr/bin/env python3
"""kuka_test.py (thesis 6.1.1, Appendix C): home PTP, then the real-time loop on /Pose4kuka.

Connects with the KST client to ~robot_ip:~port (sim: 127.0.0.1), PTPs home at velocity_ptp,
then a loop thread runs kuka.controller.KukaController (latest target -> IK -> checks ->
sendJointsPositions). Publishes /kuka/state (teleop_msgs/KukaState), /joint_states (measured,
iiwa_joint_1..7) and the latched /kuka/at_home (std_msgs/Bool); offers /kuka/stop
(std_srvs/Trigger). On shutdown: stop the servo, PTP home, close.
Params: ~config, ~ws_center_file (as listener.py), ~sim (true), ~robot_ip ("" = the config's
ip), ~port (the config's port), ~port_param (name of a parameter holding the port, e.g.
/sim_iiwa/bound_port, waited for; tests use it with a free port), ~publish_rate (50 Hz).
"""

import sys
import threading

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool
from std_srvs.srv import Trigger, TriggerResponse

from kuka import conversions
from kuka.config import CONFIG_FILE, ConfigError
from kuka.controller import KukaController, Mode
from kuka.home import HomeError
from kuka.kst_client import KstClient, KstError
from kuka.setup_ros import SetupError, load_teleop
from kuka.ws_center import WS_CENTER_FILE, WsCenterError
from teleop_msgs.msg import KukaState


def read_params(config):
    """Connection parameters, validated and logged once."""
    sim = rospy.get_param("~sim", True)
    robot_ip = rospy.get_param("~robot_ip", "")
    host = "127.0.0.1" if sim else (robot_ip or config.ip)
    port = rospy.get_param("~port", config.port)
    port_param = rospy.get_param("~port_param", "")
    if port_param:
        while not rospy.is_shutdown() and not rospy.has_param(port_param):
            rospy.sleep(0.1)
        port = rospy.get_param(port_param)
    if isinstance(port, bool) or not isinstance(port, int) or not 0 < port < 65536:
        raise ConfigError(f"~port = {port!r}: allowed range 1..65535")
    rate = rospy.get_param("~publish_rate", 50.0)
    if not isinstance(rate, int | float) or not 1.0 <= rate <= 1000.0:
        raise ConfigError(f"~publish_rate = {rate!r}: allowed range [1, 1000] Hz")
    params = {"sim": bool(sim), "host": host, "port": port, "publish_rate": float(rate)}
    rospy.loginfo("%s: %s", rospy.get_name(), params)
    return params


class KukaTestNode:
    def __init__(self, teleop, params):
        self.teleop = teleop
        client = KstClient(
            params["host"],
            params["port"],
            timeout=2.0,
            connect_timeout=30.0,
            position_limits=teleop.model.position_limits,
        )
        self.controller = KukaController(client, teleop)
        self.state_pub = rospy.Publisher("/kuka/state", KukaState, queue_size=1)
        self.joint_pub = rospy.Publisher("/joint_states", JointState, queue_size=1)
        self.at_home_pub = rospy.Publisher("/kuka/at_home", Bool, queue_size=1, latch=True)
        self._at_home = None
        self._running = True
        rospy.Subscriber("/Pose4kuka", PoseStamped, self.on_target, queue_size=1)
        rospy.Service("/kuka/stop", Trigger, self.on_stop)
        rospy.Timer(rospy.Duration(1.0 / params["publish_rate"]), self.publish)

    def on_target(self, msg):
        if msg.header.frame_id != "iiwa_link_0":
            rospy.logwarn_throttle(5.0, "ignoring /Pose4kuka in frame %r", msg.header.frame_id)
            return
        self.controller.set_target(conversions.pose_to_matrix(msg.pose))

    def on_stop(self, _request):
        self.controller.stop("stop requested on /kuka/stop")
        return TriggerResponse(success=True, message="stopping the servo and holding")

    def publish(self, _event=None):
        c = self.controller
        now = rospy.Time.now()
        msg = KukaState(mode=int(c.mode), mode_name=c.mode.name, reason=c.reason)
        msg.header.stamp, msg.header.frame_id = now, "iiwa_link_0"
        msg.joint_names = list(self.teleop.model.joint_names)
        measured = c.measured
        if c.commanded is not None:
            msg.commanded = [float(v) for v in c.commanded]
        if measured is not None:
            msg.measured = [float(v) for v in measured]
            tool = self.teleop.kinematics.fkine(measured)
            msg.tool_pose = conversions.matrix_to_pose(tool)
            self.joint_pub.publish(conversions.joint_state(msg.joint_names, measured, now))
            target = c.target
            if target is not None:
                msg.target_pose = conversions.matrix_to_pose(target)
                msg.position_error = float(np.linalg.norm(target[:3, 3] - tool[:3, 3]))
        msg.ik_iterations, msg.loop_rate = int(c.ik_iterations), float(c.loop_rate)
        self.state_pub.publish(msg)
        at_home = c.mode == Mode.AT_HOME
        if at_home != self._at_home:
            self._at_home = at_home
            self.at_home_pub.publish(Bool(at_home))

    def loop(self):
        last = None
        while self._running and not rospy.is_shutdown():
            self.controller.step()
            if self.controller.mode != last:
                last = self.controller.mode
                log = rospy.logerr if last == Mode.STOPPED else rospy.loginfo
                log("%s: %s %s", rospy.get_name(), last.name, self.controller.reason)

    def run(self):
        self.controller.connect_and_home()
        rospy.loginfo(
            "%s: at home %s deg",
            rospy.get_name(),
            np.degrees(self.teleop.home.joints).round(2).tolist(),
        )
        thread = threading.Thread(target=self.loop, name="kuka_rt_loop", daemon=True)
        thread.start()
        rospy.spin()
        self._running = False
        thread.join(timeout=5.0)
        self.controller.shutdown()
        rospy.loginfo(
            "%s: %s %s", rospy.get_name(), self.controller.mode.name, self.controller.reason
        )


def main():
    rospy.init_node("kuka_test")
    try:
        config_file = rospy.get_param("~config", str(CONFIG_FILE))
        ws_file = rospy.get_param("~ws_center_file", str(WS_CENTER_FILE))
        teleop = load_teleop(config_file, ws_file)
        rospy.loginfo(
            "%s: config %s (%s), ws_center_file %r",
            rospy.get_name(),
            config_file,
            teleop.config,
            ws_file,
        )
        node = KukaTestNode(teleop, read_params(teleop.config))
    except (ConfigError, WsCenterError, SetupError, HomeError, ValueError) as e:
        rospy.logfatal("%s: %s", rospy.get_name(), e)
        sys.exit(1)
    try:
        node.run()
    except KstError as e:
        node.controller.fault(str(e))
        node.publish()
        rospy.logfatal("%s: %s", rospy.get_name(), e)
        node.controller.client.close()
        sys.exit(1)


if __name__ == "__main__":
    main()
