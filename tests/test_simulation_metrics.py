"""The settled-turn metric's edges (issue 28, "Metrics"): what ``turn_settled_mask`` and its growth
check can and cannot see, each shown on a run."""

import dataclasses
import math

import numpy as np

import diffswerve_lite as ds
from diffswerve_lite import simulation

PAPER = ds.ModuleConstants()
ANGLE = math.pi / 2
TURN = ds.profiled_turn(PAPER, 0.02, ANGLE, hold=3.0)


def settling(steps, design=ds.IMPROVED_DESIGN):
    run = ds.simulate(ds.plant_model(PAPER), TURN[:steps], design, seed=1)
    return simulation.turn_settling_time(run, ANGLE)


def test_a_run_that_enters_the_bands_just_before_its_end_is_not_settled():
    """It was called settled with 6-7 samples inside the bands before the run ended (notebook 07's retuned
    Bryson design, 0.56 s in a 0.68 s run)."""
    settled = settling(len(TURN))
    assert math.isfinite(settled)
    entered = int(round(settled / 0.02))  # the sample from which the full run stays inside
    held = round(simulation.SETTLE_HOLD / 0.02)  # 10 samples at 20 ms
    for samples in (1, 7, held - 1):
        assert settling(entered + samples) == math.inf, samples
    for samples in (held, held + 10):
        assert settling(entered + samples) == settled, samples


def test_the_hold_is_in_seconds_at_any_loop_period():
    design = ds.IMPROVED_DESIGN.replace(dt=0.005)
    turn = ds.profiled_turn(PAPER, 0.005, ANGLE, hold=2.0)
    full = ds.simulate(ds.plant_model(PAPER), turn, design, seed=1)
    settled = simulation.turn_settling_time(full, ANGLE)
    entered = int(round(settled / 0.005))
    for samples, expected in ((39, math.inf), (40, settled)):  # 0.2 s = 40 samples at 5 ms
        run = ds.simulate(ds.plant_model(PAPER), turn[:entered + samples], design, seed=1)
        assert simulation.turn_settling_time(run, ANGLE) == expected, samples


def growing(run, ratio_per_quarter, start=0.5):
    """``run`` with a period-2 oscillation of the wheel's mode added, its amplitude (motor rad/s) growing
    by ``ratio_per_quarter`` per quarter of the run: an unstable mode still inside the speed band."""
    steps = run.x.shape[1]
    amplitude = start * ratio_per_quarter ** (np.arange(steps) / (steps // 4))
    wobble = amplitude * (-1.0) ** np.arange(steps)
    x = run.x.copy()
    x[..., 0] += wobble
    x[..., 1] -= wobble
    return dataclasses.replace(run, x=x)


def test_the_growth_check_sees_fast_growth_and_not_slow_growth():
    """What the growth check can and cannot see, on the same settled run: 1.5x per quarter is caught;
    1.08x-1.15x per quarter, ending inside the bands, is called settled (the eigenvalues see it)."""
    run = ds.simulate(ds.plant_model(PAPER), TURN, ds.IMPROVED_DESIGN, seed=1, trials=5)
    assert ds.turn_summary(run, ANGLE).settled and not simulation.still_growing(run)
    fast = growing(run, 1.5)
    assert simulation.still_growing(fast) and not ds.turn_summary(fast, ANGLE).settled
    for ratio in (1.08, 1.15):
        slow = growing(run, ratio)
        end = np.abs((slow.x[..., 0] - slow.x[..., 1]) / 2)[:, -10:].max()
        assert simulation.GROWTH_FLOOR < end < simulation.SPEED_BAND  # above the floor, inside the band
        assert not simulation.still_growing(slow) and ds.turn_summary(slow, ANGLE).settled, ratio  # the limit


def test_notebook_07s_short_runs_keep_their_verdicts_but_the_late_entry():
    """Notebook 07's 0.66-0.68 s runs: the shipped design holds the bands 20 samples and stays settled; the
    retuned Bryson design entered them 6 samples before the end and is not settled."""
    spin = 0.25 * PAPER.free_speed()
    spin_turn = ds.profiled_turn(PAPER, 0.02, ANGLE, wheel_speed=spin)
    held = np.tile([spin, -spin, ANGLE], (len(spin_turn), 1))
    for reference, design, settled in ((spin_turn, ds.IMPROVED_DESIGN, True),
                                       (held, ds.Design(x_max=(20.0, 20.0, 0.005)), False)):
        runs = ds.simulate(ds.plant_model(PAPER), reference, design, trials=20, seed=0)
        assert ds.turn_summary(runs, ANGLE, spin).settled is settled
