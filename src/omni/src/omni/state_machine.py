"""The omni_node state machine of thesis 6.2.1 / 6.2.3.

HOMING: the spring-damper holds the handle at the origin while the robot goes home.
MAIN_LOOP: entered when the robot has reported home and the user then presses button 1 (a
press, i.e. a released -> pressed edge, so a button held since before the robot arrived does
not start teleoperation by itself); scene forces are rendered only here.
STOPPED: the loop ended or the device failed; no force is rendered. Values match
teleop_msgs/HapticState. MAIN_LOOP returns to HOMING when the robot side halts (STOPPED or
EMERGENCY on /kuka/state): the handle is held at the origin again, a valid target, which is
what kuka_test's /kuka/reset waits for.
"""

HOMING, MAIN_LOOP, STOPPED = 0, 1, 2
STATE_NAMES = {HOMING: "HOMING", MAIN_LOOP: "MAIN_LOOP", STOPPED: "STOPPED"}


class HapticStateMachine:
    """Tracks the state; ``update`` is called once per haptic step."""

    def __init__(self):
        self.state = HOMING
        self._button_was_pressed = True  # a button held at start-up is not a press
        self.robot_home = False

    @property
    def name(self):
        return STATE_NAMES[self.state]

    def update(self, robot_home, button_1, robot_halted=False, start_request=False):
        """Advance with the robot-home flag and button 1; return True on entering MAIN_LOOP.

        ``robot_halted`` (the robot side STOPPED or in EMERGENCY) takes MAIN_LOOP back to
        HOMING. ``start_request``: a software start (the panel's Start, the keyboard,
        /omni/start), which counts as a press of button 1.
        """
        self.robot_home = bool(robot_home)
        pressed = (bool(button_1) and not self._button_was_pressed) or bool(start_request)
        self._button_was_pressed = bool(button_1)
        if robot_halted and self.state == MAIN_LOOP:
            self.state = HOMING
            return False
        if self.state == HOMING and self.robot_home and pressed:
            self.state = MAIN_LOOP
            return True
        return False

    def stop(self):
        self.state = STOPPED
