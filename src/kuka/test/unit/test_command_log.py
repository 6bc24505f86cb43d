"""kuka.command_log: the batch the servo thread fills and a timer drains into one message."""

import threading

import pytest

from kuka import conversions
from kuka.command_log import CommandLogBuffer, CommandLogError, rows

NAMES = [f"iiwa_joint_{i}" for i in range(1, 8)]


def test_a_drained_batch_comes_back_as_the_commands_in_order():
    log = CommandLogBuffer(7)
    sent = [(100.0 + k * 1e-3, [0.1 * k + j * 1e-4 for j in range(7)]) for k in range(5)]
    for stamp, q in sent:
        log.add(stamp, q)
    stamps, positions, dropped = log.drain()
    assert dropped == 0
    assert rows(stamps, positions, 7) == [(s, tuple(q)) for s, q in sent]
    assert log.drain() == ([], [], 0)  # drained means empty


def test_a_full_buffer_keeps_the_newest_and_counts_the_rest():
    log = CommandLogBuffer(7, capacity=3)
    for k in range(5):
        log.add(float(k), [float(k)] * 7)
    stamps, _, dropped = log.drain()
    assert (stamps, dropped) == ([2.0, 3.0, 4.0], 2)


def test_concurrent_adds_are_all_kept():
    log = CommandLogBuffer(7)

    def writer(offset):
        for k in range(500):
            log.add(offset + k, [0.0] * 7)

    threads = [threading.Thread(target=writer, args=(1000 * i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    stamps, positions, dropped = log.drain()
    assert (len(stamps), len(positions), dropped) == (2000, 14000, 0)


@pytest.mark.parametrize(
    "make", [lambda: CommandLogBuffer(0), lambda: CommandLogBuffer(7, capacity=0)]
)
def test_bad_sizes_are_refused(make):
    with pytest.raises(CommandLogError):
        make()


def test_a_wrong_joint_count_is_refused_by_name():
    with pytest.raises(CommandLogError, match="6 joint values where 7"):
        CommandLogBuffer(7).add(0.0, [0.0] * 6)
    with pytest.raises(CommandLogError, match="positions"):
        rows([0.0, 1.0], [0.0] * 13, 7)


def test_the_message_holds_the_batch_and_nothing_when_empty():
    log = CommandLogBuffer(7)
    assert conversions.command_log(NAMES, log, None) is None
    log.add(5.5, [0.25] * 7)
    msg = conversions.command_log(NAMES, log, None)
    assert list(msg.joint_names) == NAMES
    assert list(msg.stamps) == [5.5] and list(msg.positions) == [0.25] * 7
    assert msg.dropped == 0
