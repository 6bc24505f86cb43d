"""Helpers for the full-system rostests: latest-message caches and waits on a live system."""

import threading

import numpy as np
import rospy


class Latest:
    """Keep the latest message of a topic (and optionally all of them)."""

    def __init__(self, topic, msg_type, keep=False):
        self.msg, self.all, self._lock = None, [], threading.Lock()
        self._keep = keep
        self.sub = rospy.Subscriber(topic, msg_type, self._on, queue_size=100)

    def _on(self, msg):
        with self._lock:
            self.msg = msg
            if self._keep:
                self.all.append(msg)

    def messages(self):
        with self._lock:
            return list(self.all)


def wait_for(predicate, timeout, what, poll=0.05):
    """Wait until predicate() is true; AssertionError naming `what` after timeout [s]."""
    deadline = rospy.Time.now() + rospy.Duration(timeout)
    while not rospy.is_shutdown():
        value = predicate()
        if value:
            return value
        if rospy.Time.now() > deadline:
            raise AssertionError(f"waited {timeout:.0f} s for {what}")
        rospy.sleep(poll)
    raise AssertionError(f"shut down while waiting for {what}")


def point(p):
    """numpy (3,) of a geometry_msgs Point or Vector3."""
    return np.array([p.x, p.y, p.z])


def settle(get, timeout, tolerance, window=1.0, what="a steady value"):
    """Wait until get() -> (3,) changes by less than `tolerance` [m] over `window` [s]."""
    deadline = rospy.Time.now() + rospy.Duration(timeout)
    last = get()
    while not rospy.is_shutdown():
        rospy.sleep(window)
        now = get()
        if last is not None and now is not None and np.linalg.norm(now - last) < tolerance:
            return now
        if rospy.Time.now() > deadline:
            raise AssertionError(f"waited {timeout:.0f} s for {what}: last {last} -> {now}")
        last = now
    raise AssertionError("shut down")


class SimHand:
    """The test as the operator's hand: holds the simulated handle (/HapticDev/sim_hand, via
    the hand impedance) and presses button 1 (/HapticDev/sim_buttons)."""

    def __init__(self):
        from geometry_msgs.msg import PoseStamped
        from std_msgs.msg import Int32

        self._pose_type, self._int = PoseStamped, Int32
        self.hand = rospy.Publisher("/HapticDev/sim_hand", PoseStamped, queue_size=1, latch=True)
        self.buttons = rospy.Publisher("/HapticDev/sim_buttons", Int32, queue_size=1)

    def hold(self, p):
        """Hold the handle at p (3,) in sigma7_base [m]."""
        msg = self._pose_type()
        msg.header.frame_id, msg.header.stamp = "sigma7_base", rospy.Time.now()
        msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = (float(v) for v in p)
        msg.pose.orientation.w = 1.0  # a non-zero quaternion: held
        self.hand.publish(msg)

    def start_main_loop(self, haptic, timeout=240.0, kuka=None):
        """Wait for the robot at home, press button 1 until MAIN_LOOP, release it.
        haptic: a Latest of /HapticDev/state; kuka (optional, a Latest of /kuka/state): then
        also wait until the robot streams (REAL_TIME): the KST servo is active only some
        0.5 s after it was started, so a motion asked for before may start late."""
        from teleop_msgs.msg import HapticState

        wait_for(
            lambda: haptic.msg is not None and haptic.msg.robot_home,
            timeout,
            "the haptic station to see the robot at home",
        )

        def main_loop():
            self.buttons.publish(self._int(1))
            return haptic.msg.state == HapticState.MAIN_LOOP

        wait_for(main_loop, 30.0, "MAIN_LOOP after pressing button 1", poll=0.2)
        self.buttons.publish(self._int(0))
        if kuka is not None:
            from teleop_msgs.msg import KukaState

            wait_for(
                lambda: kuka.msg is not None and kuka.msg.mode == KukaState.REAL_TIME,
                30.0,
                "the robot in REAL_TIME after MAIN_LOOP",
            )


def tool_tip(kuka):
    """Measured tool tip (3,) [m] of a Latest of /kuka/state, or None."""
    m = kuka.msg
    return None if m is None or not m.measured else point(m.tool_pose.position)
