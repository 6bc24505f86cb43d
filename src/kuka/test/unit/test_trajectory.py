"""Jerk-limited joint trajectories: they replace the KST PTP of the home and calibration moves."""

import numpy as np
import pytest

from kuka.robot_model import load_robot_model
from kuka.trajectory import (
    MAX_ACCELERATION,
    MAX_JERK,
    MIN_DURATION,
    JointTrajectory,
    TrajectoryError,
)

MODEL = load_robot_model()
START = np.radians([0.0, 30.0, 0.0, -60.0, 0.0, 60.0, 0.0])
GOAL = np.radians([-20.0, 45.0, 10.0, -90.0, 5.0, 45.0, 30.0])


def sampled(trajectory, n=4001):
    t = np.linspace(0.0, trajectory.duration, n)
    q = np.array([trajectory.position(ti) for ti in t])
    return t, q


@pytest.mark.parametrize("rel_vel", [0.2, 1.0])
def test_all_joints_start_and_arrive_together_within_the_limits(rel_vel):
    trajectory = JointTrajectory(START, GOAL, MODEL.velocity_limits, rel_vel)
    t, q = sampled(trajectory)
    np.testing.assert_allclose(q[0], START, atol=1e-12)
    np.testing.assert_allclose(q[-1], GOAL, atol=1e-12)
    np.testing.assert_allclose(trajectory.position(trajectory.duration + 5.0), GOAL)
    dt = t[1] - t[0]
    velocity = np.diff(q, axis=0) / dt
    acceleration = np.diff(velocity, axis=0) / dt
    jerk = np.diff(acceleration, axis=0) / dt
    assert np.all(np.abs(velocity) <= rel_vel * MODEL.velocity_limits * (1 + 1e-3))
    assert np.max(np.abs(acceleration)) <= MAX_ACCELERATION * (1 + 1e-2)
    assert np.max(np.abs(jerk)) <= MAX_JERK * (1 + 1e-2)
    # no overshoot: each joint moves monotonically from start to goal
    assert np.all(np.diff(q, axis=0) * np.sign(GOAL - START) >= -1e-12)


def test_velocity_is_zero_at_both_ends_and_the_analytic_derivative():
    trajectory = JointTrajectory(START, GOAL, MODEL.velocity_limits, 0.5)
    np.testing.assert_allclose(trajectory.velocity(0.0), 0.0, atol=1e-12)
    np.testing.assert_allclose(trajectory.velocity(trajectory.duration), 0.0, atol=1e-12)
    t, h = 0.37 * trajectory.duration, 1e-6
    numeric = (trajectory.position(t + h) - trajectory.position(t - h)) / (2 * h)
    np.testing.assert_allclose(trajectory.velocity(t), numeric, atol=1e-6)


def test_a_slower_move_takes_longer_and_a_null_move_the_minimum():
    slow = JointTrajectory(START, GOAL, MODEL.velocity_limits, 0.1)
    fast = JointTrajectory(START, GOAL, MODEL.velocity_limits, 1.0)
    assert slow.duration > fast.duration
    assert JointTrajectory(START, START, MODEL.velocity_limits, 1.0).duration == MIN_DURATION


@pytest.mark.parametrize(
    "start, goal, rel_vel",
    [(START[:6], GOAL, 0.5), (START, GOAL * np.nan, 0.5), (START, GOAL, 0.0), (START, GOAL, 1.5)],
)
def test_bad_inputs_are_refused(start, goal, rel_vel):
    with pytest.raises(TrajectoryError):
        JointTrajectory(start, goal, MODEL.velocity_limits, rel_vel)
