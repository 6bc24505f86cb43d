"""The robot-side state machine of kuka_test.py (thesis 6.1.4 algorithm, Appendix C), ROS-free.

Every motion goes through one guarded direct servo (docs/kuka.md has the diagram): the home
and calibration moves are jerk-limited joint trajectories (kuka.trajectory) streamed as servo
setpoints, because a KST PTP cannot be interrupted; teleoperation servos the IK of the latest
target. One thread (the loop) calls step(), which alone talks to the client; other threads
only post requests (set_target, stop, emergency, request_move) that step() takes:
- HOMING: a move runs (or, after a calibration move, holds at its goal);
- AT_HOME: home reached, servo on; a fresh target -> REAL_TIME;
- REAL_TIME: latest target -> rate-limited setpoint -> IK -> guard -> sendJointsPositions;
  no target for time_out -> a move home (HOMING) -> AT_HOME;
- STOPPED: /kuka/stop or a link fault (KstError): the setpoints stop at once, the last one is
  the measured joints (the robot halts where it is, not at the setpoint its servo lags
  behind), the servo is stopped and the robot holds; no motion until request_move;
- EMERGENCY: rule 4 (a forbidden target) or a failed safety check (GuardError): as STOPPED,
  and only an explicit reset (kuka_test's /kuka/reset) may request a move again.
Targets are tool-tip poses (4, 4) in iiwa_link_0 [m]; joints (7,) [rad]. Each target may carry
a stamp; on_command(q, stamp), when set, is called in the loop thread after every servo
command of teleoperation, with the stamp of the target that produced it.
"""

import enum
import math
import threading
import time

import numpy as np

from kuka.guard import CommandGuard, GuardError, check_joint_limits, check_step
from kuka.kst_client import KstError
from kuka.trajectory import JointTrajectory, TrajectoryError
from kuka.workspace import WorkspaceError

MAX_DT = 0.01  # a slower step is checked (and a move advanced) as if it took this long [s]
MEASURE_EVERY = 10  # read the joints every this many servo steps
IDLE_PERIOD = 0.01  # [s] between joint reads while no setpoint is streamed


class Mode(enum.IntEnum):
    """teleop_msgs/KukaState modes."""

    DISCONNECTED = 0
    HOMING = 1
    AT_HOME = 2
    REAL_TIME = 3
    STOPPED = 4
    EMERGENCY = 5


HALTED = (Mode.STOPPED, Mode.EMERGENCY)


class KukaController:
    """One robot (client) driven by the targets given to set_target()."""

    def __init__(self, client, teleop, w_task=(1, 1, 1, 1, 1, 1), clock=time.monotonic):
        self.client = client
        self.kinematics = teleop.kinematics
        self.model = teleop.model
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
        self.on_request = None  # callable() after a stop, emergency or move request is posted
        self._stop_request = self._emergency_request = self._move_request = None
        self.mode, self.reason = Mode.DISCONNECTED, ""
        self.commanded = self.measured = None
        self.target = None
        self.ik_iterations = 0
        self.loop_rate = 0.0
        self.servo_on = False
        self._q_ik = None
        self._setpoint = None  # tool-tip setpoint of the real-time loop (3,) [m]
        self._last_step = None
        self._steps = 0
        self._last_read = -np.inf
        self._move = None  # (JointTrajectory, elapsed [s], arrival mode, ticket) while moving
        self._tickets = 0
        self.move_ended = self.move_arrived = 0  # tickets of the last ended / arrived move

    # --- called from other threads -----------------------------------------------------------
    def set_target(self, T, stamp=None):
        """Latest target tool-tip pose (4, 4) in iiwa_link_0 [m]; stamp: passed to on_command.
        A target in a forbidden region (rule 4) is not kept: it raises EMERGENCY."""
        T = np.array(T, dtype=float)
        try:
            self.workspace.getConstrainedPosition(T[:3, 3])
        except WorkspaceError as e:
            self.emergency(f"target refused: {e}")
            return
        with self._lock:
            self._target = (T, self.clock(), stamp)

    def stop(self, reason="stop requested"):
        """Ask the loop to stop every motion at once and hold (STOPPED)."""
        with self._lock:
            self._stop_request = reason
        self._posted()

    def emergency(self, reason):
        """Ask the loop to stop every motion at once and hold in EMERGENCY."""
        with self._lock:
            self._emergency_request = reason
        self._posted()

    def request_move(self, q, reason, arrive=Mode.AT_HOME, leave_halt=False):
        """Ask for a guarded joint trajectory to q (7,) [rad] in mode HOMING with the reason,
        ending in mode `arrive` (AT_HOME, or HOMING to hold there, e.g. "calibrating").
        Returns a ticket for wait_move / run_move. In STOPPED or EMERGENCY the move is dropped
        (ended, not arrived) unless leave_halt: only kuka_test's /kuka/reset and /kuka/home,
        after their checks, leave a halt; the controller never does by itself."""
        check_joint_limits(self.model, q)
        with self._lock:
            self._tickets += 1
            q = np.array(q, dtype=float)
            self._move_request = (q, reason, arrive, self._tickets, leave_halt)
            ticket = self._tickets
        self._posted()
        return ticket

    def _posted(self):
        if self.on_request is not None:
            self.on_request()  # kuka_test: its loop looks at once (kuka.pacing)

    def request_home(self, reason, leave_halt=False):
        return self.request_move(self.home.joints, reason, Mode.AT_HOME, leave_halt)

    def wait_move(self, ticket, timeout=None, poll=0.01):
        """From another thread than the loop: True once move `ticket` arrived, False when it
        was interrupted (STOPPED / EMERGENCY) or the timeout [s] passed."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while self.move_ended < ticket:
            if deadline is not None and time.monotonic() > deadline:
                return False
            time.sleep(poll)
        return self.move_arrived >= ticket

    # --- the loop thread -------------------------------------------------------------------------
    def _set_mode(self, mode, reason=""):
        self.mode, self.reason = mode, reason

    def connect(self):
        """Connect and read the joints (raises KstError); mode HOMING "connected"."""
        self.client.connect()
        self.measured = np.asarray(self.client.getJointsPositions())
        self._set_mode(Mode.HOMING, "connected")

    def set_home(self, home):
        """Replace the home pose (kuka.home.HomePose), e.g. after the camera calibration."""
        self.home = home

    def run_move(self, ticket, servo_period=1e-3, timeout=120.0):
        """In the loop's own thread (no loop running): step until move `ticket` ends."""
        deadline = time.monotonic() + timeout
        while self.move_ended < ticket and time.monotonic() < deadline:
            self.step()
            time.sleep(servo_period)
        return self.move_arrived >= ticket

    def connect_and_home(self, reason="going home"):
        """connect() then the move home, in the calling thread (when no loop runs)."""
        self.connect()
        return self.run_move(self.request_home(reason))

    def step(self):
        """One iteration of the control loop; never raises a KstError (it becomes STOPPED),
        a GuardError or WorkspaceError (EMERGENCY)."""
        try:
            self._step()
        except KstError as e:
            self.fault(str(e))
        except (GuardError, WorkspaceError, TrajectoryError) as e:
            self._halt(Mode.EMERGENCY, str(e))

    def _take_requests(self):
        with self._lock:
            stop, self._stop_request = self._stop_request, None
            emergency, self._emergency_request = self._emergency_request, None
            move, self._move_request = self._move_request, None
            target = self._target
        if target is not None and self.clock() - target[1] > self.time_out:
            target = None
        return stop, emergency, move, target

    def _step(self):
        stop, emergency, move, target = self._take_requests()
        if emergency is not None:
            self._halt(Mode.EMERGENCY, emergency, move)
            return
        if stop is not None or (move is not None and self.mode in HALTED and not move[4]):
            if self.mode not in HALTED:
                self._halt(Mode.STOPPED, stop, move)
            elif move is not None:  # already halted: the move is dropped
                self.move_ended = max(self.move_ended, move[3])
            return
        if move is not None:
            self._begin_move(*move[:4])
        if self._move is not None:
            self._follow_move()
        elif self.mode == Mode.AT_HOME and target is not None:
            self._q_ik = self.commanded.copy()
            self._setpoint = self.kinematics.fkine(self.commanded)[:3, 3]
            self._last_step, self._steps = None, 0
            self._set_mode(Mode.REAL_TIME)
        elif self.mode == Mode.REAL_TIME:
            if target is None:
                self._begin_move(
                    self.home.joints,
                    f"no target for {self.time_out} s: back home",
                    Mode.AT_HOME,
                    None,
                )
                return
            self._servo(target[0], target[2])
        else:
            self._idle()

    def _idle(self):
        """No setpoint to stream: read the joints now and then (/joint_states), pause."""
        if self.client.connected and self.clock() - self._last_read >= IDLE_PERIOD:
            self.measured = np.asarray(self.client.getJointsPositions())
            self._last_read = self.clock()
        time.sleep(0.002)

    def _begin_move(self, q, reason, arrive, ticket):
        if not self.client.connected:
            self.client.connect()  # after a lost link; raises KstError when it cannot
        if not self.servo_on:
            self.measured = np.asarray(self.client.getJointsPositions())
            self.client.realTime_startDirectServoJoints()
            self.servo_on = True
            self.commanded = self.measured.copy()
        trajectory = JointTrajectory(
            self.commanded, q, self.model.velocity_limits, self.velocity_ptp
        )
        if self._move is not None and self._move[3] is not None:  # replaced: ended, not arrived
            self.move_ended = max(self.move_ended, self._move[3])
        self._move = (trajectory, 0.0, arrive, ticket)
        self._last_step, self._steps = None, 0
        with self._lock:
            self._target = None  # a target from before the move is stale
        self._set_mode(Mode.HOMING, reason)

    def _follow_move(self):
        """One setpoint of the running move, through the guard (joint limits, step size)."""
        trajectory, elapsed, arrive, ticket = self._move
        now = self.clock()
        dt = 0.0 if self._last_step is None else min(max(now - self._last_step, 1e-4), MAX_DT)
        self._last_step = now
        elapsed += dt  # a stalled loop slows the move down instead of making the setpoint jump
        q = trajectory.position(elapsed)
        check_joint_limits(self.model, q, 0.0)  # the start may lie inside the servo clearance
        check_step(self.model, q, self.commanded, max(dt, 1e-4))
        self._send(q)
        self.commanded = q
        if trajectory.finished(elapsed):
            self._move = None
            if ticket is not None:
                self.move_ended = self.move_arrived = max(self.move_arrived, ticket)
            self._set_mode(arrive, self.reason)
        else:
            self._move = (trajectory, elapsed, arrive, ticket)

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
        self._send(q)
        self.commanded, self._q_ik = q, result.q
        if self.on_command is not None:
            self.on_command(q, stamp)

    def _send(self, q):
        """One servo command; every MEASURE_EVERY-th also reads the joints, in the same
        exchange (jpJP_: one round trip instead of two, as iiwaPy3 offers)."""
        self._steps += 1
        if self._steps % MEASURE_EVERY == 0:
            self.measured = np.asarray(self.client.sendJointsPositionsGetActualJpos(q))
        else:
            self.client.sendJointsPositions(q)

    def _next_setpoint(self, T, dt):
        """The pose (4, 4) to solve for this step: the tool-tip setpoint moves towards the
        target T by at most max_tool_speed * dt and is constrained to the workspace again, so
        the tool stays inside along the way (the straight line between two points of the hollow
        sphere segment can leave it) and the IK's joint steps stay small (a joint-space
        interpolation to a far target bows out of the workspace)."""
        step = T[:3, 3] - self._setpoint
        distance = math.hypot(*step.tolist())
        limit = self.max_tool_speed * dt
        if distance > limit:
            step *= limit / distance
        self._setpoint = self.workspace.getConstrainedPosition(self._setpoint + step).position
        S = T.copy()
        S[:3, 3] = self._setpoint
        return S

    def _halt(self, mode, reason, pending_move=None):
        """No further setpoint; stop the servo (the robot halts at the last setpoint) when the
        link still works; hold in `mode` (STOPPED or EMERGENCY) with the reason."""
        if self.servo_on and self.client.connected:
            try:  # hold where it is (not at the setpoint it lags behind), then leave the servo
                self.measured = np.asarray(self.client.getJointsPositions())
                if self.model.within_limits(self.measured):
                    self.client.sendJointsPositions(self.measured)
                    self.commanded = self.measured.copy()
                self.client.realTime_stopDirectServoJoints()
            except KstError as e:
                reason += f" (and stopping the servo failed: {e})"
        self.servo_on = False
        for move in (self._move, pending_move):
            if move is not None and move[3] is not None:  # ended, not arrived
                self.move_ended = max(self.move_ended, move[3])
        self._move = None
        with self._lock:
            self._target = None
        if self.mode == Mode.EMERGENCY:  # keep the first cause; a link fault is appended
            if mode == Mode.EMERGENCY or reason in self.reason:
                return
            mode, reason = Mode.EMERGENCY, f"{self.reason}; then {reason}"
        self._set_mode(mode, reason)

    def fault(self, reason):
        """A link fault: halt in STOPPED with the reason (EMERGENCY stays EMERGENCY)."""
        self._halt(Mode.STOPPED, reason)

    def shutdown(self, timeout=60.0):
        """Move home through the servo when the robot was teleoperated or at home (thesis:
        "when the application is shutdown, the Kuka returns in home position"), never out of
        STOPPED or EMERGENCY; then stop the servo and close the connection."""
        try:
            if self.client.connected and self.mode in (Mode.HOMING, Mode.REAL_TIME, Mode.AT_HOME):
                ticket = self.request_home("shutting down")
                self.run_move(ticket, timeout=timeout)
            if self.servo_on and self.client.connected:
                self.client.realTime_stopDirectServoJoints()
                self.servo_on = False
        except KstError as e:
            self._set_mode(Mode.STOPPED, f"shutdown: {e}")
        finally:
            self.client.close()
            if self.mode not in HALTED:
                self._set_mode(Mode.DISCONNECTED, "shut down")
