"""Registration with the robot's work area (one mapping with listener.py), and the loop thread."""

import numpy as np
import pytest
from conftest import CENTER_LINE, SCALING, WS_CENTER, Scene

from omni.controller import HapticController
from omni.device import SIGMA7, DeviceError
from omni.haptic_loop import HapticLoop
from omni.scene import work_area_rotation
from omni.sim_device import SimulatedSigma7
from omni.state_machine import STOPPED


def test_the_hole_on_the_handle_maps_onto_the_workspace_centre():
    world = Scene()
    hole_h = world.h([0.0, 0.0, 0.0])
    np.testing.assert_allclose(world.mapping.haptic_to_robot(hole_h), WS_CENTER, atol=1e-12)
    # the handle origin is the home pose: 15 mm above the hole, i.e. 15 / 0.8 mm on the handle
    np.testing.assert_allclose(
        world.mapping.haptic_to_robot(np.zeros(3)), WS_CENTER + np.array([0, 0, 0.015]), atol=1e-12
    )
    assert np.linalg.norm(hole_h) == pytest.approx(0.015 / SCALING)


def test_every_scene_point_agrees_with_the_mapping():
    world = Scene()
    R_W = work_area_rotation(CENTER_LINE)
    rng = np.random.default_rng(0)
    for p_W in rng.uniform(-0.05, 0.05, (20, 3)):
        expected = world.mapping.robot_to_haptic(WS_CENTER + R_W @ p_W)
        np.testing.assert_allclose(world.h(p_W), expected, atol=1e-12)
    vertex_h = world.scene.meshes[0].vertices[5]
    np.testing.assert_allclose(
        world.mapping.haptic_to_robot(vertex_h),
        WS_CENTER + R_W @ world.prism.vertices[5],
        atol=1e-12,
    )


class FailingDevice(SimulatedSigma7):
    def get_position(self):
        raise DeviceError("USB link lost")


def test_a_device_fault_stops_the_loop_with_zero_force_and_the_reason():
    device = FailingDevice()
    device.open()
    controller = HapticController(Scene().scene, SIGMA7)
    loop = HapticLoop(device, controller)
    loop.start()
    loop._thread.join(10.0)
    assert loop.stopped
    assert "USB link lost" in str(loop.error)
    assert controller.machine.state == STOPPED
    np.testing.assert_array_equal(device.last_force, 0.0)


def test_stop_ends_the_thread_and_zeroes_the_force():
    device = SimulatedSigma7()
    device.reset([0.02, 0.0, 0.0])
    device.open()
    samples = []
    loop = HapticLoop(device, HapticController(Scene().scene, SIGMA7), on_step=samples.append)
    loop.start()
    while len(samples) < 20:
        loop._thread.join(0.01)
    loop.stop(5.0)
    assert loop.stopped and loop.error is None
    assert samples[0].force[0] < 0.0  # homing pulls the handle back towards the origin
    np.testing.assert_array_equal(device.last_force, 0.0)
    assert loop.stats.snapshot()["steps"] >= 19


def test_bad_rate_is_named():
    with pytest.raises(ValueError, match="haptic rate = 50"):
        HapticLoop(SimulatedSigma7(), None, rate=50.0)
