"""Safety checks on every joint command before it is sent to the robot (kuka_test.py).

Each check is a small named function raising GuardError; CommandGuard.check runs them all.
Joints in rad, shape (7,); dt in s.
"""

import math

import numpy as np

#: Commands must stay this far inside every joint limit [rad].
SERVO_CLEARANCE = math.radians(2.0)


class GuardError(ValueError):
    """A joint command failed a safety check; nothing was sent."""


def check_converged(ik_result):
    if not ik_result.converged:
        raise GuardError(
            f"IK did not converge in {ik_result.iterations} iterations (position error "
            f"{ik_result.position_error:.2e} m, rotation error {ik_result.rotation_error:.2e} rad)"
        )


def check_joint_limits(model, q, clearance=SERVO_CLEARANCE):
    q = np.asarray(q, dtype=float)
    if q.shape != (7,) or not model.within_limits(q, clearance):
        limit = np.degrees(model.position_limits - clearance).round(1).tolist()
        raise GuardError(
            f"command {np.degrees(q).round(2).tolist()} deg outside +-{limit} deg "
            f"(joint limits less {math.degrees(clearance):.1f} deg)"
        )


def check_step(model, q, q_previous, dt):
    step = np.abs(np.asarray(q, dtype=float) - q_previous)
    allowed = model.velocity_limits * dt
    if not (step <= allowed + 1e-12).all():
        j = int(np.argmax(step / allowed))
        raise GuardError(
            f"joint {j + 1} would move {math.degrees(step[j]):.3f} deg in {dt * 1e3:.1f} ms, "
            f"above its velocity limit ({math.degrees(model.velocity_limits[j]):.0f} deg/s)"
        )


class CommandGuard:
    """All checks for one robot model; dt is the time budget of one real-time step [s]."""

    def __init__(self, model, clearance=SERVO_CLEARANCE):
        self.model = model
        self.clearance = clearance

    def limit_step(self, q_target, q_previous, dt, fraction=0.5):
        """q_target moved at most `fraction` of the velocity limits * dt from q_previous."""
        bound = self.model.velocity_limits * (fraction * dt)
        # ufuncs rather than np.clip, whose dispatch costs more than the arithmetic here
        return q_previous + np.minimum(np.maximum(np.subtract(q_target, q_previous), -bound), bound)

    def check(self, ik_result, q, q_previous, dt):
        """Raise GuardError unless q (7,) [rad] is safe to send after q_previous."""
        check_converged(ik_result)
        check_joint_limits(self.model, q, self.clearance)
        check_step(self.model, q, q_previous, dt)
        return q
