"""A simulated operator: the hand motion of a person drilling the target hole (thesis 7.1).

The operator plans in the robot's work area (iiwa_link_0, metres), where the task is defined,
and hands the simulated Sigma.7 a hand position in sigma7_base through the same mapping
listener.py uses. The hand holds the handle through an impedance, so the operator feels the
rendered forces, and yields to them as a person does: the descent aims with a lateral error
larger than the guide's play (3 mm), the funnel catches the burr and pushes it into the guide's
hole, and from the moment the burr passes the guide's hole (the tool tip below the guide's
bottom face) the operator keeps the lateral position the guide gave the handle and drills
straight down (``target(t, handle)``, the handle's tool-tip position in iiwa_link_0). Without
haptic feedback there is no guide, so the aiming error stays in the hole.

Phases, as a person performs the task: MOVE_AWAY (from the home pose, 15 mm above the hole and
so 5 mm under the guide with the burr in the guide's hole: first straight up along the hole
axis through the guide's hole to the approach height, then sideways to a start point beside
the hole), APPROACH (over the hole, with the aiming error), DESCEND (into the funnel and the
guide's hole), DRILL (down to depth, slowly), WITHDRAW (back up, still where the guide put the
burr, then to the start point), DONE.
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
    aim_error: float = 0.003  # lateral aiming error of the descent, along the tool x axis
    guide_height: float = 0.020  # the guide's bottom face above the hole top (scene.yaml)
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
            "guide_height": (0.0, 0.1),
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
        start = np.asarray(start, dtype=float)
        aim = hole_top + p.aim_error * x_tool
        risen = np.array([start[0], start[1], hole_top[2] + p.approach_height])
        beside = hole_top + p.approach_height * up + p.side_offset * y_tool
        above = aim + p.approach_height * up
        bottom = aim - p.depth * up
        # (phase, target, speed or None for a dwell of `dwell` seconds at the target)
        legs = [
            ("MOVE_AWAY", risen, p.speed),  # up along the hole axis, through the guide's hole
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
        t, here = 0.0, start
        for phase, target, speed in legs:
            duration = p.dwell if speed is None else np.linalg.norm(target - here) / speed
            self._legs.append((phase, t, t + duration, here, target))
            t, here = t + duration, target
        self.duration = t
        self.bottom = bottom
        self.aim = aim
        self.guide_bottom = hole_top[2] + p.guide_height
        self.held = None  # (3,) horizontal offset from the aim the guide gave, once caught
        rng = np.random.default_rng(p.seed)
        self._tremor_phase = rng.uniform(0.0, 2.0 * np.pi, 3)

    def phase(self, t):
        """Name of the phase at time t [s] since the task started."""
        for phase, t0, t1, _, _ in self._legs:
            if t < t1 or (t1 == t0 and t <= t1):
                return phase if t >= t0 else self._legs[0][0]
        return "DONE"

    def target(self, t, handle=None):
        """Hand target (3,) in iiwa_link_0 [m] at time t [s], tremor included.

        ``handle`` (3,) [m, iiwa_link_0]: the tool tip the handle currently maps to (None: the
        operator ignores what they feel). The first time it is below the guide's bottom face
        while descending or drilling, the operator adopts its lateral position and keeps it
        until back above the hole, then returns to the plan over the last leg.
        """
        phase = self.phase(t)
        if handle is not None and self.held is None and phase in ("DESCEND", "DRILL"):
            handle = np.asarray(handle, dtype=float)
            if handle[2] < self.guide_bottom:
                self.held = np.array([*(handle - self.aim)[:2], 0.0])
        position, weight = self._legs[-1][4], 0.0
        for i, (_, t0, t1, a, b) in enumerate(self._legs):
            if t < t1:
                s = 0.0 if t1 <= t0 else np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
                position = a + s * (b - a)
                weight = 1.0 - s if i == len(self._legs) - 1 else 1.0
                break
        if self.held is not None:
            position = position + weight * self.held
        p = self.params
        tremor = p.tremor_amplitude * np.sin(
            2 * np.pi * p.tremor_frequency * t + self._tremor_phase
        )
        return position + (tremor if t < self.duration else 0.0)
