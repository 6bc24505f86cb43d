#!/usr/bin/env python3
"""omni_node.py (thesis 6.2): the haptic station. A 1 kHz haptic loop in its own thread renders
the registered scene (prism, guide, viscous sphere) or the homing spring-damper on the device
and publishes the handle pose; timers publish the state, rviz markers and tf.

Publishes /HapticDev/pose (PoseStamped, sigma7_base), /HapticDev/force (WrenchStamped),
/HapticDev/state (teleop_msgs/HapticState), /omni/markers (MarkerArray, chai3d_world; the
static prism/guide/sphere on latched /omni/scene_markers, real geometry), tf sigma7_base ->
chai3d_world (static; the robot side publishes iiwa_link_0 -> sigma7_base) and sigma7_base ->
sigma7_handle. With ~registration topic it first waits for the latched /kuka/ws_center and
/kuka/home_pose (PoseStamped, iiwa_link_0). Subscribes /kuka/at_home (std_msgs/Bool), /kuka/state
(KukaState: STOPPED or EMERGENCY takes MAIN_LOOP back to HOMING), and with
the simulated device /HapticDev/sim_hand (PoseStamped: hand position held through the hand
impedance; all-zero quaternion releases) and /HapticDev/sim_buttons (std_msgs/Int32 bitmask,
bit 0 = button 1). Services /omni/set_feedback (std_srvs/SetBool), /omni/start (std_srvs/Trigger:
the same as a press of button 1).
"""

import sys
import threading
from pathlib import Path

import numpy as np
import rospkg
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, WrenchStamped
from std_msgs.msg import Bool, Int32
from std_srvs.srv import SetBool, SetBoolResponse, Trigger, TriggerResponse
from visualization_msgs.msg import MarkerArray

from kuka.config import ConfigError as KukaConfigError
from kuka.config import load_config
from kuka.mapping import HapticToToolMapping, MappingError
from kuka.sync_publisher import sync_publisher
from omni import conversions as cv
from omni.config import ConfigError, OmniConfig
from omni.controller import HapticController
from omni.device import SIGMA7, DeviceError
from omni.effects import GainError, clamp_gain
from omni.fd_device import ForceDimensionDevice
from omni.haptic_loop import HapticLoop
from omni.mesh import MeshError, read_stl
from omni.registration import RegistrationError, resolve_registration
from omni.scene import build_scene, work_area_to_haptic
from omni.sim_device import SimulatedSigma7
from omni.state_machine import MAIN_LOOP, STATE_NAMES
from teleop_msgs.msg import HapticState, KukaState

BASE, HANDLE, WORLD, ROBOT = "sigma7_base", "sigma7_handle", "chai3d_world", "iiwa_link_0"


def read_registration(cfg):
    """The scene's registration: kuka_config and, with registration topic, the latched topics."""
    kuka = load_config(cfg.kuka_config) if cfg.kuka_config else None
    ws_center = home = None
    if cfg.registration == "topic":
        rospy.loginfo(
            "omni: registration from the running system: waiting up to %.0f s for the latched "
            "/kuka/ws_center and /kuka/home_pose",
            cfg.registration_timeout,
        )
        msgs = []
        for topic in ("/kuka/ws_center", "/kuka/home_pose"):
            try:
                msgs.append(rospy.wait_for_message(topic, PoseStamped, cfg.registration_timeout))
            except rospy.ROSException as exc:
                raise RegistrationError(
                    f"no {topic} within ~registration_timeout = {cfg.registration_timeout} s "
                    "(is the kuka side running?)"
                ) from exc
        ws_center = cv.position_in_frame(msgs[0], ROBOT, "/kuka/ws_center")
        home = cv.position_in_frame(msgs[1], ROBOT, "/kuka/home_pose")
    reg = resolve_registration(cfg, kuka, ws_center, home)
    rospy.loginfo(
        "omni: registration: %s: center_line %s, scaling %.3f, ws_center %s m, anchor %s m",
        reg.source,
        np.round(reg.center_line, 4).tolist(),
        reg.scaling_factor,
        np.round(reg.ws_center, 5).tolist(),
        np.round(reg.anchor, 5).tolist(),
    )
    return reg


class OmniNode:
    def __init__(self, cfg, package_dir, reg):
        self.cfg, self.reg = cfg, reg
        spec = SIGMA7
        notes = []
        stiffness = [
            clamp_gain("prism_stiffness", cfg.prism_stiffness, spec.max_stiffness, notes),
            clamp_gain("guide_stiffness", cfg.guide_stiffness, spec.max_stiffness, notes),
        ]
        viscosity = clamp_gain("viscosity", cfg.viscosity, spec.max_damping, notes)
        mapping = HapticToToolMapping(reg.center_line, reg.anchor, reg.scaling_factor)
        meshes = {}
        for name in ("prism", "guide", "prism_haptic", "guide_haptic"):
            meshes[name] = read_stl(cfg.mesh_path(f"{name}_mesh", package_dir), name)
            meshes[name].check_watertight()
        self.scene = build_scene(
            meshes["prism_haptic"],
            meshes["guide_haptic"],
            mapping,
            reg.ws_center,
            reg.center_line,
            stiffness,
            viscosity,
            cfg.viscous_radius,
            spec.max_force,
        )
        A, self.hole = work_area_to_haptic(mapping, reg.ws_center, reg.center_line)
        self.up = A[:, 2] / (A[:, 2] @ A[:, 2]) ** 0.5
        self.real = [meshes[n].transformed(A, self.hole) for n in ("prism", "guide")]
        self.controller = HapticController(
            self.scene, spec, cfg.homing_stiffness, cfg.homing_damping, feedback=cfg.haptic_feedback
        )
        for note in notes + self.controller.notes:
            rospy.logwarn("omni: %s (device specification %s)", note, spec.name)
        if cfg.device == "sim":
            self.device = SimulatedSigma7(
                cfg.sim_mass, cfg.sim_friction, cfg.sim_hand_stiffness, cfg.sim_hand_damping
            )
        else:
            self.device = ForceDimensionDevice(
                spec,
                auto_init=cfg.fd_auto_init,
                announce=rospy.logwarn,
                auto_init_delay=cfg.fd_auto_init_delay,
            )
        self.device.open()
        if isinstance(self.device, ForceDimensionDevice):
            rospy.loginfo("omni: device %s", self.device.describe())
        rospy.loginfo(
            "omni: parameters %s; hole at %s m in sigma7_base",
            vars(cfg),
            self.hole.round(5).tolist(),
        )
        self._build_messages()
        self.scene.warm_up()  # the first MAIN_LOOP step must not load the compiled render step
        self.loop = HapticLoop(
            self.device,
            self.controller,
            cfg.loop_rate,
            cfg.spin_time,
            on_step=self._on_step,
            priority=cfg.realtime_priority,
            others_priority=cfg.others_priority,
        )
        self.loop.start()  # before the timers, which watch it
        self._wire()
        rospy.Timer(rospy.Duration(1.0), self._log_priority, oneshot=True)

    def _build_messages(self):
        self.pose_msg = PoseStamped()
        self.pose_msg.header.frame_id = BASE
        self.wrench_msg = WrenchStamped()
        self.wrench_msg.header.frame_id = BASE
        self.step_count = 0
        # written by the haptic thread itself, each send bounded (kuka.sync_publisher): no
        # hand-over to a sender thread per sample, and a stalled subscriber cannot stop the loop
        self.pub_pose = sync_publisher("/HapticDev/pose", PoseStamped)
        self.pub_force = rospy.Publisher("/HapticDev/force", WrenchStamped, queue_size=10)
        self.pub_state = rospy.Publisher("/HapticDev/state", HapticState, queue_size=5)
        self.pub_markers = rospy.Publisher("/omni/markers", MarkerArray, queue_size=2)
        pub_scene = rospy.Publisher("/omni/scene_markers", MarkerArray, queue_size=1, latch=True)
        prism, guide = self.real  # the real solids; the haptic ones are grown by the burr
        v = self.scene.viscous
        pub_scene.publish(
            MarkerArray(
                markers=[
                    cv.mesh_marker("prism", 0, prism.triangles, (0.9, 0.8, 0.5, 1.0)),
                    cv.mesh_marker("guide", 1, guide.triangles, (0.3, 0.6, 0.9, 0.5)),
                    cv.sphere_marker(
                        "viscous_sphere", 2, v.centre, 2 * v.radius, (0.5, 0.5, 0.5, 0.08)
                    ),
                ]
            )
        )
        self.drill = cv.drill_marker(
            "drill", 0, 0.03 / self.reg.scaling_factor, 0.004, (0.8, 0.8, 0.8, 1.0)
        )
        self.proxy = cv.sphere_marker("proxy", 1, [0, 0, 0], 0.002, (1.0, 0.2, 0.2, 1.0))
        self.arrow = cv.arrow_marker("force", 2, (1.0, 1.0, 0.0, 1.0))
        self.tf = tf2_ros.TransformBroadcaster()
        self.static_tf = tf2_ros.StaticTransformBroadcaster()
        # T = diag(1, -1, -1) is its own inverse: sigma7_base is chai3d_world's parent, because
        # the robot side makes sigma7_base a child of iiwa_link_0 (one tf tree, Appendix A)
        self.static_tf.sendTransform(
            cv.static_transform(rospy.Time.now(), BASE, WORLD, (0.0, 0.0, 0.0), cv.Q_CHAI3D_HAPTIC)
        )

    def _wire(self):
        rospy.Subscriber("/kuka/at_home", Bool, self._on_at_home, queue_size=1)
        rospy.Subscriber("/kuka/state", KukaState, self._on_kuka_state, queue_size=1)
        if isinstance(self.device, SimulatedSigma7):
            rospy.Subscriber("/HapticDev/sim_hand", PoseStamped, self._on_sim_hand, queue_size=1)
            rospy.Subscriber("/HapticDev/sim_buttons", Int32, self._on_sim_buttons, queue_size=1)
        rospy.Service("/omni/set_feedback", SetBool, self._on_set_feedback)
        rospy.Service("/omni/start", Trigger, self._on_start)
        rospy.Timer(rospy.Duration(1.0 / self.cfg.state_rate), self._publish_state)
        rospy.Timer(rospy.Duration(1.0 / self.cfg.marker_rate), self._publish_markers)

    # --- haptic thread: cheap, pre-built messages only ---
    def _on_step(self, sample):
        # Nothing is allocated per step but the floats: each message keeps its own stamp
        # object, set in place (rospy serialises in publish(), so reuse is safe), and a step
        # that publishes nothing returns at once.
        self.step_count += 1
        pose_due = self.step_count % self.cfg.pose_decimation == 0
        force_due = self.step_count % self.cfg.force_decimation == 0
        if not (pose_due or force_due):
            return
        secs = int(sample.stamp)
        nsecs = int(round((sample.stamp - secs) * 1e9))
        if nsecs >= 1_000_000_000:
            secs, nsecs = secs + 1, nsecs - 1_000_000_000
        try:
            if pose_due:
                stamp = self.pose_msg.header.stamp
                stamp.secs, stamp.nsecs = secs, nsecs
                cv.fill_pose(self.pose_msg, stamp, sample.position, sample.rotation)
                self.pub_pose.publish(self.pose_msg)
            if force_due:
                stamp = self.wrench_msg.header.stamp
                stamp.secs, stamp.nsecs = secs, nsecs
                cv.fill_wrench(self.wrench_msg, stamp, sample.force)
                self.pub_force.publish(self.wrench_msg)
        except rospy.ROSException:  # topics closed while the node shuts down
            if not rospy.is_shutdown():
                raise

    # --- ROS callbacks: they only hand values to the haptic thread ---
    def _on_at_home(self, msg):
        self.controller.robot_home = bool(msg.data)

    def _on_kuka_state(self, msg):
        self.controller.robot_halted = msg.mode in (KukaState.STOPPED, KukaState.EMERGENCY)

    def _on_sim_hand(self, msg):
        position, rotation = cv.hand_from_pose(msg)
        self.device.set_hand_position(position, rotation)

    def _on_sim_buttons(self, msg):
        self.device.set_buttons(int(msg.data))

    def _on_set_feedback(self, req):
        self.controller.set_feedback(req.data)
        rospy.loginfo("omni: haptic feedback %s", "on" if req.data else "off")
        return SetBoolResponse(success=True, message=f"feedback {'on' if req.data else 'off'}")

    def _on_start(self, _req):
        """Software start (the panel's Start, the keyboard): the same as a press of button 1."""
        refused = self.controller.request_start()
        deadline = rospy.get_time() + 1.0
        while not refused and self.controller.machine.state != MAIN_LOOP:
            if rospy.get_time() > deadline or self.loop.stopped:
                refused = "the haptic loop did not take the start request within 1 s"
                break
            rospy.sleep(0.005)
        rospy.loginfo("omni: /omni/start: %s", refused or "MAIN_LOOP")
        return TriggerResponse(success=not refused, message=refused or "MAIN_LOOP")

    def _publish_state(self, _event):
        if self.loop.error is not None or self.loop.stopped:
            rospy.logfatal("omni: haptic loop stopped: %s", self.loop.error)
            rospy.signal_shutdown("haptic loop stopped")
            return
        self.loop.keep_others_realtime()
        s, st = self.loop.sample, self.loop.stats.snapshot()
        if s is None:
            return
        c = self.controller
        msg = HapticState()
        msg.header.stamp, msg.header.frame_id = rospy.Time.now(), BASE
        msg.state, msg.state_name = c.machine.state, STATE_NAMES[c.machine.state]
        msg.buttons, msg.feedback_enabled, msg.robot_home = s.buttons, c.feedback, c.robot_home
        msg.loop_rate, msg.period_mean = st["rate"], st["period_mean"]
        msg.period_jitter, msg.period_max, msg.overruns = (
            st["period_jitter"],
            st["period_max"],
            st["overruns"],
        )
        msg.force.x, msg.force.y, msg.force.z = (float(v) for v in s.force)
        self.pub_state.publish(msg)

    def _publish_markers(self, _event):
        s = self.loop.sample
        if s is None or rospy.is_shutdown():
            return
        stamp = rospy.Time.now()
        for m in (self.drill, self.proxy, self.arrow):
            m.header.stamp = stamp
        cv.place_drill(self.drill, s.position, self.up)
        cv.set_position(self.proxy, self.scene.proxy)
        cv.place_arrow(self.arrow, s.position, 0.005 * s.force)  # 5 mm per N
        self.pub_markers.publish(MarkerArray(markers=[self.drill, self.proxy, self.arrow]))
        q = cv.rotation_to_quaternion(s.rotation)
        self.tf.sendTransform(cv.static_transform(stamp, BASE, HANDLE, tuple(s.position), q))

    def _log_priority(self, _event):
        rospy.loginfo(
            "omni: haptic thread at %s; %s; %s",
            self.loop.priority_note,
            self.loop.others_note,
            self.scene.renderer.fast_note,
        )

    def shutdown(self):
        self.loop.stop()
        self.device.close()


def main():
    rospy.init_node("omni_node")
    package_dir = Path(rospkg.RosPack().get_path("omni"))
    try:
        cfg = OmniConfig.from_dict(rospy.get_param("~", {}), package_dir)
        node = OmniNode(cfg, package_dir, read_registration(cfg))
    except (
        ConfigError,
        KukaConfigError,
        RegistrationError,
        MappingError,
        MeshError,
        DeviceError,
        GainError,
        ValueError,
    ) as exc:
        rospy.logfatal("omni_node: %s", exc)
        sys.exit(1)
    rospy.on_shutdown(node.shutdown)
    rospy.spin()
    if node.loop.error is not None:
        sys.exit(1)


if __name__ == "__main__":
    threading.current_thread().name = "omni_node"
    main()
