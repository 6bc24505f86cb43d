#!/usr/bin/env python3
"""sim_operator.py: a simulated person at the simulated Sigma.7 doing the drilling task.

Waits for the workspace centre (/kuka/ws_center, latched) and for the haptic station to be
HOMING with the robot at home, presses button 1 (/HapticDev/sim_buttons), and once the
station is in MAIN_LOOP moves the hand (/HapticDev/sim_hand, held through the simulated hand
impedance, so it feels the rendered forces) through experiments.operator.SimulatedOperator's plan,
reading the handle on /HapticDev/pose (sigma7_base) to yield to the guide once the burr is
through the guide's hole. Publishes the phase on /sim_operator/phase (std_msgs/String,
latched; DONE at the end).

Params: ~kuka_config (kuka_params_rt.yaml: centre line, scaling), ~rate (200 Hz), ~start_delay
(s after MAIN_LOOP), and the OperatorParams fields (approach_height, side_offset, aim_error,
guide_height, depth, speed, drill_speed, dwell, tremor_amplitude, tremor_frequency, seed; SI
units).
"""

import dataclasses
import sys

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped
from std_msgs.msg import Int32, String

from experiments.operator import OperatorError, OperatorParams, SimulatedOperator
from kuka.config import CONFIG_FILE, ConfigError, load_config
from kuka.setup_ros import SetupError, setupROS
from teleop_msgs.msg import HapticState

BUTTON_1 = 1


def read_params():
    """All parameters, validated and logged once."""
    fields = {f.name: f.default for f in dataclasses.fields(OperatorParams)}
    values = {k: rospy.get_param(f"~{k}", v) for k, v in fields.items()}
    values["seed"] = int(values["seed"])
    for key in set(values) - {"seed"}:
        values[key] = float(values[key])
    params = OperatorParams(**values).validate()
    rate = float(rospy.get_param("~rate", 200.0))
    if not 10.0 <= rate <= 1000.0:
        raise OperatorError(f"~rate = {rate}: allowed range [10, 1000] Hz")
    delay = float(rospy.get_param("~start_delay", 1.0))
    if not 0.0 <= delay <= 60.0:
        raise OperatorError(f"~start_delay = {delay}: allowed range [0, 60] s")
    config = load_config(rospy.get_param("~kuka_config", str(CONFIG_FILE)))
    rospy.loginfo("sim_operator: %s, rate %.0f Hz, start delay %.1f s", params, rate, delay)
    return params, rate, delay, config


class SimOperatorNode:
    def __init__(self, params, rate, delay, config):
        self.params, self.rate, self.delay, self.config = params, rate, delay, config
        self.state = None
        self.handle = None  # (3,) handle position in sigma7_base [m], from /HapticDev/pose
        self.hand_pub = rospy.Publisher("/HapticDev/sim_hand", PoseStamped, queue_size=1)
        self.button_pub = rospy.Publisher("/HapticDev/sim_buttons", Int32, queue_size=1)
        self.phase_pub = rospy.Publisher("/sim_operator/phase", String, queue_size=1, latch=True)
        rospy.Subscriber("/HapticDev/state", HapticState, self._on_state, queue_size=1)
        rospy.Subscriber("/HapticDev/pose", PoseStamped, self._on_pose, queue_size=1)

    def _on_state(self, msg):
        self.state = msg

    def _on_pose(self, msg):
        p = msg.pose.position
        self.handle = np.array([p.x, p.y, p.z])

    def _wait(self, what, predicate, timeout=600.0):
        deadline = rospy.Time.now() + rospy.Duration(timeout)
        while not predicate():
            if rospy.is_shutdown():
                sys.exit(0)
            if rospy.Time.now() > deadline:
                raise TimeoutError(f"sim_operator: waited {timeout:.0f} s for {what}")
            rospy.sleep(0.05)

    def _publish_phase(self, name):
        self.phase_pub.publish(String(name))
        rospy.loginfo("sim_operator: %s", name)

    def run(self):
        self._publish_phase("WAITING")
        centre = rospy.wait_for_message("/kuka/ws_center", PoseStamped)
        p = centre.pose.position
        teleop = setupROS(self.config, np.array([p.x, p.y, p.z]))
        mapping = teleop.mapping
        op = SimulatedOperator(teleop.ws_center, mapping.anchor, mapping.tool_rotation, self.params)
        self._wait(
            "HOMING with the robot at home",
            lambda: self.state is not None
            and self.state.state == HapticState.HOMING
            and self.state.robot_home,
        )
        self._publish_phase("PRESS_BUTTON")
        deadline = rospy.Time.now() + rospy.Duration(30.0)
        while self.state.state != HapticState.MAIN_LOOP:
            self.button_pub.publish(Int32(BUTTON_1))
            rospy.sleep(0.1)
            if rospy.Time.now() > deadline:
                raise TimeoutError("sim_operator: button 1 did not start MAIN_LOOP in 30 s")
        self.button_pub.publish(Int32(0))
        rospy.sleep(self.delay)
        hand = PoseStamped()
        hand.header.frame_id = "sigma7_base"
        hand.pose.orientation.w = 1.0  # a non-zero quaternion: the hand holds the handle
        phase, start, period = None, rospy.Time.now(), rospy.Rate(self.rate)
        while not rospy.is_shutdown():
            t = (rospy.Time.now() - start).to_sec()
            if op.phase(t) != phase:
                phase = op.phase(t)
                self._publish_phase(phase)
            felt = None if self.handle is None else mapping.haptic_to_robot(self.handle)
            target = mapping.robot_to_haptic(op.target(t, felt))
            hand.header.stamp = rospy.Time.now()
            hand.pose.position.x, hand.pose.position.y, hand.pose.position.z = target
            self.hand_pub.publish(hand)
            if phase == "DONE":
                break
            period.sleep()
        rospy.spin()  # keep the latched DONE and the last hand target for the report


def main():
    rospy.init_node("sim_operator")
    try:
        node = SimOperatorNode(*read_params())
        node.run()
    except (OperatorError, ConfigError, SetupError, TimeoutError, ValueError) as exc:
        rospy.logfatal("sim_operator: %s", exc)
        sys.exit(1)


if __name__ == "__main__":
    main()
