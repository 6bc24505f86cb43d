"""The simulated iiwa in simulated time: the KST client's methods on an in-process robot.

:class:`LockstepIiwa` offers what kuka.controller.KukaController calls on a
kuka.kst_client.KstClient (connect, getJointsPositions, movePTPJointSpace,
realTime_start/stopDirectServoJoints, sendJointsPositions, close), so the lockstep engine runs
the real controller (setpoint limiter, IK, command guard) against the same robot the KST server
simulates. The robot advances only when the engine calls :meth:`LockstepIiwa.advance` (one
server cycle of ``dt``).

ADAPTER (until kuka exposes the KST server's servo law as a pure function, issue 12): the law
below restates kuka.sim_iiwa.SimIiwaServer's servo mode: each accepted `jp` sets the
destination to the command clamped to +-servo_step_limit (0.07 rad, the real server's) around
the current joints, and every cycle the joints move towards it at most at the model's maximum
joint velocities. Replace :func:`servo_cycle` by the kuka function when it lands.
"""

import numpy as np

from kuka.kst_client import KstProtocolError, check_joints

SERVO_STEP_LIMIT = 0.07  # rad, the KST server's limit per servo command (docs/kst.md)


def servo_cycle(model, q, destination, dt):
    """Joints (7,) [rad] after one server cycle of dt [s] towards ``destination`` (ADAPTER)."""
    step = model.velocity_limits * dt
    return q + np.clip(destination - q, -step, step)


class LockstepIiwa:
    """One simulated robot at joints ``q0`` (7,) [rad]; ``model``: kuka.robot_model.RobotModel."""

    def __init__(self, model, q0, servo_step_limit=SERVO_STEP_LIMIT):
        self.model = model
        self.q = np.asarray(q0, dtype=float).copy()
        self.destination = self.q.copy()
        self.servo_step_limit = float(servo_step_limit)
        self.mode = "idle"
        self.connected = False
        self.commands = 0

    # --- the KstClient interface ---------------------------------------------------------------
    def connect(self):
        self.connected = True

    def close(self):
        self.connected = False

    def getJointsPositions(self):
        return self.q.copy()

    def movePTPJointSpace(self, jpos, relVel):
        """A PTP completes at once in simulated time (the trial starts at home)."""
        q = check_joints(jpos, position_limits=self.model.position_limits)
        if self.mode != "idle":
            raise KstProtocolError(f"movePTPJointSpace in mode {self.mode}: nak")
        self.q = np.asarray(q, dtype=float).copy()
        self.destination = self.q.copy()

    def realTime_startDirectServoJoints(self):
        self.mode, self.destination = "servo", self.q.copy()

    def realTime_stopDirectServoJoints(self):
        self.mode, self.destination = "idle", self.q.copy()

    def sendJointsPositions(self, jpos):
        q = check_joints(jpos, position_limits=self.model.position_limits)
        if self.mode != "servo":
            raise KstProtocolError("sendJointsPositions outside servo mode: nak")
        lim = self.servo_step_limit
        received = np.round(np.asarray(q, dtype=float), 4)  # the protocol's 1e-4 rad
        self.destination = np.clip(received, self.q - lim, self.q + lim)
        self.commands += 1

    # --- the engine's clock --------------------------------------------------------------------
    def advance(self, dt):
        """One server cycle of dt [s]."""
        if self.mode == "servo":
            self.q = servo_cycle(self.model, self.q, self.destination, dt)
