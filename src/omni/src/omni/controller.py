"""One haptic step: state machine, homing spring-damper or scene forces, clamped to the device.

Frame sigma7_base (m, m/s, N). ``step`` is what the 1 kHz loop calls between reading the device
and sending its force.
"""

import numpy as np

from omni.device import clamp_norm
from omni.effects import clamp_gain, homing_force
from omni.state_machine import HOMING, MAIN_LOOP, STOPPED, HapticStateMachine


class HapticController:
    """Scene (omni.scene.HapticScene) + homing gains, clamped to ``spec`` (DeviceSpec).

    ``homing_stiffness`` [N/m] and ``homing_damping`` [N s/m] (thesis 500 and 80; 80 exceeds the
    Sigma.7's 30 and is clamped: ``notes`` lists every clamp for the node to log).
    """

    def __init__(
        self,
        scene,
        spec,
        homing_stiffness=500.0,
        homing_damping=80.0,
        homing_target=(0.0, 0.0, 0.0),
        feedback=True,
    ):
        self.notes = []
        self.scene = scene
        self.spec = spec
        self.k_home = clamp_gain(
            "homing_stiffness", homing_stiffness, spec.max_stiffness, self.notes
        )
        self.b_home = clamp_gain("homing_damping", homing_damping, spec.max_damping, self.notes)
        self.home_target = np.asarray(homing_target, dtype=float).reshape(3)
        self.machine = HapticStateMachine()
        self.robot_home = False
        self.robot_halted = False  # the robot side is STOPPED or in EMERGENCY
        self.feedback = bool(feedback)
        self._pending_feedback = None
        self._start_requested = False
        scene.feedback_enabled = self.feedback
        scene.renderer.enabled = self.feedback
        self.force = np.zeros(3)

    def set_feedback(self, enabled):
        """Request prism/guide feedback on/off; applied by the haptic thread at the next step."""
        self._pending_feedback = bool(enabled)

    def request_start(self):
        """Ask for the main loop as button 1 would; '' when accepted, else why not.

        Applied by the haptic thread at its next step (the same press-to-start rule).
        """
        if self.machine.state != HOMING:
            return f"the haptic station is in {self.machine.name}, not HOMING"
        if not self.robot_home:
            return "the robot has not reported that it is at home yet (/kuka/at_home)"
        self._start_requested = True
        return ""

    def step(self, position, velocity, buttons):
        """Force (3,) [N] for the handle at ``position`` (3,) m with ``velocity`` (3,) m/s."""
        if self._pending_feedback is not None:
            self.feedback = self._pending_feedback
            self._pending_feedback = None
            self.scene.set_feedback(self.feedback, position)
        machine = self.machine
        start, self._start_requested = self._start_requested, False
        # any input starts: button 1, or a Sigma.7's gripper squeezed (input 2, fd_device)
        if machine.update(self.robot_home, any(buttons), self.robot_halted, start):
            self.scene.reset(position)
        if machine.state == MAIN_LOOP:
            force = self.scene.force(position, velocity)
        elif machine.state == STOPPED:
            force = np.zeros(3)
        else:
            force = homing_force(position, velocity, self.home_target, self.k_home, self.b_home)
        self.force = clamp_norm(force, self.spec.max_force)
        return self.force
