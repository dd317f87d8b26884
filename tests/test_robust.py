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
    worst = worst_overshoot = 0.0
    for corner in robust.UNCERTAINTY.corners():
        truth = robust.true_constants(PAPER, ka_common=corner["ka_common"],
                                      ka_differential=corner["ka_differential"], kv=corner["kv"], ks=corner["ks"])
        run = ds.simulate(PLANT, TURN, ds.IMPROVED_DESIGN, true_plant=ds.FrictionPlant(truth), trials=3,
                          measurement_delay=corner["measurement_age_steps"] * 0.02)
        summary = ds.turn_summary(run, ANGLE)
        assert summary.settled and summary.final_peak_voltage < 1.0, (corner, summary)
        worst = max(worst, summary.settling_time)
        worst_overshoot = max(worst_overshoot, summary.overshoot)
    assert worst < 1.75 and worst_overshoot < 27.0, (worst, worst_overshoot)  # 1.66 s, 25.6 % measured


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


HEAVY_STEERING = dict(ka_common=3.0, ka_differential=0.3, kv=0.8)  # the worst corner of both shipped designs


def heavy_steering_turn(design, reference):
    truth = robust.true_constants(PAPER, **HEAVY_STEERING)
    run = ds.simulate(PLANT, reference, design, true_plant=ds.FrictionPlant(truth), trials=3, measurement_delay=0.02)
    return ds.turn_summary(run, ANGLE)


def loop_mode(design):
    """(Hz, damping ratio) of the slowest lightly damped pair of the loop at the heavy-steering corner."""
    truth = ds.coupled_plant_model(robust.true_constants(PAPER, **HEAVY_STEERING))
    z = np.linalg.eigvals(ds.delayed_loop_matrix(PLANT, design, 0.02, true_plant=truth))
    pair = max((p for p in z if p.imag > 1e-9), key=abs)
    s = np.log(pair) / 0.02
    return s.imag / (2 * math.pi), -s.real / abs(s)


def test_the_heavy_steering_overshoot_is_a_loop_mode_not_the_12_v_limit():
    """The previous design overshoots 43 % where steering is 3x heavier than the model. Notebook 08 and
    the robot header blamed the reference, planned on the model, for asking more than 12 V can give.
    Change that one thing, a reference planned on the heavy module's own K_a and K_v (feasible there),
    and the overshoot stays (46 %): it comes from a lightly damped loop mode, 1.3 Hz, damping 0.2.
    The shipped design's mode is 1.6 Hz, as lightly damped: 26 % on the model's reference, 41 % on
    the feasible one."""
    design = ds.SECOND_IMPROVED_DESIGN
    truth = robust.true_constants(PAPER, **HEAVY_STEERING)
    feasible = ds.profiled_turn(ds.ModuleConstants(kv=truth.kv, ka=truth.ka_common), 0.02, ANGLE, hold=3.0)
    planned_on_model, planned_on_truth = heavy_steering_turn(design, TURN), heavy_steering_turn(design, feasible)
    assert planned_on_model.overshoot > 40.0 and planned_on_truth.overshoot > 40.0, (planned_on_model, planned_on_truth)
    frequency, damping = loop_mode(design)
    assert 1.2 < frequency < 1.4 and damping < 0.25, (frequency, damping)
    # the shipped design's mode is faster, as lightly damped, and its turn settles sooner with less overshoot
    frequency, damping = loop_mode(ds.IMPROVED_DESIGN)
    assert 1.5 < frequency < 1.7 and damping < 0.25, (frequency, damping)
    shipped = heavy_steering_turn(ds.IMPROVED_DESIGN, TURN)
    assert shipped.overshoot < 27.0 and shipped.settling_time < planned_on_model.settling_time - 0.5, shipped
    assert heavy_steering_turn(ds.IMPROVED_DESIGN, feasible).overshoot > shipped.overshoot


CANDIDATES = {  # issue 26's candidates, over the same set
    "second (shipped before)": ds.SECOND_IMPROVED_DESIGN,
    "x_max 0.2, input_error_std 0.5": ds.SECOND_IMPROVED_DESIGN.replace(x_max=(0.2, 0.2, 0.002),
                                                                        input_error_std=(0.5, 0.5)),
    "meas_std 0.5": ds.IMPROVED_DESIGN.replace(meas_std=(0.5, 0.5, 0.01)),
    "shipped (the issue's retune)": ds.IMPROVED_DESIGN,
}


def test_the_shipped_design_against_the_other_candidates():
    """Worst radius on the 9 x 9 x 3 x 3 grid / worst of the 32 simulated corners (3 trials):
    second 0.968 / 2.34 s / 43 %; x_max 0.2 with input_error_std 0.5 0.954 / 1.60 s / 16 % but it
    hunts in the robot code (tests/test_robot.py); meas_std 0.5 0.958 / 1.58 s / 13 % but at a cliff
    (input_error_std 0.4 or meas_std 0.4 is unstable); shipped 0.958 / 1.66 s / 26 %, with
    input_error_std 0.5 still 0.958."""
    radius = {name: robust.robust_stability(PAPER, design, points=9).worst_radius
              for name, design in CANDIDATES.items()}
    shipped = radius["shipped (the issue's retune)"]
    assert shipped < radius["second (shipped before)"] and shipped < 0.96, radius
    cliff = CANDIDATES["meas_std 0.5"]
    assert robust.robust_stability(PAPER, cliff.replace(input_error_std=(0.4, 0.4)), points=9).worst_radius > 1.0
    assert robust.robust_stability(PAPER, cliff.replace(meas_std=(0.4, 0.4, 0.01)), points=9).worst_radius > 1.0
    margin = ds.IMPROVED_DESIGN.replace(input_error_std=(0.5, 0.5))
    assert robust.robust_stability(PAPER, margin, points=9).worst_radius < 0.96
    worst = {name: heavy_steering_turn(design, TURN) for name, design in CANDIDATES.items()}
    assert worst["shipped (the issue's retune)"].settling_time < worst["second (shipped before)"].settling_time - 0.5
    assert worst["shipped (the issue's retune)"].overshoot < worst["second (shipped before)"].overshoot - 15.0


def test_robust_stability_is_centred_on_an_identified_coupled_model():
    """A CoupledConstants is the centre of the set: its nominal radius is the loop on itself, and the
    design's loop is built on coupled_plant_model of it."""
    identified = ds.CoupledConstants(kv=0.0235, ka_common=0.0006, ka_differential=0.0021)
    report = robust.robust_stability(identified, ds.IMPROVED_DESIGN, points=3)
    loop = ds.IMPROVED_DESIGN.loop(ds.coupled_plant_model(identified))
    truth = ds.coupled_plant_model(identified)
    assert report.nominal_radius == pytest.approx(ds.delayed_loop_radius(
        ds.coupled_plant_model(identified), ds.IMPROVED_DESIGN, 0.0, true_plant=truth), rel=1e-10)
    assert np.allclose(ds.IMPROVED_DESIGN.loop(identified).controller.K, loop.controller.K)
    # the paper's model as a ModuleConstants and as the equal CoupledConstants: one check
    same = ds.CoupledConstants(kv=PAPER.kv, ka_common=PAPER.ka, ka_differential=PAPER.ka, turn_ratio=PAPER.turn_ratio)
    assert robust.robust_stability(same, ds.IMPROVED_DESIGN, points=3) == robust.robust_stability(
        PAPER, ds.IMPROVED_DESIGN, points=3)


def test_retune_finds_a_robust_design_for_a_failing_one_and_says_what_to_change():
    """The first improved design fails the check; retune's table shows the trade-off and its advice
    names the settings that make it pass (checked: the best is stable and settles at its corners)."""
    result = robust.retune(PAPER, ds.FIRST_IMPROVED_DESIGN, velocity_tolerances=(0.2, 1.0),
                           input_error_stds=(0.5, 5.0), velocity_meas_stds=(1.0,))
    first = result.candidates[0]
    assert first.design == ds.FIRST_IMPROVED_DESIGN and not first.passes and first.worst_radius > 1.0
    best = result.best
    assert best is not None and best.passes and best.design.input_error_std != (5.0, 5.0)
    assert robust.robust_stability(PAPER, best.design, points=9).stable
    assert "change" in result.advice() and "input_error_std" in result.advice()
    table = str(result)
    assert "<- best" in table and "radius" in table and len(table.splitlines()) == len(result.candidates) + 2
    assert all(c.passes == (c.worst_radius < 1.0 and math.isfinite(c.worst_settling)) for c in result.candidates)


def test_retune_keeps_a_design_that_is_already_best():
    result = robust.retune(PAPER, ds.IMPROVED_DESIGN, velocity_tolerances=(1.0,), input_error_stds=(0.1,),
                           velocity_meas_stds=(1.0,))  # the candidates: shipped and the previous design
    assert [c.design for c in result.candidates] == [ds.IMPROVED_DESIGN, ds.SECOND_IMPROVED_DESIGN]
    assert result.best.design == ds.IMPROVED_DESIGN and "keep it" in result.advice()


def test_retune_bounds_its_cost_before_it_starts():
    with pytest.raises(ValueError, match="MAX_SECONDS"):
        robust.retune(PAPER, velocity_tolerances=(0.1, 0.2, 0.3, 1.0), input_error_stds=(0.1, 0.3, 1.0),
                      velocity_meas_stds=(0.5, 1.0))
    with pytest.raises(ValueError, match="velocity_tolerances"):
        robust.retune(PAPER, velocity_tolerances=(0.0,))
    with pytest.raises(TypeError, match="design must be a Design"):
        robust.retune(PAPER, "improved")


def test_shared_loops_give_the_radii_of_freshly_built_ones():
    # latency.shared_loop builds a design's loop once per (design, delay it uses, plant): the radii from it equal,
    # bit for bit, those of a loop built afresh for each call, and only a delay-aware design gets one per delay.
    from diffswerve_lite.latency import loop_matrices, shared_loop
    constants = ds.ModuleConstants()
    plant = ds.plant_model(constants)
    for design in (ds.IMPROVED_DESIGN, ds.FIRST_IMPROVED_DESIGN.replace(delay_aware_estimate=True),
                   ds.IMPROVED_DESIGN.replace(latency_compensation=True)):
        for steps in (0, 1, 3):
            delay = steps * design.dt
            fresh = design.loop(plant, delay)
            A, B = np.asarray(plant.A, float)[None], np.asarray(plant.B, float)[None]
            expected = np.abs(np.linalg.eigvals(loop_matrices(fresh, A, B, [delay])[0])).max()
            assert ds.delayed_loop_radius(plant, design, delay) == expected
            assert np.array_equal(shared_loop(design, plant, delay).controller.K, fresh.controller.K)
        changes_with_delay = design.latency_compensation or design.delay_aware_estimate
        assert (shared_loop(design, plant, 0.0) is shared_loop(design, plant, 2 * design.dt)) != changes_with_delay
    grid = ds.UNCERTAINTY.grid(2)
    fresh = ds.IMPROVED_DESIGN.loop(plant)
    a = constants.ka * grid["ka_common"]
    b = constants.ka * grid["ka_differential"]
    kv = constants.kv * grid["kv"]
    M_inv = np.empty((a.size, 2, 2))
    M_inv[:, 0, 0] = M_inv[:, 1, 1] = (1 / a + 1 / b) / 2
    M_inv[:, 0, 1] = M_inv[:, 1, 0] = (1 / a - 1 / b) / 2
    A = np.zeros((a.size, 3, 3))
    A[:, :2, :2] = -kv[:, None, None] * M_inv
    A[:, 2, :2] = constants.turn_ratio / 2
    B = np.zeros((a.size, 3, 2))
    B[:, :2] = M_inv
    expected = np.abs(np.linalg.eigvals(loop_matrices(fresh, A, B, grid["measurement_age_steps"] * 0.02))).max(axis=-1)
    assert np.array_equal(ds.loop_radii(constants, ds.IMPROVED_DESIGN, **grid), expected)
    with pytest.raises(TypeError, match="design"):
        shared_loop("no design", plant)
