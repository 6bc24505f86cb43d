"""The simulated operator's plan: phases in order, the aiming error, depth, tremor bounds."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from experiments.operator import PHASES, OperatorError, OperatorParams, SimulatedOperator
from kuka.mapping import HapticToToolMapping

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


def test_move_away_first_rises_along_the_hole_axis_through_the_guide():
    op = make(tremor_amplitude=0.0)
    for t in np.linspace(0.0, op.duration, 2000):
        p = op.target(t)
        if p[2] < HOLE[2] + 0.020 + 0.003 and op.phase(t) == "MOVE_AWAY":  # under the funnel
            assert np.hypot(*(p - HOLE)[:2]) < 1e-9  # on the axis, in the guide's hole


def test_the_operator_keeps_the_lateral_position_the_guide_gave_once_through_its_hole():
    op = make(tremor_amplitude=0.0, aim_error=0.003)
    t_drill = next(t for t in np.arange(0, op.duration, 0.01) if op.phase(t) == "DRILL")
    given = HOLE + [0.0001, 0.0002, 0.019]  # the handle as the guide left it, below its bottom
    op.target(t_drill - 0.5, given + [0, 0, 0.01])  # still above the guide's bottom face
    assert op.held is None
    op.target(t_drill, given)
    later = op.target(t_drill + 1.0, given)
    np.testing.assert_allclose(later[:2], given[:2], atol=1e-12)  # straight down from there
    assert later[2] < op.target(t_drill)[2]
    # back at the start point beside the hole at the end: the held offset has faded out
    end = op.target(op.duration + 1.0)
    assert np.hypot(*(end - HOLE)[:2]) == pytest.approx(op.params.side_offset)


def omni_test_scene():
    """The omni unit tests' thesis scene (src/omni/test/unit/conftest.py), loaded by path: a
    second module named ``conftest`` would shadow this package's own."""
    path = Path(__file__).resolve().parents[3] / "omni" / "test" / "unit" / "conftest.py"
    spec = importlib.util.spec_from_file_location("omni_unit_scene", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.Scene


def drill_task(feedback):
    """Operator + hand impedance + SimulatedSigma7 + HapticController with the full scene (burr
    model) at 1 kHz, in-process. Returns the deepest tool tip (3,) in iiwa_link_0 [m]."""
    Scene = omni_test_scene()

    from omni.controller import HapticController
    from omni.device import SIGMA7
    from omni.sim_device import SimulatedSigma7
    from omni.state_machine import MAIN_LOOP

    world = Scene()
    mapping = world.mapping
    op = SimulatedOperator(
        HOLE,
        mapping.anchor,
        mapping.tool_rotation,
        OperatorParams(speed=0.04, drill_speed=0.01, dwell=0.1, aim_error=0.003),
    )
    device = SimulatedSigma7(dt=0.001)
    device.open()
    controller = HapticController(world.scene, SIGMA7, feedback=feedback)
    controller.machine.state = MAIN_LOOP
    world.scene.reset(device.get_position())
    deepest = mapping.anchor
    for i in range(int((op.duration + 0.5) * 1000)):
        tip = mapping.haptic_to_robot(device.get_position())
        device.set_hand_position(mapping.robot_to_haptic(op.target(i * 0.001, tip)))
        f = controller.step(device.get_position(), device.get_linear_velocity(), [False])
        device.set_force_and_torque(f)
        if tip[2] < deepest[2]:
            deepest = tip
    assert op.phase(op.duration + 0.1) == "DONE"
    return deepest, op


def test_with_feedback_the_guide_puts_the_burr_on_the_hole_axis_at_depth():
    deepest, op = drill_task(feedback=True)
    assert np.hypot(*(deepest - HOLE)[:2]) < 0.0005  # the burr model's 0.3 mm play + contact
    assert deepest[2] == pytest.approx(HOLE[2] - op.params.depth, abs=5e-4)


def test_without_feedback_the_aiming_error_stays_in_the_hole():
    deepest, op = drill_task(feedback=False)
    assert np.hypot(*(deepest - HOLE)[:2]) > 0.002  # about the 3 mm aiming error
    assert deepest[2] == pytest.approx(HOLE[2] - op.params.depth, abs=5e-4)
