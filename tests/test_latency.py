"""The delayed closed loop as one matrix: it is the loop, and its eigenvalues predict the runs."""

import math

import control
import numpy as np
import pytest

import diffswerve_lite as ds
from diffswerve_lite.latency import delayed_loop_matrix, delayed_loop_radius, loop_matrices, max_stable_delay

PLANT = ds.plant_model()
VARIANTS = {"plain": ds.FIRST_IMPROVED_DESIGN,
            "lqr_compensated": ds.FIRST_IMPROVED_DESIGN.replace(latency_compensation=True),
            "delay_aware": ds.FIRST_IMPROVED_DESIGN.replace(delay_aware_estimate=True),
            "improved": ds.IMPROVED_DESIGN,
            "paper": ds.PAPER_DESIGN,
            "paper_delay_aware": ds.PAPER_DESIGN.replace(delay_aware_estimate=True, dt=0.005)}


def run_loop(design, d, x0, steps, true_plant=None):
    """The package's own loop, stepped by hand with the measurement d samples late."""
    loop = design.loop(PLANT, d * design.dt)
    loop.reset(np.zeros(3))
    sampled = ds.discretize(true_plant or PLANT, design.dt)
    x, xs = np.array(x0, float), []
    for k in range(steps):
        seen = x if d == 0 else (xs[k - d] if k >= d else np.array(x0, float))
        loop.set_next_r(np.zeros(3))
        loop.correct(seen)
        loop.predict()
        xs.append(x.copy())
        x = sampled.A @ x + sampled.B @ loop.u
    return np.array(xs)


@pytest.mark.parametrize("name", VARIANTS)
@pytest.mark.parametrize("d", [0, 1, 4])
def test_matrix_is_the_loop(name, d):
    design = VARIANTS[name]
    true_plant = ds.plant_model(ds.ModuleConstants(kv=0.025))  # a wrong model too
    x0 = np.array([0.3, -0.2, 0.001]) * 1e-6  # small: no saturation even where it grows
    M = delayed_loop_matrix(PLANT, design, d * design.dt, true_plant=true_plant)
    nf = 5 if design.input_error_std else 3
    z = np.concatenate([x0, np.tile(x0, d), np.zeros(2 * d), np.zeros(nf)])  # x, x line, u line, filter
    assert M.shape == (len(z), len(z))
    ours = []
    for _ in range(25):
        ours.append(z[:3])
        z = M @ z
    theirs = run_loop(design, d, x0, 25, true_plant)
    scale = np.abs(theirs).max(axis=0)
    np.testing.assert_allclose(np.array(ours) / scale, theirs / scale, atol=1e-9)


@pytest.mark.slow  # a bisection per design
def test_stability_boundaries():
    # The first improved loop (velocity gain 0.99994) is unstable with any delay, compensated by
    # WPILib or not; the delay-aware estimate keeps it stable over every delay searched; the
    # shipped design (a slow input-error estimate) and the gentle paper loop tolerate delays.
    # In seconds, searched in whole loop periods (up to max_delay = 0.2 s by default).
    assert max_stable_delay(PLANT, VARIANTS["plain"]) == 0.0
    assert max_stable_delay(PLANT, VARIANTS["lqr_compensated"]) == 0.0
    assert max_stable_delay(PLANT, VARIANTS["delay_aware"], max_delay=0.4) == pytest.approx(0.4)
    assert max_stable_delay(PLANT, ds.FIRST_IMPROVED_DESIGN.replace(dt=0.005)) == 0.0
    assert max_stable_delay(PLANT, ds.IMPROVED_DESIGN) == pytest.approx(4 * 0.02)  # issue 26's retune
    assert max_stable_delay(PLANT, ds.SECOND_IMPROVED_DESIGN) == pytest.approx(5 * 0.02)  # the one before
    assert max_stable_delay(PLANT, ds.PAPER_DESIGN) == pytest.approx(0.2)
    # None: not even an up-to-date measurement is stable (the first improved design on a module whose
    # K_a is 30 % below the model's: issue 17).
    light = ds.plant_model(ds.ModuleConstants(ka=0.0007))
    assert delayed_loop_radius(PLANT, ds.FIRST_IMPROVED_DESIGN, true_plant=light) >= 1.0
    assert max_stable_delay(PLANT, ds.FIRST_IMPROVED_DESIGN, true_plant=light) is None


@pytest.mark.parametrize("name, delay, unstable", [("plain", 0.02, True), ("lqr_compensated", 0.02, True),
                                                   ("delay_aware", 0.02, False), ("plain", 0.0, False),
                                                   ("improved", 0.02, False)])
def test_eigenvalues_predict_the_long_run(name, delay, unstable):
    """An eigenvalue outside the unit circle is a run that ends far off in a saturated cycle."""
    design = VARIANTS[name]
    assert (delayed_loop_radius(PLANT, design, delay) > 1.0) == unstable
    r = ds.profiled_turn(ds.ModuleConstants(), design.dt, math.pi / 2, hold=3.0)
    run = ds.simulate(PLANT, r, design, measurement_delay=delay, seed=0)
    tail = run.x[-50:]
    wheel = np.abs((tail[:, 0] - tail[:, 1]) / 2).max()
    saturated = np.isclose(np.abs(run.u[-50:]).max(axis=1), 12.0).mean()
    if unstable:
        assert wheel > 50.0 and saturated > 0.5
    else:
        assert wheel < 1.0 and saturated == 0.0


def test_bad_input():
    with pytest.raises(TypeError, match="design must be a Design"):
        delayed_loop_matrix(PLANT, {"dt": 0.02})
    with pytest.raises(ValueError, match="whole number of loop periods"):
        delayed_loop_matrix(PLANT, ds.PAPER_DESIGN, 0.013)
    with pytest.raises(ValueError, match=r"max_delay must be from 0 to MAX_DELAY_STEPS = 250 loop periods"):
        max_stable_delay(PLANT, ds.PAPER_DESIGN, max_delay=10**6)
    with pytest.raises(ValueError, match=r"max_delay must be from 0 to MAX_DELAY_STEPS"):
        max_stable_delay(PLANT, ds.PAPER_DESIGN, max_delay=-0.02)
    # Whole periods up to max_delay: 0.03 s at 20 ms searches 0 and 1 period; any dt works with the default.
    assert max_stable_delay(PLANT, ds.PAPER_DESIGN, max_delay=0.03) == pytest.approx(0.02)
    assert max_stable_delay(PLANT, ds.PAPER_DESIGN.replace(dt=0.03)) == pytest.approx(0.18)  # 6 periods of 30 ms
    loop = ds.PAPER_DESIGN.loop(PLANT)
    A, B = np.array(PLANT.A)[None], np.array(PLANT.B)[None]
    for args, error, match in (((A, B, [-0.02]), ValueError, "measurement_age must hold ages from 0"),
                               ((A, B, [6.0]), ValueError, "measurement_age must hold ages from 0"),
                               ((A, B, [np.nan]), ValueError, "measurement_age must hold only finite"),
                               ((A, B[:, :2], [0.0]), ValueError, r"must have shapes \(P, 3, 3\)"),
                               ((A, B, [0.0, 0.0]), ValueError, r"must have shapes")):
        with pytest.raises(error, match=match):
            loop_matrices(loop, *args)
    with pytest.raises(TypeError, match="loop must be a StateSpaceLoop"):
        loop_matrices(ds.PAPER_DESIGN, A, B, [0.0])
    one_state = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0]], [[0.0, 0.0]])
    with pytest.raises(ValueError, match=r"true_plant must have the same numbers .* got \(1, 2, 1\)"):
        delayed_loop_matrix(PLANT, ds.PAPER_DESIGN, true_plant=one_state)


@pytest.mark.parametrize("call, match", [
    (lambda: max_stable_delay(PLANT, VARIANTS["delay_aware"], max_delay=4.0),
     r"max_delay = 4.0 s and a delay-aware estimate \(up to 201 delayed loops\) would take about \d+ s"),
    (lambda: max_stable_delay(PLANT, ds.PAPER_DESIGN, max_delay=4.0), r"max_delay = 4.0 s \(up to 201"),
    (lambda: delayed_loop_radius(PLANT, VARIANTS["delay_aware"], 200 * 0.02), r"measurement_delay = 4.0 s \(200"),
])
def test_delay_searches_too_big_are_refused_before_they_start(call, match):
    import time
    start = time.process_time()
    with pytest.raises(ValueError, match=match) as error:
        call()
    assert time.process_time() - start < 0.5
    assert "more than the bound of 10 s" in str(error.value)
