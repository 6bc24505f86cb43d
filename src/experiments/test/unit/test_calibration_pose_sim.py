"""The lockstep engine's camera calibration sees the scene from where the ROS system's camera
is: the robot stopped at kuka_test's PTP target as the KST protocol sends it (1e-4 rad), and
the detection noise drawn from the trial's own stream, as sim_camera_error.py's ~seed."""

import numpy as np
import pytest

from experiments import calibration_sim
from experiments.calibration_sim import SimWorldModel, camera_error_seed, draw_trial_world
from kuka.calibration_pose import (
    calibration_joints,
    camera_pose,
    load_calibration_position,
    load_camera_in_flange,
)
from kuka.config import CONFIG_FILE, load_config
from kuka.setup_ros import setupROS


class RenderedError(Exception):
    pass


def test_the_camera_is_rendered_at_the_joints_as_the_protocol_sends_them(monkeypatch):
    teleop = setupROS(load_config(str(CONFIG_FILE)))
    world = SimWorldModel(world=draw_trial_world(1000))
    seen = {}

    def render(scene, T_cam, intrinsics, blur_sigma=0.0):
        seen["T_cam"] = T_cam
        raise RenderedError

    monkeypatch.setattr(calibration_sim, "render_rgb", render)
    with pytest.raises(RenderedError):
        world.calibrate("camera", teleop, rng=np.random.default_rng(0))
    q = calibration_joints(teleop, load_calibration_position())
    assert np.abs(q - np.round(q, 4)).max() > 1e-6  # the IK's joints are not on the grid
    sent = camera_pose(teleop, np.round(q, 4), load_camera_in_flange()) @ world.world.T_mount_error
    np.testing.assert_allclose(seen["T_cam"], sent, atol=1e-12)


def test_the_detection_noise_has_its_own_stream_per_trial():
    a = np.random.default_rng(camera_error_seed(1000)).normal(size=3)
    b = np.random.default_rng(camera_error_seed(1001)).normal(size=3)
    assert camera_error_seed(1000) == [1000, 3]  # what trial.launch gives sim_camera_error
    assert not np.allclose(a, b)
    assert not np.allclose(a, np.random.default_rng(1000).normal(size=3))  # not the operator's
