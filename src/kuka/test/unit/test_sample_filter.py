"""Glitches in the pose streams are dropped and counted (kuka.sample_filter)."""

import math

import pytest

from kuka.sample_filter import REASONS, SampleFilter, SampleFilterError

UNIT = (0.0, 0.0, 0.0, 1.0)
P = (0.01, 0.02, 0.03)


def test_a_valid_stream_passes_and_a_glitch_is_dropped_with_its_reason():
    f = SampleFilter(0.005, ("sigma7_base",))
    glitches = {
        "non_finite": dict(position=(math.nan, 0.0, 0.0)),
        "bad_quaternion": dict(quaternion=(0.0, 0.0, 0.0, 0.0)),
        "wrong_frame": dict(frame_id="world"),
        "too_old": dict(age=0.02),
        "too_new": dict(age=-0.02),
    }
    t = 100.0
    for reason, glitch in glitches.items():
        t += 0.001
        assert f.accept(t, t, "sigma7_base", P, UNIT)  # the stream goes on around the glitch
        t += 0.001
        sample = dict(position=P, quaternion=UNIT, frame_id="sigma7_base", age=0.0) | glitch
        accepted = f.accept(  # the stamp is new; the receiver's clock sets the age
            t, t + sample["age"], sample["frame_id"], sample["position"], sample["quaternion"]
        )
        assert not accepted, reason
        assert f.counts[reason] == 1
        assert f.last_reason.startswith(reason)
    assert f.accepted == len(glitches)
    assert f.dropped == len(glitches)


def test_out_of_order_and_repeated_stamps_are_dropped():
    f = SampleFilter(0.005, ("sigma7_base",))
    assert f.accept(10.000, 10.001, "sigma7_base", P, UNIT)
    assert not f.accept(9.999, 10.001, "sigma7_base", P, UNIT)  # older than the last one
    assert not f.accept(10.000, 10.001, "sigma7_base", P, UNIT)  # the same again
    assert f.accept(10.001, 10.002, "sigma7_base", P, UNIT)
    assert f.counts["out_of_order"] == 2


def test_a_slightly_denormalised_quaternion_passes_a_scaled_one_does_not():
    f = SampleFilter(1.0, ("sigma7_base",))
    assert f.accept(1.0, 1.0, "sigma7_base", P, (0.0, 0.0, 0.0, 1.001))
    assert not f.accept(2.0, 2.0, "sigma7_base", P, (0.0, 0.0, 0.0, 2.0))
    assert set(f.counts) == set(REASONS)


@pytest.mark.parametrize("age", [0.0, -1.0, 100.0, "5 ms", True, math.nan])
def test_max_sample_age_is_validated(age):
    with pytest.raises(SampleFilterError, match="max_sample_age"):
        SampleFilter(age, ("sigma7_base",))
