"""A simulated operator: the hand motion of a person drilling the target hole (thesis 7.1).

The operator plans in the robot's work area (iiwa_link_0, metres), where the task is defined,
and hands the simulated Sigma.7 a hand position in sigma7_base through the same mapping
listener.py uses. The hand holds the handle through an impedance, so the operator feels and
yields to the rendered forces: with haptic feedback the guide corrects the operator's aiming
error, without it the error stays in the hole.

Phases, as a person performs the task: MOVE_AWAY (lift off the home pose to a start point
beside the hole), APPROACH (over the hole, with an aiming error), DESCEND (into the guide and
the hole), DRILL (down to depth, slowly), WITHDRAW (back up to the start point), DONE.
"""

from dataclasses import dataclass

import numpy as np

PHASES = ("MOVE_AWAY", "APPROACH", "DESCEND", "DRILL", "WITHDRAW", "DONE")


class OperatorError(ValueError):
    """An operator parameter outside its allowed range."""


@dataclass(frozen=True)
class OperatorParams:
    """Task geometry and behaviour; lengths in m (robot frame), speeds in m/s, time in s."""

    approach_height: float = 0.035  # start point above the hole top
    side_offset: float = 0.012  # start point beside the hole axis, along the tool y axis
    aim_error: float = 0.0015  # lateral aiming error of the descent, along the tool x axis
    depth: float = 0.008  # drilling depth below the hole top
    speed: float = 0.010  # travel speed
    drill_speed: float = 0.002  # feed rate while drilling
    dwell: float = 0.5  # pause at the bottom and before the descent
    tremor_amplitude: float = 0.0002  # physiological tremor, per axis
    tremor_frequency: float = 9.0  # [Hz]
    seed: int = 0

    def validate(self):
        ranges = {
            "approach_height": (0.0, 0.1),
            "side_offset": (0.0, 0.05),
            "aim_error": (0.0, 0.01),
            "depth": (0.0, 0.05),
            "speed": (1e-4, 0.1),
            "drill_speed": (1e-4, 0.05),
            "dwell": (0.0, 10.0),
            "tremor_amplitude": (0.0, 0.002),
            "tremor_frequency": (0.0, 30.0),
        }
        for key, (low, high) in ranges.items():
            value = getattr(self, key)
            if not (np.isfinite(value) and low <= value <= high):
                raise OperatorError(f"{key} = {value}: allowed range [{low}, {high}]")
        return self


class SimulatedOperator:
    """Time -> hand target. `hole_top` (3,) is the target hole's entry in iiwa_link_0 [m];
    `start` (3,) the tool tip where the task begins (the home pose); `tool_rotation` (3, 3) the
    tool axes in the base frame (kuka.mapping.HapticToToolMapping.tool_rotation)."""

    def __init__(self, hole_top, start, tool_rotation, params=None):
        self.params = (params or OperatorParams()).validate()
        p = self.params
        hole_top = np.asarray(hole_top, dtype=float)
        x_tool, y_tool = np.asarray(tool_rotation)[:, 0], np.asarray(tool_rotation)[:, 1]
        up = np.array([0.0, 0.0, 1.0])
        aim = hole_top + p.aim_error * x_tool
        beside = hole_top + p.approach_height * up + p.side_offset * y_tool
        above = aim + p.approach_height * up
        bottom = aim - p.depth * up
        # (phase, target, speed or None for a dwell of `dwell` seconds at the target)
        legs = [
            ("MOVE_AWAY", beside, p.speed),
            ("APPROACH", above, p.speed),
            ("APPROACH", above, None),
            ("DESCEND", aim, p.speed),
            ("DRILL", bottom, p.drill_speed),
            ("DRILL", bottom, None),
            ("WITHDRAW", above, p.drill_speed),
            ("WITHDRAW", beside, p.speed),
        ]
        self._legs = []
        t, here = 0.0, np.asarray(start, dtype=float)
        for phase, target, speed in legs:
            duration = p.dwell if speed is None else np.linalg.norm(target - here) / speed
            self._legs.append((phase, t, t + duration, here, target))
            t, here = t + duration, target
        self.duration = t
        self.bottom = bottom
        rng = np.random.default_rng(p.seed)
        self._tremor_phase = rng.uniform(0.0, 2.0 * np.pi, 3)

    def phase(self, t):
        """Name of the phase at time t [s] since the task started."""
        for phase, t0, t1, _, _ in self._legs:
            if t < t1 or (t1 == t0 and t <= t1):
                return phase if t >= t0 else self._legs[0][0]
        return "DONE"

    def target(self, t):
        """Hand target (3,) in iiwa_link_0 [m] at time t [s], tremor included."""
        position = self._legs[-1][4]
        for _, t0, t1, a, b in self._legs:
            if t < t1:
                s = 0.0 if t1 <= t0 else np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
                position = a + s * (b - a)
                break
        p = self.params
        tremor = p.tremor_amplitude * np.sin(
            2 * np.pi * p.tremor_frequency * t + self._tremor_phase
        )
        return position + (tremor if t < self.duration else 0.0)
