"""State machine, homing spring-damper, viscosity and feedback switching (thesis 6.2.1/6.2.3)."""

import numpy as np
import pytest
from conftest import CLEARANCE, Scene

from omni.controller import HapticController
from omni.device import SIGMA7, DeviceError
from omni.effects import GainError, ViscousSphere, clamp_gain, homing_force, viscous_force
from omni.sim_device import SimulatedSigma7
from omni.state_machine import HOMING, MAIN_LOOP, HapticStateMachine


def test_homing_force_pulls_back_towards_the_target():
    """Thesis 6.2.3 prints F = (x - x0) k - b v, which pushes away; the spring must pull back."""
    f = homing_force([0.01, -0.02, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], 500.0, 30.0)
    np.testing.assert_allclose(f, [-5.0, 10.0, 0.0])
    np.testing.assert_allclose(
        homing_force([0, 0, 0], [0.1, 0, 0], [0, 0, 0], 500.0, 30.0), [-3.0, 0, 0]
    )


def test_thesis_homing_damping_is_clamped_to_the_device():
    c = HapticController(Scene().scene, SIGMA7, homing_stiffness=500.0, homing_damping=80.0)
    assert c.k_home == 500.0
    assert c.b_home == SIGMA7.max_damping
    assert any("homing_damping" in n for n in c.notes)
    with pytest.raises(GainError, match="homing_stiffness"):
        HapticController(Scene().scene, SIGMA7, homing_stiffness=-1.0)


def test_clamp_gain_passes_values_within_the_limit():
    notes = []
    assert clamp_gain("k", 100.0, 4000.0, notes) == 100.0
    assert notes == []
    assert clamp_gain("prism_stiffness", 60000.0, 4000.0, notes) == 4000.0
    assert "prism_stiffness" in notes[0]


def test_viscous_force_is_minus_b_v_inside_the_sphere_only():
    np.testing.assert_allclose(viscous_force([0.1, -0.2, 0.3], 5.0), [-0.5, 1.0, -1.5])
    sphere = ViscousSphere([0, 0, 0], 0.05, 5.0)
    np.testing.assert_allclose(sphere.force([0.01, 0, 0], [0.1, 0, 0]), [-0.5, 0, 0])
    np.testing.assert_array_equal(sphere.force([0.06, 0, 0], [0.1, 0, 0]), 0.0)


def run(controller, device, steps, robot_home=False):
    peak = 0.0
    for _ in range(steps):
        controller.robot_home = robot_home
        f = controller.step(
            device.get_position(), device.get_linear_velocity(), device.get_buttons()
        )
        peak = max(peak, float(np.linalg.norm(f)))
        device.set_force_and_torque(f)
    return peak


def test_homing_pulls_the_released_handle_back_to_the_origin_and_settles():
    device = SimulatedSigma7(dt=0.001)
    device.reset([0.03, -0.02, 0.015])
    device.open()
    c = HapticController(Scene().scene, SIGMA7)
    peak = run(c, device, 2000)
    assert c.machine.state == HOMING
    assert np.linalg.norm(device.get_position()) < 1e-4
    assert np.linalg.norm(device.get_linear_velocity()) < 1e-3
    assert peak <= SIGMA7.max_force + 1e-9


def test_main_loop_needs_the_robot_home_and_then_a_press_of_button_1():
    m = HapticStateMachine()
    assert m.update(robot_home=False, button_1=True) is False  # pressed, robot not home
    assert m.update(robot_home=True, button_1=True) is False  # still the same press
    assert m.state == HOMING
    m.update(robot_home=True, button_1=False)
    assert m.update(robot_home=True, button_1=True) is True
    assert m.state == MAIN_LOOP
    m.update(robot_home=False, button_1=False)
    assert m.state == MAIN_LOOP  # the robot leaving home is teleoperation, not a fault


def test_a_halted_robot_takes_main_loop_back_to_homing():
    m = HapticStateMachine()
    m.update(True, False)
    m.update(True, True)
    assert m.state == MAIN_LOOP
    m.update(False, False, robot_halted=True)  # /kuka/state STOPPED or EMERGENCY
    assert m.state == HOMING
    m.update(True, False)
    assert m.state == HOMING  # back to MAIN_LOOP only by a new press of button 1
    assert m.update(True, True)
    assert m.state == MAIN_LOOP


def test_scene_forces_only_in_main_loop():
    world = Scene()
    device = SimulatedSigma7(dt=0.001)
    device.open()
    c = HapticController(world.scene, SIGMA7)
    # at the home pose the burr's shaft is in the guide's hole: the tip is held in its column
    side = world.A @ [1.0, 0.0, 0.0] / np.linalg.norm(world.A @ [1.0, 0.0, 0.0])
    device.reset(world.h([0.0, 0.0, 0.015]))
    device.set_hand_force(side * 5.0)  # the hand pushes sideways (work-area x)
    run(c, device, 300)
    x, v = device.get_position(), device.get_linear_velocity()
    np.testing.assert_allclose(c.step(x, v, [False]), homing_force(x, v, [0, 0, 0], 500.0, 30.0))
    device.set_buttons([True])
    run(c, device, 1, robot_home=False)
    run(c, device, 1, robot_home=True)
    assert c.machine.state == HOMING  # held since before the robot was home: not a press
    device.set_buttons(0)
    run(c, device, 1, robot_home=True)
    device.set_buttons(1)
    device.reset(world.h([0.0, 0.0, 0.015]))
    run(c, device, 300, robot_home=True)
    assert c.machine.state == MAIN_LOOP
    assert world.scene.renderer.contact_objects() == [1]  # the guide's column holds the tool
    # 5 N on a 4000 N/m wall: 1.25 mm on the handle, 1 mm in the work area, past the column
    assert world.w(device.get_position())[0] == pytest.approx(CLEARANCE + 0.001, abs=2e-4)


def test_feedback_off_removes_guide_and_prism_forces_and_keeps_viscosity():
    world = Scene()
    device = SimulatedSigma7(dt=0.001)
    device.open()
    c = HapticController(world.scene, SIGMA7)
    c.machine.state = MAIN_LOOP
    start = world.h([0.0, 0.0, 0.015])  # home: in the guide's column
    world.scene.reset(start)
    inside = world.h([CLEARANCE + 0.002, 0.0, 0.015])  # 2 mm into the column's wall
    side = world.A @ [1.0, 0.0, 0.0] / np.linalg.norm(world.A @ [1.0, 0.0, 0.0])
    f_on = c.step(inside, np.zeros(3), [False])
    assert f_on @ -side > 5.0
    c.set_feedback(False)
    f_off = c.step(inside, np.zeros(3), [False])
    np.testing.assert_array_equal(f_off, 0.0)
    v = np.array([0.1, 0.0, 0.0])
    np.testing.assert_allclose(c.step(inside, v, [False]), -5.0 * v)
    c.set_feedback(True)
    c.step(start, np.zeros(3), [False])
    assert c.step(inside, np.zeros(3), [False]) @ -side > 5.0


def test_simulated_device_stays_in_its_workspace_and_clamps_force():
    device = SimulatedSigma7(dt=0.001)
    device.open()
    device.set_hand_position([0.5, 0.0, 0.0])
    for _ in range(3000):
        device.set_force_and_torque([100.0, 0.0, 0.0])
    assert np.linalg.norm(device.get_position()) == pytest.approx(SIGMA7.workspace_radius)
    assert np.linalg.norm(device.last_force) == pytest.approx(SIGMA7.max_force)


def test_simulated_hand_impedance_holds_the_handle_at_the_hand():
    device = SimulatedSigma7(dt=0.001)
    device.open()
    device.set_hand_position([0.01, 0.02, -0.01])
    for _ in range(3000):
        device.set_force_and_torque(np.zeros(3))
    np.testing.assert_allclose(device.get_position(), [0.01, 0.02, -0.01], atol=1e-5)
    device.set_hand_position(None)
    device.set_buttons(0b1)
    assert device.get_buttons() == [True]


def test_simulated_device_refuses_bad_parameters_and_use_before_open():
    with pytest.raises(DeviceError, match="mass"):
        SimulatedSigma7(mass=0.0)
    with pytest.raises(DeviceError, match="open"):
        SimulatedSigma7().set_force_and_torque(np.zeros(3))


def test_a_software_start_is_a_press_of_button_1_and_only_from_homing_with_the_robot_home():
    c = HapticController(Scene().scene, SIGMA7)
    x = v = np.zeros(3)
    assert "at home" in c.request_start()  # robot not home: refused, nothing pending
    c.robot_home = True
    c.step(x, v, [True])  # button 1 held since start-up: not a press
    assert c.machine.state == HOMING
    assert c.request_start() == ""
    c.step(x, v, [True])  # the held button does not matter: the request is the press
    assert c.machine.state == MAIN_LOOP
    assert "MAIN_LOOP" in c.request_start()


def test_a_start_request_is_used_once():
    c = HapticController(Scene().scene, SIGMA7)
    c.robot_home = True
    assert c.request_start() == ""
    c.machine.state = HOMING
    c.step(np.zeros(3), np.zeros(3), [False])
    c.machine.state = HOMING  # e.g. a later HOMING: the old request must not start it again
    c.step(np.zeros(3), np.zeros(3), [False])
    assert c.machine.state == HOMING


def test_the_gripper_input_starts_like_button_1():
    c = HapticController(Scene().scene, SIGMA7)
    c.robot_home = True
    c.step(np.zeros(3), np.zeros(3), [False, False])
    c.step(np.zeros(3), np.zeros(3), [False, True])  # Sigma.7 gripper squeezed (input 2)
    assert c.machine.state == MAIN_LOOP
