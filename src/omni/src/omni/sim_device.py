"""A simulated Sigma.7: a handle with mass and viscous friction, pushed by the rendered force
and by a simulated operator's hand.

Frames and units as in :mod:`omni.device` (sigma7_base, m, m/s, N). The handle is integrated
with semi-implicit Euler at each ``set_force_and_torque`` call (the haptic loop calls it once per
step), using a fixed ``dt`` when one is given (tests) or the measured wall time otherwise.

The hand acts either as a force (``set_hand_force``) or as a position held through a hand
impedance (``set_hand_position``: F_hand = k_hand (x_hand - x) - b_hand v), so a simulated
operator "feels" the haptic forces: a stiff wall stops the handle short of the hand's target.
The handle stays inside the device's workspace sphere (radius ``spec.workspace_radius``).
"""

import threading
import time

import numpy as np

from omni.device import SIGMA7, DeviceError, HapticDevice, clamp_norm


class SimulatedSigma7(HapticDevice):
    """Simulated handle. ``mass`` [kg], ``friction`` [N s/m], hand impedance ``hand_stiffness``
    [N/m] and ``hand_damping`` [N s/m], ``dt`` [s] fixed step or None for wall time.
    """

    def __init__(
        self,
        mass=0.3,
        friction=1.0,
        hand_stiffness=300.0,
        hand_damping=5.0,
        dt=None,
        spec=SIGMA7,
        clock=time.perf_counter,
    ):
        if not (np.isfinite(mass) and mass > 0.0):
            raise DeviceError(f"simulated device mass = {mass}: must be > 0 kg")
        for name, value in (
            ("friction", friction),
            ("hand_stiffness", hand_stiffness),
            ("hand_damping", hand_damping),
        ):
            if not (np.isfinite(value) and value >= 0.0):
                raise DeviceError(f"simulated device {name} = {value}: must be >= 0")
        if dt is not None and not 0.0 < dt <= 0.01:
            raise DeviceError(f"simulated device dt = {dt}: allowed range (0, 0.01] s")
        self.spec = spec
        self.mass = float(mass)
        self.friction = float(friction)
        self.hand_stiffness = float(hand_stiffness)
        self.hand_damping = float(hand_damping)
        self.dt = dt
        self._clock = clock
        self._lock = threading.Lock()
        self._position = np.zeros(3)
        self._velocity = np.zeros(3)
        self._rotation = np.eye(3)
        self._buttons = [False] * spec.n_buttons
        self._hand_position = None
        self._hand_force = np.zeros(3)
        self._last_time = None
        self._opened = False
        self.last_force = np.zeros(3)

    # --- the operator's side (Python API; the node's /HapticDev/sim_hand drives these) ---
    def set_hand_position(self, position, rotation=None):
        """Hold the handle at ``position`` (3,) [m] through the hand impedance; None lets go."""
        with self._lock:
            self._hand_position = None if position is None else np.asarray(position, float).copy()
            if rotation is not None:
                self._rotation = np.asarray(rotation, float).reshape(3, 3).copy()

    def set_hand_force(self, force):
        """Push the handle with a constant hand force (3,) [N] (added to the impedance force)."""
        with self._lock:
            self._hand_force = np.asarray(force, float).reshape(3).copy()

    def set_buttons(self, pressed):
        """Buttons from a list of bools or an int bitmask (bit 0 = button 1)."""
        if isinstance(pressed, int | np.integer):
            pressed = [bool(int(pressed) >> i & 1) for i in range(self.spec.n_buttons)]
        with self._lock:
            n = self.spec.n_buttons
            self._buttons = [bool(b) for b in list(pressed)[:n]] + [False] * max(
                0, n - len(pressed)
            )

    def reset(self, position=(0.0, 0.0, 0.0)):
        """Put the handle at rest at ``position`` (3,) [m]."""
        with self._lock:
            self._position = np.asarray(position, float).copy()
            self._velocity = np.zeros(3)

    # --- the device interface ---
    def open(self):
        self._opened = True
        self._last_time = None

    def close(self):
        self.last_force = np.zeros(3)
        self._opened = False

    def get_position(self):
        return self._position.copy()

    def get_rotation(self):
        return self._rotation.copy()

    def get_linear_velocity(self):
        return self._velocity.copy()

    def get_buttons(self):
        return list(self._buttons)

    def set_force_and_torque(self, force, torque=None):
        """Apply the rendered ``force`` (3,) [N] (clamped to spec) and advance the handle."""
        if not self._opened:
            raise DeviceError("simulated Sigma.7: set_force_and_torque before open()")
        force = clamp_norm(np.asarray(force, float).reshape(3), self.spec.max_force)
        self.last_force = force
        now = self._clock()
        if self.dt is not None:
            dt = self.dt
        else:
            dt = 0.0 if self._last_time is None else min(now - self._last_time, 0.01)
        self._last_time = now
        if dt > 0.0:
            self._advance(force, dt)

    def _advance(self, force, dt):
        with self._lock:
            x, v = self._position, self._velocity
            total = force + self._hand_force - self.friction * v
            if self._hand_position is not None:
                total = total + self.hand_stiffness * (self._hand_position - x)
                total = total - self.hand_damping * v
            v = v + (dt / self.mass) * total
            x = x + dt * v
            radius = float(np.linalg.norm(x))
            limit = self.spec.workspace_radius
            if radius > limit:  # the mechanical stop: drop the outward velocity
                normal = x / radius
                x = normal * limit
                v = v - max(float(v @ normal), 0.0) * normal
            self._position, self._velocity = x, v
