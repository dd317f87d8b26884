"""The envelope notebook 07 states, asserted over its whole sweep (not one point)."""

import math

import numpy as np
import pytest

import diffswerve_lite as ds
from diffswerve_lite.envelope import settling_band, turn_envelope

SETS = (ds.ModuleConstants(), ds.ModuleConstants(kv=0.02, ka=0.003, turn_ratio=1 / 20),
        ds.ModuleConstants(kv=0.03, ka=0.0005, turn_ratio=-1 / 15))
DTS = (0.005, 0.01, 0.02)
DEGREES = np.array([5, 20, 45, 90, 180])
FRACTIONS = (0.0, 0.25, 0.5, 0.75)


@pytest.fixture(scope="module")
def envelope():
    return turn_envelope(SETS, DTS, np.radians(DEGREES), FRACTIONS)  # the notebook's sweep


def test_no_ratio_below_one_and_every_turn_settles(envelope):
    assert np.isfinite(envelope.settle).all()
    assert envelope.ratio.min() >= 1.0 and envelope.ratio_held.min() >= 1.0
    assert (envelope.held_limit >= envelope.band_limit).all()


# The shipped design since issue 17 (a slow input-error estimate, robust over the uncertainty set)
# and a settling time that needs theta, both mode speeds and the input settled: the envelope as it
# now is. The first improved design was within 1.25x here, on theta alone.
def test_at_rest_the_free_limit_is_the_held_one(envelope):
    """turn_envelope takes band_limit = held_limit at wheel speed 0 (the same LP in exact arithmetic);
    here the free turn is solved at every such point of the sweep and must give the same time."""
    for (i, j, k), held in np.ndenumerate(envelope.held_limit[..., 0]):
        angle = math.radians(DEGREES[k])
        free = ds.time_optimal_turn(SETS[i], DTS[j], angle, band=settling_band(angle)).time
        assert free == held == envelope.band_limit[i, j, k, 0], (i, j, k)
    for c, dt, angle, voltage in ((SETS[0], 0.02, 1.0, 12.0), (SETS[2], 0.005, -2.5, 9.0), (SETS[1], 0.01, 0.3, 12.0)):
        for band in (0.0, 0.05):  # the exact turn too, and a wider band
            times = [ds.time_optimal_turn(c, dt, angle, band=band, max_voltage=voltage, hold_wheel_speed=held).time
                     for held in (False, True)]
            assert times[0] == times[1], (c, dt, angle, band)


def test_within_150_at_rest_for_turns_of_45_degrees_and_more(envelope):
    assert envelope.ratio[:, :, DEGREES >= 45, 0].max() <= 1.5


def test_within_150_of_the_held_limit_at_every_wheel_speed_for_turns_of_90_degrees_and_more(envelope):
    assert envelope.ratio_held[:, :, DEGREES >= 90, :].max() <= 1.5
    assert envelope.ratio_held[:, :, DEGREES >= 90, 2:].max() <= 1.3  # at 50 and 75 % of free speed


def test_far_from_the_free_limit_when_the_wheel_spins_fast(envelope):
    big = DEGREES >= 20
    assert envelope.ratio[:, :, big, 2].min() >= 1.5  # 50 % of free speed
    assert envelope.ratio[:, :, big, 3].min() >= 2.0  # 75 %
    # The cause is voltage: holding the wheel leaves max_voltage - kv w for the turn.
    assert (envelope.held_limit[:, :, big, 3] >= 1.8 * envelope.band_limit[:, :, big, 3]).all()


def test_small_turns_lose_whole_samples(envelope):
    dts = np.array(DTS)[None, :, None, None]
    samples_late = (envelope.settle - 1.5 * envelope.held_limit) / dts
    assert samples_late.max() <= 1.0 + 1e-9
    assert envelope.ratio[:, :, DEGREES <= 20, :2].max() <= 2.0


def test_a_relative_band_alone_is_inside_the_noise_for_small_turns():
    # theta's estimate jitters by about 0.008 rad; 2 % of 5 degrees is 0.0017 rad.
    assert settling_band(math.radians(5)) == pytest.approx(0.01 / math.radians(5))
    assert settling_band(math.pi) == 0.02
    tiny = turn_envelope(SETS[:1], (0.005, 0.01), [math.radians(5)], (0.0,), floor=0.0, trials=10)
    assert np.isinf(tiny.settle).all()


def test_bad_input():
    with pytest.raises(ValueError, match="fractions must be in"):
        turn_envelope(fractions=(1.0,))
    with pytest.raises(ValueError, match="the sweep must have"):
        turn_envelope(angles=())
    with pytest.raises(TypeError, match="design must be a Design"):
        turn_envelope(design="improved")
