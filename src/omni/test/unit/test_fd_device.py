"""ForceDimensionDevice against a stand-in of forcedimension_core.dhd's API (no SDK here)."""

import numpy as np
import pytest

from omni.device import SIGMA7, DeviceError
from omni.fd_device import ForceDimensionDevice, load_dhd


class FakeDhd:
    """Records calls with the bindings' signatures (out= buffers, ID=, -1 on failure)."""

    def __init__(self, open_result=0):
        self.open_result = open_result
        self.calls = []
        self.force_enabled = False
        self.position = [0.01, -0.02, 0.03]
        self.button = 0
        self.forces = []

    def open(self):
        return self.open_result

    def openID(self, index):
        return index

    def errorGetLastStr(self):
        return "no device found"

    def getSystemName(self, ID=-1):
        return "sigma.7"

    def enableForce(self, enable, ID=-1):
        self.force_enabled = bool(enable)
        return 0

    def getPosition(self, out, ID=-1):
        out[:] = self.position
        return 0

    def getLinearVelocity(self, out, ID=-1):
        out[:] = [0.1, 0.0, 0.0]
        return 0

    def getOrientationFrame(self, out, ID=-1):
        for i in range(3):
            out[i][:] = [1.0 if i == j else 0.0 for j in range(3)]
        return 0

    def getButton(self, index, ID=-1):
        return self.button

    def setForceAndTorque(self, f, t, ID=-1):
        if not self.force_enabled:
            return -1
        self.forces.append((list(f), list(t)))
        return 0

    def close(self, ID=-1):
        self.calls.append("close")
        return 0


def test_open_enables_forces_and_reads_the_handle():
    dhd = FakeDhd()
    dev = ForceDimensionDevice(dhd=dhd)
    dev.open()
    assert dhd.force_enabled
    assert dev.name == "sigma.7"
    np.testing.assert_allclose(dev.get_position(), [0.01, -0.02, 0.03])
    np.testing.assert_allclose(dev.get_linear_velocity(), [0.1, 0.0, 0.0])
    np.testing.assert_allclose(dev.get_rotation(), np.eye(3))
    assert dev.get_buttons() == [False]
    dhd.button = 1
    assert dev.get_buttons() == [True]


def test_forces_are_clamped_to_the_device_and_zeroed_on_close():
    dhd = FakeDhd()
    dev = ForceDimensionDevice(dhd=dhd)
    dev.open()
    dev.set_force_and_torque([30.0, 0.0, 40.0])
    f, t = dhd.forces[-1]
    assert np.linalg.norm(f) == pytest.approx(SIGMA7.max_force)
    assert t == [0.0, 0.0, 0.0]
    dev.close()
    assert dhd.forces[-1][0] == [0.0, 0.0, 0.0]
    assert dhd.calls == ["close"]


def test_no_device_is_a_clear_error():
    with pytest.raises(DeviceError, match="no Force Dimension device.*no device found"):
        ForceDimensionDevice(dhd=FakeDhd(open_result=-1)).open()


def test_missing_sdk_is_a_clear_error_naming_the_fix():
    with pytest.raises(DeviceError, match="pip install forcedimension-core"):
        load_dhd("forcedimension_core_not_installed.dhd")


def test_failed_sdk_call_raises_with_the_sdk_message():
    dhd = FakeDhd()
    dev = ForceDimensionDevice(dhd=dhd)
    dev.open()
    dhd.force_enabled = False  # e.g. the force button was released
    with pytest.raises(DeviceError, match="setForceAndTorque failed: no device found"):
        dev.set_force_and_torque([1.0, 0.0, 0.0])
