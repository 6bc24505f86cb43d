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
