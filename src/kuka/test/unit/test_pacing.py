"""kuka.pacing.StepPacer: targets run the step when due, the loop thread covers the gaps."""

import threading

import pytest

from kuka.pacing import StepPacer

PERIOD, IDLE = 1e-3, 5e-3


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def make():
    clock, steps = Clock(), []
    pacer = StepPacer(lambda: steps.append(clock.t), PERIOD, IDLE, clock)
    return pacer, clock, steps


def test_without_targets_the_loop_steps_on_a_fixed_grid():
    pacer, clock, steps = make()
    for _ in range(5):
        clock.t += pacer.tick() + 2e-4  # each wake-up late: the grid does not shift
    assert steps == pytest.approx([100.0] + [100.0 + k * PERIOD + 2e-4 for k in range(1, 5)])
    clock.t += 10 * PERIOD  # a stalled loop catches up a period at most, not ten
    pauses = [pacer.tick() for _ in range(3)]
    assert pauses == pytest.approx([0.0, 0.0, PERIOD])
    assert pacer.loop_steps == 8 and pacer.target_steps == 0


def test_arriving_targets_step_themselves_and_the_loop_only_looks_in():
    pacer, clock, steps = make()
    for _ in range(20):
        assert pacer.on_target()
        clock.t += 0.4 * PERIOD
        assert pacer.tick() == pytest.approx(IDLE - 0.4 * PERIOD)  # no step, a long pause
        clock.t += 0.6 * PERIOD
    assert pacer.target_steps == 20 and pacer.loop_steps == 0
    assert len(steps) == 20


def test_a_target_within_half_a_period_of_the_last_step_does_not_step():
    pacer, clock, steps = make()
    assert pacer.on_target()
    clock.t += 0.3 * PERIOD
    assert not pacer.on_target()  # stored by the caller, stepped on the next occasion
    clock.t += 0.3 * PERIOD
    assert pacer.on_target()
    assert len(steps) == 2


def test_when_the_targets_stop_the_loop_takes_over_on_a_new_grid():
    pacer, clock, steps = make()
    pacer.on_target()
    clock.t += pacer.tick()  # sleeps idle_check
    assert clock.t == pytest.approx(100.0 + IDLE)
    assert pacer.tick() == pytest.approx(PERIOD)  # stepped now, next a period later
    assert pacer.loop_steps == 1 and not pacer.by_target
    clock.t += PERIOD
    assert pacer.tick() == pytest.approx(PERIOD)  # no catch-up burst for the idle gap
    assert steps == pytest.approx([100.0, 100.0 + IDLE, 100.0 + IDLE + PERIOD])


def test_modes_the_loop_paces_never_step_from_a_target():
    pacer, clock, steps = make()
    clock.t += 1.0
    assert not pacer.on_target(may_step=False)
    assert steps == []


def test_wake_makes_the_loop_step_at_once_even_while_targets_drive():
    pacer, clock, steps = make()
    pacer.on_target()
    clock.t += 1e-4
    pacer.wake()  # e.g. /kuka/stop: it must not wait for idle_check or the next target
    assert pacer.tick() == pytest.approx(PERIOD)
    assert steps == pytest.approx([100.0, 100.0001])
    pacer.wait(0.0)  # the wake event is consumed by the next wait
    assert not pacer._wake.is_set()


def test_a_target_never_steps_while_the_loop_thread_is_stepping():
    entered, release, steps = threading.Event(), threading.Event(), []

    def slow_step():
        steps.append(threading.current_thread().name)
        entered.set()
        release.wait(5.0)

    pacer = StepPacer(slow_step, PERIOD, IDLE)
    loop = threading.Thread(target=pacer.tick, name="loop")
    loop.start()
    assert entered.wait(5.0)
    assert not pacer.on_target()  # the lock is held: the target is left for the next step
    release.set()
    loop.join(5.0)
    assert steps == ["loop"]


@pytest.mark.parametrize("period, idle", [(0.0, IDLE), (-1e-3, IDLE), (1e-2, 5e-3)])
def test_bad_periods_are_refused_with_their_values(period, idle):
    with pytest.raises(ValueError, match=f"period = {period}, idle_check = {idle}"):
        StepPacer(lambda: None, period, idle)


def test_no_target_steps_while_the_caller_holds_the_steps():
    pacer, clock, steps = make()
    with pacer.hold():  # e.g. kuka_test's shutdown move, stepped by its own thread
        clock.t += 1.0
        assert not pacer.on_target()
    clock.t += 1.0
    assert pacer.on_target()
    assert len(steps) == 1
