#!/usr/bin/env python3
"""rostest: the station panel under Xvfb, driven with Qt's test API (QTest) against stub
services: each button and shortcut calls its service with the request a script would send,
and the labels follow /HapticDev/state and /kuka/state."""

import sys
import threading
import time
import unittest
from pathlib import Path

import rospkg
import rospy
import rostest
from PyQt5 import QtCore, QtWidgets
from PyQt5.QtTest import QTest
from std_msgs.msg import String
from std_srvs.srv import SetBool, SetBoolResponse, Trigger, TriggerResponse

from omni import station as st
from teleop_msgs.msg import HapticState, KukaState

sys.path.insert(0, str(Path(rospkg.RosPack().get_path("omni")) / "nodes"))
import station_panel  # a node file, not a module of the library

TIMEOUT = 30.0  # s, generous: the machine is shared


class StubServices:
    """The seven services the panel calls; each call is recorded with its request."""

    def __init__(self):
        self.calls = []
        self.lock = threading.Lock()
        self.services = []
        for b in st.BUTTONS:
            kind = SetBool if b.kind == "setbool" else Trigger
            self.services.append(rospy.Service(b.service, kind, self._handler(b)))

    def _handler(self, button):
        def handle(req):
            with self.lock:
                self.calls.append((button.service, getattr(req, "data", None)))
            if button.kind == "setbool":
                return SetBoolResponse(success=True, message=f"stub {req.data}")
            return TriggerResponse(success=True, message="stub")

        return handle

    def count(self, service):
        with self.lock:
            return sum(1 for s, _ in self.calls if s == service)

    def last(self, service):
        with self.lock:
            return [d for s, d in self.calls if s == service][-1]


def wait_until(condition, timeout=TIMEOUT):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        QTest.qWait(50)
        if condition():
            return True
    return False


class StationPanelTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.app = QtWidgets.QApplication.instance() or QtWidgets.QApplication(["test"])
        rospy.init_node("test_station_panel", disable_signals=True)
        cls.stubs = StubServices()
        cls.haptic = rospy.Publisher("/HapticDev/state", HapticState, queue_size=1, latch=True)
        cls.kuka = rospy.Publisher("/kuka/state", KukaState, queue_size=1, latch=True)
        cls.recording = rospy.Publisher("/station/recording", String, queue_size=1, latch=True)
        cls.link = station_panel.RosLink(5.0)
        cls.panel = station_panel.StationPanel(cls.link, calibration_mode=True)
        cls.panel.show()
        QTest.qWaitForWindowExposed(cls.panel)
        cls.panel.activateWindow()  # shortcuts go to the active window (no window manager here)
        QTest.qWaitForWindowActive(cls.panel)

    def publish(self, haptic="HOMING", robot_home=True, feedback=True, mode="STOPPED", reason=""):
        h = HapticState(state_name=haptic, robot_home=robot_home, feedback_enabled=feedback)
        h.state = {"HOMING": 0, "MAIN_LOOP": 1, "STOPPED": 2}[haptic]
        h.loop_rate = 999.0
        self.haptic.publish(h)
        self.kuka.publish(KukaState(mode_name=mode, reason=reason, position_error=0.0004))
        self.recording.publish(String(data=""))
        ok = wait_until(
            lambda: self.panel.haptic.text().startswith(haptic)
            and self.panel.kuka.text().startswith(mode)
        )
        self.assertTrue(ok, f"labels {self.panel.haptic.text()!r}, {self.panel.kuka.text()!r}")

    def click(self, key):
        button = self.panel.buttons[key]
        service = st.BUTTONS_BY_KEY[key].service
        before = self.stubs.count(service)
        self.assertTrue(
            wait_until(button.isEnabled), f"{key} stays disabled: {self.panel.status.text()}"
        )
        QTest.mouseClick(button, QtCore.Qt.LeftButton)
        self.assertTrue(
            wait_until(lambda: self.stubs.count(service) > before),
            f"{key} did not call {service}: {self.panel.status.text()}",
        )
        self.assertTrue(wait_until(lambda: service in self.panel.status.text()))

    def test_1_each_button_calls_its_service(self):
        self.publish(haptic="HOMING", robot_home=True, feedback=True, mode="STOPPED")
        for key in ("start", "stop", "reset", "home", "recalibrate"):
            self.click(key)
        self.click("feedback")
        self.assertIs(self.stubs.last("/omni/set_feedback"), False)  # on -> asks for off
        self.click("record")
        self.assertIs(self.stubs.last("/station/record"), True)  # not recording -> start

    def test_2_keyboard_return_starts_and_space_stops(self):
        self.publish(haptic="HOMING", robot_home=True, mode="AT_HOME")
        for key, service in (
            (QtCore.Qt.Key_Return, "/omni/start"),
            (QtCore.Qt.Key_Space, "/kuka/stop"),
        ):
            before = self.stubs.count(service)
            QTest.keyClick(self.panel, key)
            self.assertTrue(
                wait_until(lambda s=service, n=before: self.stubs.count(s) > n), service
            )

    def test_3_labels_follow_the_haptic_and_robot_state(self):
        self.publish(haptic="MAIN_LOOP", mode="REAL_TIME")
        self.assertIn(st.GREEN, self.panel.haptic.styleSheet())
        self.assertIn(st.GREEN, self.panel.kuka.styleSheet())
        self.publish(
            haptic="HOMING", robot_home=False, mode="EMERGENCY", reason="rule 4: below z = 0"
        )
        self.assertEqual(self.panel.kuka.text(), "EMERGENCY: rule 4: below z = 0")
        self.assertIn(st.RED, self.panel.kuka.styleSheet())
        self.assertIn("going home", self.panel.haptic.text())
        self.assertIn(st.AMBER, self.panel.haptic.styleSheet())
        self.assertIn("999 Hz", self.panel.info["rates"].text())

    def test_4_buttons_the_state_does_not_allow_call_nothing(self):
        self.publish(haptic="MAIN_LOOP", mode="REAL_TIME")
        self.assertFalse(self.panel.buttons["reset"].isEnabled())
        self.assertFalse(self.panel.buttons["start"].isEnabled())
        before = self.stubs.count("/kuka/reset")
        self.panel.press("reset")  # as a shortcut would
        QTest.qWait(500)
        self.assertEqual(self.stubs.count("/kuka/reset"), before)
        self.assertIn("not available", self.panel.status.text())
        self.assertTrue(self.panel.buttons["stop"].isEnabled())  # Stop: always


if __name__ == "__main__":
    rostest.rosrun("omni", "station_panel", StationPanelTest)
