"""The simulated operator's plan: phases in order, the aiming error, depth, tremor bounds."""

import numpy as np
import pytest

from kuka.mapping import HapticToToolMapping
from omni.operator import PHASES, OperatorError, OperatorParams, SimulatedOperator

HOLE = np.array([0.655, -0.226, 0.0889])
MAPPING = HapticToToolMapping([0.95, -0.31, 0.0], HOLE + [0, 0, 0.015], 0.8)


def make(**kw):
    return SimulatedOperator(HOLE, MAPPING.anchor, MAPPING.tool_rotation, OperatorParams(**kw))


def test_phases_come_in_the_task_order_and_end_done():
    op = make(tremor_amplitude=0.0)
    seen = []
    for t in np.arange(0.0, op.duration + 1.0, 0.01):
        name = op.phase(t)
        if not seen or seen[-1] != name:
            seen.append(name)
    assert seen == list(PHASES)


def test_deepest_point_is_depth_below_the_hole_off_axis_by_the_aiming_error():
    op = make(tremor_amplitude=0.0, aim_error=0.002, depth=0.01)
    times = np.arange(0.0, op.duration, 0.005)
    points = np.array([op.target(t) for t in times])
    deepest = points[np.argmin(points[:, 2])]
    assert deepest[2] == pytest.approx(HOLE[2] - 0.01, abs=1e-9)
    lateral = np.linalg.norm((deepest - HOLE)[:2])
    assert lateral == pytest.approx(0.002, abs=1e-9)


def test_starts_at_home_and_ends_beside_the_hole():
    op = make(tremor_amplitude=0.0)
    np.testing.assert_allclose(op.target(0.0), MAPPING.anchor)
    end = op.target(op.duration + 5.0)
    assert end[2] == pytest.approx(HOLE[2] + 0.035)


def test_tremor_stays_within_its_amplitude():
    still, shaky = make(tremor_amplitude=0.0), make(tremor_amplitude=0.0003)
    diffs = [np.abs(shaky.target(t) - still.target(t)).max() for t in np.linspace(0, 5, 500)]
    assert 0.0002 < max(diffs) <= 0.0003


@pytest.mark.parametrize(("key", "value"), [("speed", 0.0), ("depth", np.nan), ("aim_error", 1.0)])
def test_bad_parameters_name_themselves(key, value):
    with pytest.raises(OperatorError, match=key):
        make(**{key: value})
