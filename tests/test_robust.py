"""Robust stability (diffswerve_lite.robust) and the turn metrics that must see a failure."""

import math

import control
import numpy as np
import pytest

import diffswerve_lite as ds
from diffswerve_lite import robust

PAPER = ds.ModuleConstants()
PLANT = ds.plant_model(PAPER)
ANGLE = math.pi / 2
TURN = ds.profiled_turn(PAPER, 0.02, ANGLE, hold=3.0)


def coupled_run(design, ratio, **scenario):
    truth = ds.FrictionPlant(ds.CoupledConstants.from_mode_ratio(ratio))
    return ds.simulate(PLANT, TURN, design, true_plant=truth, trials=3, **scenario)


def test_the_metric_sees_the_limit_cycle_theta_alone_misses():
    """The first improved design at mode ratio 2: theta at the samples stays in its band while the
    motors swing at 12 V. The old theta-only settling time calls it settled; the turn metric does not."""
    run = coupled_run(ds.FIRST_IMPROVED_DESIGN, 2.0)
    theta_only = max(ds.settling_time(run.t, trial[:, 2], ANGLE) for trial in run.x)
    summary = ds.turn_summary(run, ANGLE)
    assert math.isfinite(theta_only) and theta_only < 0.5  # what the old metric reported
    assert not summary.settled and math.isinf(summary.settling_time)
    assert summary.final_peak_voltage == pytest.approx(12.0) and summary.final_common_speed > 100.0
    # ... and the same metric passes a turn that did settle
    good = ds.turn_summary(coupled_run(ds.FIRST_IMPROVED_DESIGN, 1.0), ANGLE)
    assert good.settled and good.settling_time < 0.5 and good.final_peak_voltage < 1.0


def test_a_turn_that_never_arrives_is_not_settled():
    run = ds.simulate(PLANT, TURN, ds.PAPER_DESIGN.replace(max_voltage=0.5))
    summary = ds.turn_summary(run, ANGLE)
    assert not summary.settled and summary.final_angle_error > 0.5


def test_loop_radii_is_delayed_loop_radius_on_each_plant():
    ratios = np.array([0.5, 1.0, 2.0, 3.0])
    ours = robust.loop_radii(PAPER, ds.FIRST_IMPROVED_DESIGN, ka_common=1 / np.sqrt(ratios),
                             ka_differential=np.sqrt(ratios), measurement_age_steps=1.0)
    for ratio, radius in zip(ratios, ours):
        true_plant = ds.coupled_plant_model(ds.CoupledConstants.from_mode_ratio(ratio))
        assert radius == pytest.approx(ds.delayed_loop_radius(PLANT, ds.FIRST_IMPROVED_DESIGN, 0.02,
                                                              true_plant=true_plant), rel=1e-10)


@pytest.mark.parametrize("age, stable", [(0.3, True), (0.6, False)])
def test_a_fractional_age_radius_predicts_the_run(age, stable):
    """The first improved design loses stability at a measurement about 0.425 periods old
    (8.5 ms at 20 ms): the radius says so, and the linear simulation with that age agrees."""
    radius = float(robust.loop_radii(PAPER, ds.FIRST_IMPROVED_DESIGN, measurement_age_steps=age))
    assert (radius < 1.0) == stable
    run = ds.simulate(PLANT, TURN, ds.FIRST_IMPROVED_DESIGN, measurement_delay=age * 0.02, trials=3)
    assert ds.turn_summary(run, ANGLE).settled == stable


def test_the_first_improved_design_fails_where_the_issue_says():
    first = ds.FIRST_IMPROVED_DESIGN
    assert robust.loop_radii(PAPER, first, ka_common=0.785, ka_differential=0.785) > 1.0
    assert robust.loop_radii(PAPER, first, ka_common=0.79, ka_differential=0.79) < 1.0
    assert robust.loop_radii(PAPER, first, measurement_age_steps=0.43) > 1.0
    assert robust.loop_radii(PAPER, first, measurement_age_steps=0.42) < 1.0
    assert not robust.robust_stability(PAPER, first).stable
    # The same LQR without the input-error state is stable over the whole set.
    assert robust.robust_stability(PAPER, first.replace(input_error_std=None)).stable


@pytest.mark.parametrize("dt", [0.005, 0.01, 0.02])
def test_the_shipped_design_is_stable_over_the_whole_set(dt):
    report = robust.robust_stability(PAPER, ds.IMPROVED_DESIGN.replace(dt=dt), points=9)
    assert report.stable and report.stable_share == 1.0, report
    assert report.worst_radius < 0.99


def test_the_shipped_design_settles_at_every_corner():
    """Nonlinear runs at every corner of the set (friction, saturation, measurement noise, age):
    every one settles, theta, both mode speeds and the input; none ends in a limit cycle."""
    worst = 0.0
    for corner in robust.UNCERTAINTY.corners():
        truth = robust.true_constants(PAPER, ka_common=corner["ka_common"],
                                      ka_differential=corner["ka_differential"], kv=corner["kv"], ks=corner["ks"])
        run = ds.simulate(PLANT, TURN, ds.IMPROVED_DESIGN, true_plant=ds.FrictionPlant(truth), trials=3,
                          measurement_delay=corner["measurement_age_steps"] * 0.02)
        summary = ds.turn_summary(run, ANGLE)
        assert summary.settled and summary.final_peak_voltage < 1.0, (corner, summary)
        worst = max(worst, summary.settling_time)
    assert worst < 2.5


def test_no_steady_theta_error_from_one_motor_or_from_friction():
    """What the input-error state is for, kept: a constant voltage error on one motor (its K_v
    20 % off while the wheel spins) or K_s = 0.3 V leaves no steady theta error, where the same
    design without the state does (sensor noise off, so that the end state is the steady state)."""
    spin = 0.25 * PAPER.free_speed()
    A = np.array(PLANT.A)
    A[0, 0] *= 1.2  # only the top motor's back-EMF
    scenarios = {"top kv x1.2": (control.ss(A, PLANT.B, PLANT.C, PLANT.D), spin),
                 "ks 0.3 V": (ds.FrictionPlant(ds.CoupledConstants(ks=0.3)), 0.0)}
    for name, (truth, w) in scenarios.items():
        turn = ds.profiled_turn(PAPER, 0.02, ANGLE, wheel_speed=w, hold=6.0)
        errors = {}
        without = ds.IMPROVED_DESIGN.replace(input_error_std=None)
        for label, design in (("with", ds.IMPROVED_DESIGN), ("without", without)):
            run = ds.simulate(PLANT, turn, design, true_plant=truth, x0=[w, -w, 0.0], sensor_std=(1e-9,) * 3)
            errors[label] = abs(run.x[-1, 2] - ANGLE)
        assert errors["with"] < 1e-4 and errors["without"] > 0.01, (name, errors)


def test_bad_input():
    with pytest.raises(ValueError, match="ka_common must be"):
        robust.UncertaintySet(ka_common=(3.0, 0.3))
    with pytest.raises(ValueError, match="measurement_age_steps must be"):
        robust.UncertaintySet(measurement_age_steps=(-1.0, 1.0))
    with pytest.raises(ValueError, match="kv must hold positive finite factors"):
        robust.loop_radii(PAPER, ds.IMPROVED_DESIGN, kv=[1.0, 0.0])
    with pytest.raises(ValueError, match="must broadcast together"):
        robust.loop_radii(PAPER, ds.IMPROVED_DESIGN, kv=[1.0, 1.1], measurement_age_steps=[0.0, 0.5, 1.0])
    with pytest.raises(TypeError, match="model must be a ModuleConstants or a CoupledConstants"):
        robust.loop_radii("paper", ds.IMPROVED_DESIGN)
    with pytest.raises(TypeError, match="uncertainty must be an UncertaintySet"):
        robust.robust_stability(PAPER, ds.IMPROVED_DESIGN, {"kv": (0.8, 1.2)})


def test_a_mode_still_growing_inside_the_bands_is_not_settled():
    """A controls reviewer's case: the first improved design with the differential K_a 24 % low has
    radius 1.016; in a 3 s run the wheel's period-2 mode is still inside the bands, growing."""
    truth = robust.true_constants(PAPER, ka_differential=0.76)
    assert robust.loop_radii(PAPER, ds.FIRST_IMPROVED_DESIGN, ka_differential=0.76) > 1.0
    run = ds.simulate(PLANT, TURN, ds.FIRST_IMPROVED_DESIGN, true_plant=ds.FrictionPlant(truth), trials=5)
    assert np.abs((run.x[..., 0] - run.x[..., 1]) / 2).max(axis=0)[-10:].max() < 10.0  # inside the speed band
    assert ds.simulation.still_growing(run) and not ds.turn_summary(run, ANGLE).settled
    # ... while the shipped design on the same module, with the same noise, is not flagged
    shipped = ds.simulate(PLANT, TURN, ds.IMPROVED_DESIGN, true_plant=ds.FrictionPlant(truth), trials=5)
    assert not ds.simulation.still_growing(shipped) and ds.turn_summary(shipped, ANGLE).settled
