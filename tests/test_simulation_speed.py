"""simulate's shortcuts change no number: a one-trial run steps as vectors, and a design's loop is built once
(issue 30)."""

import numpy as np
import pytest

from diffswerve_lite import simulation
from diffswerve_lite.coupled import CoupledConstants, FrictionPlant, coupled_plant_model
from diffswerve_lite.design import FIRST_IMPROVED_DESIGN, IMPROVED_DESIGN, PAPER_DESIGN
from diffswerve_lite.model import discretize, plant_model
from diffswerve_lite.simulation import simulate

TURN = np.tile([0.0, 0.0, np.pi / 2], (120, 1))
COUPLED = CoupledConstants(kv=0.023, ka_common=0.0006, ka_differential=0.0025)
CASES = [  # (plant, design, keywords): the loop's paths (delays, input error, friction)
    (plant_model(), PAPER_DESIGN, {}),
    (plant_model(), IMPROVED_DESIGN, {"measurement_delay": 0.013, "x0": [1.0, -2.0, 0.3]}),
    (plant_model(), IMPROVED_DESIGN.replace(delay_aware_estimate=True, latency_compensation=True),
     {"measurement_delay": 0.04}),
    (coupled_plant_model(COUPLED), FIRST_IMPROVED_DESIGN, {"true_plant": FrictionPlant(COUPLED, ks_feedforward=0.1)}),
]


@pytest.mark.parametrize("true_plant", [None, FrictionPlant(COUPLED, ks_feedforward=0.1)])
def test_one_trial_steps_as_the_one_column_it_was(true_plant):
    # The one-trial run steps as (3,) vectors; it must give the very floats of the same loop stepped
    # as one (3, 1) column through the loop's public calls (as simulate did before). Delayed runs were
    # compared the same way when the change was made (issue 30).
    plant = coupled_plant_model(COUPLED) if true_plant else plant_model()
    design, seed = IMPROVED_DESIGN, 4
    run = simulate(plant, TURN, design, true_plant=true_plant, seed=seed)
    loop = design.loop(plant)
    loop.reset(np.zeros(3), trials=1)
    if true_plant is None:
        sampled = discretize(plant, design.dt)
        A, B, C, D = (np.asarray(M, float) for M in (sampled.A, sampled.B, sampled.C, sampled.D))

        def step(x, u):
            return A @ x + B @ u
    else:
        step, C, D = true_plant.sampled(design.dt).step, true_plant.C, true_plant.D
    noise = np.random.default_rng(seed).normal(size=(len(TURN), 3, 1)) * np.asarray(design.meas_std)[:, None]
    x = np.zeros((3, 1))
    for k, r in enumerate(TURN):
        y = C @ x + D @ loop.u + noise[k]
        loop.set_next_r(r)
        loop.correct(y)
        for name, value in (("x", x), ("y", y), ("xhat", loop.xhat)):
            assert np.array_equal(getattr(run, name)[k], value[:, 0]), (name, k)
        loop.predict()
        assert np.array_equal(run.u[k], loop.u[:, 0]), k
        x = step(x, loop.u)
    assert simulate(plant, TURN, design, squeeze=False).x.shape == (1, len(TURN), 3)


@pytest.mark.parametrize("plant, design, keywords", CASES)
def test_a_design_built_once_runs_as_one_built_anew(plant, design, keywords, monkeypatch):
    cached = [simulate(plant, TURN, design, seed=seed, **keywords) for seed in (0, 1, 0)]
    monkeypatch.setattr(simulation, "MAX_CACHED_LOOPS", 1)
    monkeypatch.setattr(simulation, "_LOOPS", {})
    fresh = simulate(plant, TURN, design.replace(), seed=0, **keywords)  # an equal design, a new loop
    for name in ("x", "y", "xhat", "u"):
        assert np.array_equal(getattr(cached[0], name), getattr(fresh, name))
        assert np.array_equal(getattr(cached[2], name), getattr(fresh, name))
    # Each run has its own loop, with its own final state; the fixed arrays stay read-only.
    assert cached[0].loop is not cached[2].loop
    assert not np.array_equal(cached[0].loop.xhat, cached[1].loop.xhat)
    assert np.array_equal(cached[0].loop.xhat, cached[2].loop.xhat)
    with pytest.raises(ValueError, match="read-only"):
        cached[0].loop.controller.K[0, 0] = 1.0
    with pytest.raises(AttributeError, match="fixed"):
        cached[0].loop.observer.A_d = np.eye(3)


def test_the_loop_cache_is_bounded_and_follows_the_plant(monkeypatch):
    monkeypatch.setattr(simulation, "_LOOPS", {})
    for i in range(simulation.MAX_CACHED_LOOPS + 5):
        simulate(plant_model(), TURN[:5], PAPER_DESIGN.replace(max_voltage=12.0 - i * 0.01))
    assert len(simulation._LOOPS) == simulation.MAX_CACHED_LOOPS
    # An equal design on another plant is another loop.
    other = plant_model()
    other.A[0, 0] *= 1.5
    a, b = (simulate(p, TURN, PAPER_DESIGN) for p in (plant_model(), other))
    assert not np.array_equal(a.x, b.x)
    assert np.array_equal(b.x, simulate(other, TURN, PAPER_DESIGN.replace()).x)
