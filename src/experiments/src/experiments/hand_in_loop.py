"""The operator's hand on the haptic station, in one process: the model check of the operator.

SimulatedOperator -> hand impedance (omni.sim_device.SimulatedSigma7) -> haptic rendering
(omni.controller.HapticController with the registered scene, in MAIN_LOOP) at 1 kHz in
simulated time, with an ideal robot: the tool tip is the handle mapped through
kuka.mapping (what listener.py commands), so the operator sees exactly where the handle put the
tool. No material, IK or servo (the experiment's engines add those); this isolates what the
operator and the rendered forces do. Frames: iiwa_link_0 (tool tip), sigma7_base (handle), m.
"""

from dataclasses import dataclass

import numpy as np

from omni.controller import HapticController
from omni.device import SIGMA7
from omni.sim_device import SimulatedSigma7
from omni.state_machine import MAIN_LOOP

DT = 0.001  # s, the haptic loop's period


@dataclass
class HandRun:
    """One run: samples every ``every`` steps. t (N,), intended (N, 3) the operator's target,
    seen (N, 3) the tool tip it was shown, force (N, 3) [N] rendered; deepest (3,) tool tip."""

    t: np.ndarray
    intended: np.ndarray
    seen: np.ndarray
    force: np.ndarray
    deepest: np.ndarray
    below: np.ndarray  # (M, 3) every tool tip below the block top (the burr in the material)


def run_hand(operator, scene, mapping, feedback, seen_override=None, hand=None, every=1):
    """Run ``operator`` to DONE against ``scene`` (omni HapticScene registered with
    ``mapping``). ``seen_override`` (N, 3): show the operator these tool tips instead of the
    real ones (same step count; for the feedback on/off identity check). ``hand``: a dict of
    SimulatedSigma7 keyword arguments (hand_stiffness, hand_damping, mass, friction)."""
    device = SimulatedSigma7(dt=DT, **(hand or {}))
    device.open()
    controller = HapticController(scene, SIGMA7, feedback=feedback)
    controller.machine.state = MAIN_LOOP
    device.reset(mapping.robot_to_haptic(mapping.anchor))
    scene.reset(device.get_position())
    top = operator.hole[2]
    steps = int(np.ceil((operator.duration + 0.5) / DT))
    t_out, intended, seen_out, forces, below = [], [], [], [], []
    deepest = mapping.anchor
    for k in range(steps):
        t = k * DT
        tip = mapping.haptic_to_robot(device.get_position())
        seen = tip if seen_override is None else seen_override[k]
        target = operator.target(t, seen)
        device.set_hand_position(mapping.robot_to_haptic(target))
        force = controller.step(device.get_position(), device.get_linear_velocity(), [False])
        device.set_force_and_torque(force)
        if tip[2] < deepest[2]:
            deepest = tip
        if tip[2] < top:
            below.append(tip)
        if k % every == 0 or seen_override is not None:
            t_out.append(t)
            intended.append(target)
            seen_out.append(tip)
            forces.append(np.asarray(force, dtype=float))
    return HandRun(
        np.array(t_out),
        np.array(intended),
        np.array(seen_out),
        np.array(forces),
        deepest,
        np.array(below).reshape(-1, 3),
    )
