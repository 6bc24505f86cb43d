"""The robot-side state machine of kuka_test.py (thesis 6.1.4 algorithm, Appendix C), ROS-free.

connect_and_home() connects and moves PTP to the home pose (or: connect(), move_ptp() to a
calibration pose, set_home() with the measured workspace centre's home, go_home()); then a loop
thread calls step():
AT_HOME waits for a fresh target; REAL_TIME sends, each step, latest target -> IK (warm
started from the last solution) -> safety checks -> sendJointsPositions; no target for
time_out -> stop the servo, PTP home, AT_HOME again. A KstError or a failed check stops the
servo (when the connection still works) and holds in STOPPED with the reason; stop() does the
same on request. shutdown() stops the servo, goes home and closes.
The client is a kuka.kst_client.KstClient (or anything with its methods); targets are tool-tip
poses (4, 4) in iiwa_link_0 [m]; joints (7,) [rad]. Each target may carry a stamp (e.g. the
haptic sample's); on_command(q, stamp), when set, is called in the loop thread after every
servo command sent, with the stamp of the target that produced it (end-to-end latency).
"""

import enum
import threading
import time

import numpy as np

from kuka.guard import CommandGuard, GuardError
from kuka.kst_client import KstConnectionError, KstError
from kuka.workspace import WorkspaceError

MAX_DT = 0.01  # a slower step is checked as if it took this long [s]
MEASURE_EVERY = 10  # read the joints every this many servo steps


class Mode(enum.IntEnum):
    """teleop_msgs/KukaState modes."""

    DISCONNECTED = 0
    HOMING = 1
    AT_HOME = 2
    REAL_TIME = 3
    STOPPED = 4
    EMERGENCY = 5


class KukaController:
    """One robot (client) driven by the targets given to set_target()."""

    def __init__(self, client, teleop, w_task=(1, 1, 1, 1, 1, 1), clock=time.monotonic):
        self.client = client
        self.kinematics = teleop.kinematics
        self.home = teleop.home
        self.velocity_ptp = teleop.config.velocity_ptp
        self.time_out = teleop.config.time_out
        self.max_tool_speed = teleop.config.max_tool_speed
        self.workspace = teleop.workspace
        self.guard = CommandGuard(teleop.model)
        self.w_task = w_task
        self.clock = clock
        self._lock = threading.Lock()
        self._target = None  # (T, arrival time, stamp)
        self.on_command = None  # callable(q (7,), stamp) after each servo command
        self._stop_request = None
        self.mode, self.reason = Mode.DISCONNECTED, ""
        self.commanded = self.measured = None
        self.target = None
        self.ik_iterations = 0
        self.loop_rate = 0.0
        self._q_ik = None
        self._setpoint = None  # tool-tip setpoint of the real-time loop (3,) [m]
        self._last_step = None
        self._steps = 0

    # --- called from other threads -----------------------------------------------------------
    def set_target(self, T, stamp=None):
        """Latest target tool-tip pose (4, 4) in iiwa_link_0 [m]; stamp: passed to on_command."""
        with self._lock:
            self._target = (np.array(T, dtype=float), self.clock(), stamp)

    def stop(self, reason="stop requested"):
        """Ask the loop thread to stop the servo and hold (STOPPED)."""
        with self._lock:
            self._stop_request = reason

    # --- the loop thread -------------------------------------------------------------------------
    def _set_mode(self, mode, reason=""):
        self.mode, self.reason = mode, reason

    def connect_and_home(self):
        """Connect, then PTP to the home joints at velocity_ptp (raises KstError)."""
        self.connect()
        self.go_home()

    def connect(self):
        """Connect and read the joints (raises KstError)."""
        self.client.connect()
        self.measured = np.asarray(self.client.getJointsPositions())

    def set_home(self, home):
        """Replace the home pose (kuka.home.HomePose), e.g. after the camera calibration.
        Only before the loop thread runs."""
        self.home = home

    def move_ptp(self, q, reason):
        """PTP to joints q (7,) [rad] at velocity_ptp in mode HOMING with the reason (e.g.
        "calibrating"); the mode stays HOMING until go_home(). Raises KstError."""
        self._set_mode(Mode.HOMING, reason)
        self.client.movePTPJointSpace(q, self.velocity_ptp)
        self.measured = np.asarray(self.client.getJointsPositions())

    def go_home(self, reason=""):
        self.move_ptp(self.home.joints, reason)
        with self._lock:
            self._target = None  # a target from before homing is stale
        self._set_mode(Mode.AT_HOME, reason)

    def step(self):
        """One iteration of the control loop; never raises a KstError (it becomes STOPPED)."""
        try:
            self._step()
        except (KstError, GuardError, WorkspaceError) as e:
            self.fault(str(e))

    def _fresh_target(self):
        with self._lock:
            stop, self._stop_request = self._stop_request, None
            target = self._target
        if target is not None and self.clock() - target[1] > self.time_out:
            target = None
        return stop, target

    def _step(self):
        stop, target = self._fresh_target()
        if stop is not None and self.mode in (Mode.AT_HOME, Mode.REAL_TIME):
            self._halt(stop)
            return
        if self.mode == Mode.AT_HOME:
            self.measured = np.asarray(self.client.getJointsPositions())
            if target is not None:
                self.client.realTime_startDirectServoJoints()
                self.commanded = self._q_ik = self.measured.copy()
                self._setpoint = self.kinematics.fkine(self.measured)[:3, 3]
                self._last_step, self._steps = None, 0
                self._set_mode(Mode.REAL_TIME)
            else:
                time.sleep(0.01)
        elif self.mode == Mode.REAL_TIME:
            if target is None:
                self.client.realTime_stopDirectServoJoints()
                self.go_home(f"no target for {self.time_out} s: back home")
                return
            self._servo(target[0], target[2])
        else:
            time.sleep(0.01)

    def _servo(self, T, stamp=None):
        now = self.clock()
        dt = MAX_DT if self._last_step is None else min(max(now - self._last_step, 1e-4), MAX_DT)
        if self._last_step is not None:
            self.loop_rate = 0.95 * self.loop_rate + 0.05 / max(now - self._last_step, 1e-6)
        self._last_step = now
        self.target = T
        result = self.kinematics.ikine(self._next_setpoint(T, dt), self._q_ik, self.w_task)
        self.ik_iterations = result.iterations
        q = self.guard.limit_step(result.q, self.commanded, dt)
        self.guard.check(result, q, self.commanded, dt)
        self.client.sendJointsPositions(q)
        self.commanded, self._q_ik = q, result.q
        if self.on_command is not None:
            self.on_command(q, stamp)
        self._steps += 1
        if self._steps % MEASURE_EVERY == 0:
            self.measured = np.asarray(self.client.getJointsPositions())

    def _next_setpoint(self, T, dt):
        """The pose (4, 4) to solve for this step: the tool-tip setpoint moves towards the
        target T by at most max_tool_speed * dt and is constrained to the workspace again, so
        the tool stays inside along the way (the straight line between two points of the hollow
        sphere segment can leave it) and the IK's joint steps stay small (a joint-space
        interpolation to a far target bows out of the workspace)."""
        step = T[:3, 3] - self._setpoint
        distance = np.linalg.norm(step)
        limit = self.max_tool_speed * dt
        if distance > limit:
            step *= limit / distance
        self._setpoint = self.workspace.getConstrainedPosition(self._setpoint + step).position
        S = T.copy()
        S[:3, 3] = self._setpoint
        return S

    def _halt(self, reason):
        if self.mode == Mode.REAL_TIME:
            self.client.realTime_stopDirectServoJoints()
        self._set_mode(Mode.STOPPED, reason)

    def fault(self, reason):
        """Stop the servo if the connection still works; hold in STOPPED with the reason."""
        if self.mode == Mode.REAL_TIME and self.client.connected:
            try:
                self.client.realTime_stopDirectServoJoints()
            except KstError as e:
                reason += f" (and stopping the servo failed: {e})"
        self._set_mode(Mode.STOPPED, reason)

    def shutdown(self):
        """Stop the servo, PTP home (when the robot still answers), close the connection."""
        try:
            if self.client.connected and self.mode == Mode.REAL_TIME:
                self.client.realTime_stopDirectServoJoints()
            if self.client.connected and self.mode in (Mode.REAL_TIME, Mode.AT_HOME):
                self.go_home("shutting down")
        except (KstError, KstConnectionError) as e:
            self._set_mode(Mode.STOPPED, f"shutdown: {e}")
        finally:
            self.client.close()
            if self.mode != Mode.STOPPED:
                self._set_mode(Mode.DISCONNECTED, "shut down")
