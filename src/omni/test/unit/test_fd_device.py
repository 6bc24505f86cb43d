"""ForceDimensionDevice against a stand-in of forcedimension-core 1.0.0's dhd and drd (no SDK here).

The stand-in's functions have the package's own parameter names and defaults, checked against
forcedimension_core_api.json, which src/omni/scripts/fd_api_signatures.py writes from the
package's sources (see its docstring): a driver call with a wrong keyword fails here as it
would on the real bindings.
"""

import inspect
import json
from collections import namedtuple
from pathlib import Path

import numpy as np
import pytest

from omni.device import SIGMA7, DeviceError
from omni.fd_device import DeviceNotInitializedError, ForceDimensionDevice, load_dhd

API = json.loads((Path(__file__).parent / "forcedimension_core_api.json").read_text())["api"]
VersionTuple = namedtuple("VersionTuple", "major minor release revision")


class FakeDevice:
    """The device behind both modules: encoders initialised or not, force mode, the handle."""

    def __init__(self, open_result=0, initialised=True, auto_init_works=True, gripper=True):
        self.open_result = open_result
        self.initialised = initialised
        self.auto_init_works = auto_init_works
        self.gripper = gripper
        self.gripper_gap = 0.03
        self.events = []
        self.force_enabled = False
        self.gravity = False
        self.position = [0.01, -0.02, 0.03]
        self.button = 0
        self.forces = []
        self.regulating = False


class FakeDhd:
    """forcedimension_core.dhd: -1 on failure, out= buffers filled in place, ID=-1 default."""

    def __init__(self, device):
        self.d = device

    def errorGetLastStr(self):
        return "no device found"

    def getSystemName(self, ID=-1):
        return "sigma.7"

    def getSDKVersion(self):
        return VersionTuple(3, 16, 0, 3650)

    def enableForce(self, enable, ID=-1):
        self.d.force_enabled = bool(enable)
        return 0

    def setGravityCompensation(self, enable, ID=-1):
        self.d.gravity = bool(enable)
        return 0

    def hasGripper(self, ID=-1):
        return self.d.gripper

    def getGripperGap(self, out, ID=-1):
        out.value = self.d.gripper_gap  # a ctypes.c_double, as the real binding writes it
        return 0

    def getPosition(self, out, ID=-1):
        out[:] = self.d.position
        return 0

    def getLinearVelocity(self, out, ID=-1):
        out[:] = [0.1, 0.0, 0.0]
        return 0

    def getOrientationFrame(self, out, ID=-1):
        for i in range(3):
            out[i][:] = [1.0 if i == j else 0.0 for j in range(3)]
        return 0

    def getButton(self, index, ID=-1):
        return self.d.button if index == 0 else 0

    def setForceAndTorque(self, f, t, ID=-1):
        if not self.d.force_enabled or not self.d.initialised:
            return -1
        self.d.forces.append((list(f), list(t)))
        return 0


class FakeDrd:
    """forcedimension_core.drd: autoInit moves the device to its stops and sets the encoders."""

    def __init__(self, device):
        self.d = device

    def open(self):
        self.d.events.append("drd.open")
        return self.d.open_result

    def openID(self, ID):
        return ID

    def close(self, ID=-1):
        self.d.events.append("drd.close")
        return 0

    def isInitialized(self, ID=-1):
        return self.d.initialised

    def autoInit(self, ID=-1):
        self.d.events.append("drd.autoInit")
        if not self.d.auto_init_works:
            return -1
        self.d.initialised = True
        self.d.regulating = True
        return 0

    def isRunning(self, ID=-1):
        return self.d.regulating

    def stop(self, force_on, ID=-1):
        self.d.events.append(f"drd.stop({force_on})")
        self.d.regulating = False
        return 0


def make(**kwargs):
    device_kwargs = {
        k: kwargs.pop(k)
        for k in ("open_result", "initialised", "auto_init_works", "gripper")
        if k in kwargs
    }
    d = FakeDevice(**device_kwargs)
    messages = []
    dev = ForceDimensionDevice(
        dhd=FakeDhd(d),
        drd=FakeDrd(d),
        announce=messages.append,
        auto_init_delay=0.0,
        **kwargs,
    )
    return dev, d, messages


@pytest.mark.parametrize("module, cls", [("dhd", FakeDhd), ("drd", FakeDrd)])
def test_the_stand_in_has_the_packages_names_and_keywords(module, cls):
    ours = {n for n, f in vars(cls).items() if callable(f) and not n.startswith("_")}
    assert ours == set(API[module]), "the stand-in defines exactly the functions the driver uses"
    for name, spec in API[module].items():
        params = list(inspect.signature(getattr(cls, name)).parameters.values())[1:]  # no self
        empty = inspect.Parameter.empty
        got = [[p.name, None if p.default is empty else p.default] for p in params]
        assert got == spec["parameters"], f"{module}.{name}"


def test_return_conventions_the_driver_relies_on_are_the_packages():
    for module, name in [("dhd", "enableForce"), ("dhd", "getButton"), ("drd", "autoInit")]:
        assert "-1" in API[module][name]["returns"], (module, name)
    assert "None" in API["dhd"]["getSystemName"]["returns"]
    assert "VersionTuple" in API["dhd"]["getSDKVersion"]["returns"]
    assert "True" in API["drd"]["isInitialized"]["returns"]


def test_open_enables_forces_with_gravity_compensation_and_reads_the_handle():
    dev, d, _ = make()
    dev.open()
    assert d.force_enabled and d.gravity
    assert d.events == ["drd.open"]  # initialised: no autoInit, the device does not move
    assert dev.name == "sigma.7" and dev.sdk_version == "3.16.0-3650"
    assert "sigma.7" in dev.describe() and "SDK 3.16.0-3650" in dev.describe()
    np.testing.assert_allclose(dev.get_position(), [0.01, -0.02, 0.03])
    np.testing.assert_allclose(dev.get_linear_velocity(), [0.1, 0.0, 0.0])
    np.testing.assert_allclose(dev.get_rotation(), np.eye(3))
    assert dev.get_buttons() == [False, False]
    d.button = 1
    assert dev.get_buttons() == [True, False]


def test_the_gripper_squeezed_is_the_second_input():
    dev, d, _ = make()
    dev.open()
    d.gripper_gap = 0.004
    assert dev.get_buttons() == [False, True]
    dev_no_gripper, _, _ = make(gripper=False)
    dev_no_gripper.open()
    assert dev_no_gripper.get_buttons() == [False]


def test_an_uninitialised_device_is_refused_without_auto_init():
    dev, d, _ = make(initialised=False)
    with pytest.raises(DeviceNotInitializedError, match="fd_auto_init:=true"):
        dev.open()
    assert "drd.autoInit" not in d.events  # it never moved
    assert d.forces == [] and not d.force_enabled
    assert d.events[-1] == "drd.close"


def test_auto_init_says_the_device_moves_first_then_initialises_it():
    dev, d, messages = make(initialised=False, auto_init=True)
    log = []
    dev.announce = lambda text: log.append((text, list(d.events)))
    dev.open()
    text, events_then = log[0]
    assert "WILL MOVE" in text and "drd.autoInit" not in events_then  # said before it moved
    assert d.events[:3] == ["drd.open", "drd.autoInit", "drd.stop(True)"]  # force mode kept
    assert d.initialised and d.force_enabled and d.gravity
    assert "autoInit" in dev.describe()


def test_a_failed_auto_init_is_a_clear_error():
    dev, d, _ = make(initialised=False, auto_init=True, auto_init_works=False)
    with pytest.raises(DeviceNotInitializedError, match="autoInit.*failed.*no device found"):
        dev.open()
    assert not d.force_enabled


def test_forces_are_clamped_to_the_device_and_zeroed_on_close():
    dev, d, _ = make()
    dev.open()
    dev.set_force_and_torque([30.0, 0.0, 40.0])
    f, t = d.forces[-1]
    assert np.linalg.norm(f) == pytest.approx(SIGMA7.max_force)
    assert t == [0.0, 0.0, 0.0]
    dev.close()
    assert d.forces[-1][0] == [0.0, 0.0, 0.0]
    assert d.events[-1] == "drd.close"


def test_no_device_is_a_clear_error():
    dev, _, _ = make(open_result=-1)
    with pytest.raises(DeviceError, match="no Force Dimension device.*no device found"):
        dev.open()


def test_missing_sdk_is_a_clear_error_naming_the_fix():
    with pytest.raises(DeviceError, match="pip install forcedimension-core"):
        load_dhd("forcedimension_core_not_installed.dhd")


def test_failed_sdk_call_raises_with_the_sdk_message():
    dev, d, _ = make()
    dev.open()
    d.force_enabled = False  # e.g. the force button was released
    with pytest.raises(DeviceError, match="setForceAndTorque failed: no device found"):
        dev.set_force_and_torque([1.0, 0.0, 0.0])
