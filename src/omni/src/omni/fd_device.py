"""Force Dimension devices (Sigma.7, Omega, Falcon) through the PyPI package
``forcedimension-core`` (module ``forcedimension_core``, ctypes bindings of the vendor's DHD
library), imported lazily so that the rest of the package runs without the SDK.

Frames and units are the SDK's own, which are sigma7_base's: x towards the user, y right, z up,
m, m/s, N. The Sigma.7 boots with its motors off: ``open`` enables forces in software
(dhd.enableForce), as the SDK's examples do before the first setForce. Every SDK call that
returns -1 raises DeviceError with the SDK's own error string.
"""

import importlib

import numpy as np

from omni.device import SIGMA7, DeviceError, HapticDevice, clamp_norm

INSTALL_HINT = (
    "install the bindings with `pip install forcedimension-core` and the Force Dimension SDK "
    "(libdhd.so in /usr/lib, /usr/local/lib or $FORCEDIM_SDK/lib/release/lin-<arch>-gcc)"
)


def load_dhd(module_name="forcedimension_core.dhd"):
    """Import the DHD bindings; DeviceError naming the fix when the package or library is absent.

    The bindings bind the C library at import time, so a missing libdhd.so shows up as an
    ImportError, OSError, RuntimeError or AttributeError (None library) from this import.
    """
    try:
        return importlib.import_module(module_name)
    except (ImportError, OSError, RuntimeError, AttributeError) as exc:
        raise DeviceError(f"Force Dimension SDK unavailable ({exc}); {INSTALL_HINT}") from exc


class ForceDimensionDevice(HapticDevice):
    """A Force Dimension device; ``dhd`` is the bindings module (injected in tests)."""

    def __init__(self, spec=SIGMA7, dhd=None, device_id=None):
        self.spec = spec
        self._dhd = dhd
        self._requested_id = device_id
        self.id = -1
        self.name = ""
        self._buf3 = [0.0, 0.0, 0.0]
        self._frame = [[0.0] * 3 for _ in range(3)]

    def _check(self, result, call):
        if result == -1:
            raise DeviceError(f"dhd.{call} failed: {self._dhd.errorGetLastStr()}")
        return result

    def open(self):
        if self._dhd is None:
            self._dhd = load_dhd()
        dhd = self._dhd
        if self._requested_id is None:
            self.id = dhd.open()
        else:
            self.id = dhd.openID(self._requested_id)
        if self.id == -1:
            raise DeviceError(f"no Force Dimension device could be opened: {dhd.errorGetLastStr()}")
        self.name = dhd.getSystemName(self.id) or "unknown"
        self._check(dhd.enableForce(True, ID=self.id), "enableForce")
        self._check(dhd.setForceAndTorque([0.0] * 3, [0.0] * 3, ID=self.id), "setForceAndTorque")

    def close(self):
        if self._dhd is None or self.id == -1:
            return
        self._dhd.setForceAndTorque([0.0] * 3, [0.0] * 3, ID=self.id)
        self._dhd.close(self.id)
        self.id = -1

    def get_position(self):
        self._check(self._dhd.getPosition(out=self._buf3, ID=self.id), "getPosition")
        return np.array(self._buf3)

    def get_linear_velocity(self):
        self._check(self._dhd.getLinearVelocity(out=self._buf3, ID=self.id), "getLinearVelocity")
        return np.array(self._buf3)

    def get_rotation(self):
        self._check(
            self._dhd.getOrientationFrame(out=self._frame, ID=self.id), "getOrientationFrame"
        )
        return np.array(self._frame)

    def get_buttons(self):
        return [
            self._check(self._dhd.getButton(index=i, ID=self.id), "getButton") == 1
            for i in range(self.spec.n_buttons)
        ]

    def set_force_and_torque(self, force, torque=None):
        f = clamp_norm(np.asarray(force, dtype=float).reshape(3), self.spec.max_force)
        t = [0.0, 0.0, 0.0] if torque is None else [float(v) for v in torque]
        self._check(self._dhd.setForceAndTorque(f.tolist(), t, ID=self.id), "setForceAndTorque")
