"""The lockstep engine: deterministic for a seed, drills a real hole, and only the two switches
differ between configurations (a fast operator keeps the test short)."""

import dataclasses
import math

import numpy as np
import pytest

from experiments.configurations import CONFIGURATIONS
from experiments.lockstep import LockstepEngine

FAST = {  # the same task, quicker: 4 mm deep, faster moves, short dwells
    "approach_height": 0.012,
    "side_offset": 0.006,
    "depth": 0.004,
    "speed": 0.03,
    "feed": 0.006,
    "clear_cycles": 0,
    "dwell": 0.1,
}


@pytest.fixture(scope="module")
def engine():
    return LockstepEngine(operator_overrides=FAST)


@pytest.fixture(scope="module")
def ncnh(engine):
    return engine.run(CONFIGURATIONS["NCNH"], 0, 5)


def test_a_trial_drills_a_hole_of_the_burr_at_the_intended_depth(ncnh):
    row, block, traj = ncnh
    assert row.status == "ok"
    assert row.depth_mm == pytest.approx(4.0, abs=0.3)
    assert 4.95 < row.diameter_fit_mm < 6.0  # the burr plus the operator's tremor
    assert row.diameter_area_mm == pytest.approx(row.diameter_fit_mm, abs=0.05)
    assert row.workspace_violations == 0
    assert math.isfinite(row.max_force_n)
    assert len(traj.t) > 100 and np.asarray(traj.tip).shape[1] == 3


def test_the_same_seed_gives_the_same_trial(engine, ncnh):
    again, block, _ = engine.run(CONFIGURATIONS["NCNH"], 0, 5)
    first = dataclasses.asdict(ncnh[0])
    second = dataclasses.asdict(again)
    first.pop("wall_time_s"), second.pop("wall_time_s")
    assert first == second
    assert np.array_equal(block.H, ncnh[1].H)


def test_haptic_feedback_holds_the_burr_on_the_guide(engine, ncnh):
    """With the guide (SHNC: same seed, same world, same CAD calibration) the hole sits at the
    calibrated centre where the guide is: its lateral error is at most the calibration's error
    plus the guide's play (0.3 mm) and the tremor; the guide pushed (larger forces)."""
    shnc, _, _ = engine.run(CONFIGURATIONS["SHNC"], 0, 5)
    assert shnc.status == "ok"
    assert shnc.max_force_n > ncnh[0].max_force_n
    assert shnc.calibration_error_mm == pytest.approx(ncnh[0].calibration_error_mm)
    lateral = np.hypot(shnc.error_x_mm, shnc.error_y_mm)
    assert lateral < shnc.calibration_error_mm + 0.5


def test_markerless_calibration_guides_the_burr_to_its_centre(engine, ncnh):
    """SHML (haptics, markerless): the same seed and world as NCNH; the registration's centre
    is off the true hole by the world's camera-mount error (world.yaml), not by CAD's, and the
    guide holds the hole at that calibrated centre (as SHNC's at CAD's)."""
    shml, _, _ = engine.run(CONFIGURATIONS["SHML"], 0, 5)
    assert shml.status == "ok" and shml.calibration == "markerless"
    assert shml.max_force_n > ncnh[0].max_force_n
    assert math.isfinite(shml.calibration_error_mm)
    assert shml.calibration_error_mm != pytest.approx(ncnh[0].calibration_error_mm, abs=0.01)
    lateral = np.hypot(shml.error_x_mm, shml.error_y_mm)
    assert lateral < shml.calibration_error_mm + 0.5
