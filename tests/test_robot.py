"""The printed robot code: the robotpy version runs, is the loop the notebooks simulate, and
keeps the promises its header makes against wrong models."""

import math

import control
import numpy as np
import pytest

import diffswerve_lite as ds
from diffswerve_lite.robot import CLAIMS, java_code, python_code
from wpilib_oracle import assert_close, require

PAPER = ds.ModuleConstants()
CASES = [(PAPER, ds.IMPROVED_DESIGN),
         (ds.ModuleConstants(kv=0.03, ka=0.0005, turn_ratio=-1 / 15), ds.IMPROVED_DESIGN.replace(dt=0.01)),
         (PAPER, ds.IMPROVED_DESIGN.replace(input_error_std=None))]
IDS = ["paper_constants", "other_constants", "no_input_error"]


def load(constants, design):
    """Run the printed robotpy code; it imports wpimath, so the test skips without the oracle."""
    require()
    namespace = {}
    exec(compile(python_code(constants, design), "<robot code>", "exec"), namespace)
    return namespace


@pytest.mark.parametrize("constants, design", CASES, ids=IDS)
def test_robotpy_code_has_our_gains(constants, design):
    namespace = load(constants, design)
    controller = namespace["DiffSwerveModuleController"]()
    plant = ds.plant_model(constants)
    assert_close(controller.lqr.K(), design.lqr(plant).K)
    kalman = design.kalman(plant)
    assert_close(namespace["FILTER_K"], kalman.K)
    assert namespace["FILTER_K"].shape == (5 if design.input_error_std else 3, 3)
    assert f"{kalman.K[2, 2]:.6f}" in python_code(constants, design)
    assert f"{design.lqr(plant).K[0, 2]:.6f}" in java_code(constants, design)


def test_numpy_filter_is_wpilibs_kalman_filter_where_robotpy_has_one():
    """For the 3-state design robotpy has KalmanFilter_3_2_3: the numpy filter agrees with it."""
    require()
    from wpimath.estimator import KalmanFilter_3_2_3
    from wpimath.system import LinearSystem_3_2_3
    design = ds.IMPROVED_DESIGN.replace(input_error_std=None)
    namespace = load(PAPER, design)
    plant = ds.plant_model(PAPER)
    theirs = KalmanFilter_3_2_3(LinearSystem_3_2_3(plant.A, plant.B, plant.C, plant.D), design.state_std,
                                design.meas_std, design.dt)
    ours = namespace["SteadyStateKalmanFilter"](np.zeros(3))
    rng = np.random.default_rng(1)
    for _ in range(50):
        u, y = rng.uniform(-12, 12, 2), rng.normal(size=3) * 50
        theirs.correct(u, y)
        ours.correct(y)
        assert_close(ours.xhat, theirs.xhat())
        theirs.predict(u, design.dt)
        ours.predict(u)


def run(constants, design, true_plant, fraction, trials=10, angle=math.pi / 2, seconds=3.0, ours=None, age=0.0):
    """The robotpy controller against ``true_plant`` (a linear plant, or CoupledConstants for a
    friction plant), noisy, with measurements ``age`` loop periods old (fractions included);
    optionally step our own loop beside it. Returns (settling time / band limit, TurnSummary)."""
    w = fraction * constants.free_speed()
    x0 = np.array([w, -w, 0.0])
    if isinstance(true_plant, ds.CoupledConstants):
        plant = ds.FrictionPlant(true_plant)
        step = plant.sampled(design.dt).step
        part = plant.sampled(design.dt * (1 - age)).step if 0 < age < 1 else None
    else:
        sampled = ds.discretize(true_plant, design.dt)
        step = lambda x, u: sampled.A @ x + sampled.B @ u  # noqa: E731
        partial = ds.discretize(true_plant, design.dt * (1 - age)) if 0 < age < 1 else None
        part = (lambda x, u: partial.A @ x + partial.B @ u) if partial else None  # noqa: E731
    assert 0.0 <= age <= 1.0
    rng = np.random.default_rng(0)
    controller_class = load(constants, design)["DiffSwerveModuleController"]
    steps = int(round(seconds / design.dt))
    xs, us = np.empty((trials, steps, 3)), np.empty((trials, steps, 2))
    for trial in range(trials):
        controller = controller_class(x0)
        controller.enable(x0)
        controller.set_goal(angle, w)
        if ours is not None:
            ours.reset(x0)
        x, before, u_before = x0.copy(), x0.copy(), np.zeros(2)
        for k in range(steps):
            # What the sensors report: the state ``age`` periods ago (before the start: x0).
            seen = x if not age else x0 if not k else before if part is None else part(before, u_before)
            y = seen + rng.normal(size=3) * design.meas_std
            u = controller.update(y)
            if ours is not None:
                ours.set_next_r(controller.r)  # the same profile point
                ours.correct(y)
                ours.predict()
                assert_close(ours.u, u)
            assert np.abs(u).max() <= design.max_voltage + 1e-9
            xs[trial, k], us[trial, k] = x, u
            before, u_before = x, u
            x = step(x, u)
    t = np.arange(steps) * design.dt
    result = ds.SimulationResult(t=t, x=xs, y=xs, xhat=xs, u=us, r=np.zeros((steps, 3)),
                                 loop=design.loop(ds.plant_model(constants)))
    summary = ds.turn_summary(result, angle, w)
    limit = ds.time_optimal_turn(constants, design.dt, angle, wheel_speed=w, band=0.02).time
    return summary.settling_time / limit, summary


@pytest.mark.parametrize("constants, design", CASES, ids=IDS)
@pytest.mark.parametrize("fraction", [0.0, 0.25])
def test_robotpy_code_is_our_loop(constants, design, fraction):
    plant = ds.plant_model(constants)
    _, summary = run(constants, design, plant, fraction, trials=2, ours=design.loop(plant))
    assert summary.settled and summary.final_wheel_speed_error <= 1.0


def one_motor_kv(factor):
    plant = ds.plant_model(PAPER)
    A = np.array(plant.A)
    A[0, 0] *= factor  # only the top motor's back-EMF differs
    return control.ss(A, plant.B, plant.C, plant.D)


def wrong(name, factor):
    return ds.plant_model(ds.ModuleConstants(**{**vars(PAPER), name: getattr(PAPER, name) * factor}))


INPUT_ERRORS = [(f"{name}_x{factor}", wrong(name, factor)) for name in ("kv", "ka") for factor in (1.2, 0.8)]
INPUT_ERRORS += [(f"top_kv_x{factor}", one_motor_kv(factor)) for factor in (1.2, 0.8)]
CLAIMED = " ".join(line.strip() for line in CLAIMS)


def test_header_claim_the_linear_loop_is_stable_over_the_set():
    assert "stable on every plant of a 9 x 9 x 3 x 3 grid" in CLAIMED
    assert "K_a 0.3 to 3 times the model's, K_v 0.8 to 1.2 times, K_s 0 to 0.3 V, measurements 0 to 1 loop" \
        " period old" in CLAIMED
    stated = ds.robust.UncertaintySet(ka_common=(0.3, 3.0), ka_differential=(0.3, 3.0), kv=(0.8, 1.2),
                                      ks=(0.0, 0.3), measurement_age_steps=(0.0, 1.0))
    assert ds.robust.UNCERTAINTY == stated
    assert ds.robust.robust_stability(PAPER, ds.IMPROVED_DESIGN, points=9).stable


@pytest.mark.parametrize("fraction", [0.0, 0.25])
def test_header_claim_every_corner_of_the_set_settles(fraction):
    assert "within 1.3 s, with no limit cycle" in CLAIMED and "overshoots: up to 30 % there" in CLAIMED
    assert "within 1.2 rad/s of its speed" in CLAIMED
    for corner in ds.robust.UNCERTAINTY.corners():
        truth = ds.robust.true_constants(PAPER, ka_common=corner["ka_common"],
                                         ka_differential=corner["ka_differential"], kv=corner["kv"], ks=corner["ks"])
        _, summary = run(PAPER, ds.IMPROVED_DESIGN, truth, fraction, trials=1, age=corner["measurement_age_steps"])
        assert summary.settled and summary.settling_time <= 1.3, (corner, summary)  # 1.18 s measured
        assert summary.final_wheel_speed_error <= 1.2 and summary.overshoot <= 30.0, (corner, summary)  # 1.10, 25.8


@pytest.mark.parametrize("name, true_plant", INPUT_ERRORS, ids=[n for n, _ in INPUT_ERRORS])
@pytest.mark.parametrize("fraction", [0.0, 0.25])
def test_header_claim_input_errors_are_fixed(name, true_plant, fraction):
    assert "settles within 1.0 s, the wheel ends within 1 rad/s of its speed and theta within 0.01 rad" in CLAIMED
    _, summary = run(PAPER, ds.IMPROVED_DESIGN, true_plant, fraction)
    assert summary.settling_time <= 1.0 and summary.final_wheel_speed_error <= 1.0, summary
    assert summary.final_angle_error <= 0.01, summary


@pytest.mark.parametrize("factor", [1.2, 0.8])
@pytest.mark.parametrize("fraction", [0.0, 0.25])
def test_header_claim_turn_ratio_is_not_fixed(factor, fraction):
    assert "the turn settles within 1.2 s, with up to 20 % overshoot" in CLAIMED
    _, summary = run(PAPER, ds.IMPROVED_DESIGN, wrong("turn_ratio", factor), fraction)
    assert summary.settling_time <= 1.2 and summary.overshoot <= 20.0, summary  # 1.10 s, 18.0 % measured


def test_header_claim_without_the_input_error_state():
    assert "15 to 35 rad/s off its speed" in CLAIMED
    design = ds.IMPROVED_DESIGN.replace(input_error_std=None)
    for factor in (1.2, 0.8):
        _, summary = run(PAPER, design, wrong("kv", factor), 0.25)
        assert 15.0 <= summary.final_wheel_speed_error <= 35.0, summary


def test_header_states_the_uncertainty_set():
    header = python_code().split("import math")[0]
    assert "over this uncertainty set" in header and "measurements 0 to 1 loop" in header


def test_robotpy_code_reverses_instead_of_turning_more_than_90_degrees():
    controller = load(PAPER, ds.IMPROVED_DESIGN)["DiffSwerveModuleController"]()
    controller.set_goal(math.radians(170), 100.0)
    assert controller.goal.position == pytest.approx(math.radians(-10))
    assert controller.wheel_speed == -100.0


def test_java_code_mirrors_the_python_code():
    java = java_code()
    for piece in ("new LinearQuadraticRegulator<>", "KalmanFilter<N5, N2, N3>", "Nat.N5(), Nat.N3(), filterPlant",
                  "new LinearPlantInversionFeedforward<>", "ExponentialProfile.Constraints.fromCharacteristics",
                  "desaturateInputVector", "lqr.calculate(xhat, r)", ".minus(inputError())",
                  "kalman.getXhat().block(Nat.N2(), Nat.N1(), 3, 0)",
                  "VecBuilder.fill(0.3, 0.3, 0.002)", "VecBuilder.fill(0.1, 0.1, 0.1, 0.3, 0.3)"):
        assert piece in java, piece
    assert java.count("{") == java.count("}") and "$" not in java
    plain = java_code(design=ds.IMPROVED_DESIGN.replace(input_error_std=None))
    assert "KalmanFilter<N3, N2, N3>" in plain and "N5" not in plain


INF_TOLERANCES = ds.IMPROVED_DESIGN.replace(x_max=(math.inf, math.inf, 0.002))  # "don't care" velocities


def test_robotpy_code_with_infinite_tolerances_imports_and_runs():
    """An infinite tolerance is a valid design: the printed code says math.inf, and runs."""
    assert "X_MAX = (math.inf, math.inf, 0.002)" in python_code(PAPER, INF_TOLERANCES)
    namespace = load(PAPER, INF_TOLERANCES)
    assert namespace["X_MAX"] == (math.inf, math.inf, 0.002)
    controller = namespace["DiffSwerveModuleController"]()
    assert_close(controller.lqr.K(), INF_TOLERANCES.lqr(ds.plant_model(PAPER)).K)
    controller.enable(np.zeros(3))
    controller.set_goal(1.0, 0.0)
    for _ in range(5):
        assert np.isfinite(controller.update(np.zeros(3))).all()


JAVA_CASES = CASES + [(PAPER, INF_TOLERANCES), (PAPER, INF_TOLERANCES.replace(input_error_std=None, dt=0.005)),
                      (ds.CoupledConstants(kv=0.0235, ka_common=0.0006, ka_differential=0.0021), ds.IMPROVED_DESIGN)]


@pytest.fixture(scope="module")
def wpilib_stubs(tmp_path_factory):
    """tests/java_stubs compiled once: WPILib's declarations without WPILib (see its README)."""
    import pathlib
    import shutil
    import subprocess
    if shutil.which("javac") is None:
        pytest.skip("no javac: install a JDK (Debian: default-jdk-headless) to compile the generated Java")
    stubs = pathlib.Path(__file__).parent / "java_stubs"
    out = tmp_path_factory.mktemp("wpilib_stubs")
    subprocess.run(["javac", "-Xlint:all", "-Werror", "-d", str(out), *map(str, stubs.rglob("*.java"))],
                   check=True, capture_output=True, text=True)
    return out


@pytest.mark.parametrize("constants, design", JAVA_CASES, ids=IDS + ["inf_tolerances", "inf_no_input_error", "coupled"])
def test_java_code_compiles_against_wpilibs_declarations(wpilib_stubs, tmp_path, constants, design):
    import subprocess
    source = tmp_path / "frc" / "robot" / "DiffSwerveModuleController.java"
    source.parent.mkdir(parents=True)
    source.write_text(java_code(constants, design), encoding="utf-8")
    result = subprocess.run(["javac", "-Xlint:all", "-Werror", "-cp", str(wpilib_stubs), "-d", str(tmp_path / "out"),
                             str(source)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "out" / "frc" / "robot" / "DiffSwerveModuleController.class").exists()


def test_templates_are_package_files():
    from importlib import resources
    names = {p.name for p in resources.files("diffswerve_lite").joinpath("templates").iterdir()}
    assert {"diff_swerve_controller.py.txt", "DiffSwerveModuleController.java.txt"} <= names


@pytest.mark.parametrize("design, match", [
    (ds.PAPER_DESIGN, "feedback_reference must be 'current'"),
    (ds.IMPROVED_DESIGN.replace(delay_aware_estimate=True), "does not implement"),
])
def test_refuses_what_it_cannot_generate(design, match):
    with pytest.raises(ValueError, match=match):
        python_code(PAPER, design)


@pytest.mark.parametrize("constants, design, stable", [
    (PAPER, ds.FIRST_IMPROVED_DESIGN, False),
    (ds.ModuleConstants(kv=0.03, ka=0.0005, turn_ratio=-1 / 15), ds.IMPROVED_DESIGN.replace(dt=0.01), True),
])
def test_header_claims_only_what_was_checked_for_this_design(constants, design, stable):
    """The verified claims are written only for the design and constants the tests run; any other
    file says it is not verified and gives the eigenvalue check's verdict for its own design."""
    header = python_code(constants, design).split("import math")[0]
    assert "Verified by diffswerve-lite" not in header and "NOT verified" in header
    assert ("UNSTABLE" in header) == (not stable)
    assert "NOT verified" not in python_code().split("import math")[0]
    assert "NOT verified" in java_code(constants, design)


# A controller that is safe to enable (issue 26): the generated robotpy code against the coupled
# friction plant (an independent plant: the controller knows only the model), with the design's
# sensor noise per sample.

def controller_against(truth, design=ds.IMPROVED_DESIGN, constants=PAPER, seed=0, **code):
    """The generated controller, its true plant's step and a noisy sensor (y = x + noise)."""
    require()
    namespace = {}
    exec(compile(python_code(constants, design, **code), "<robot code>", "exec"), namespace)
    rng = np.random.default_rng(seed)
    return (namespace["DiffSwerveModuleController"](), ds.FrictionPlant(truth).sampled(design.dt).step,
            lambda x: x + rng.normal(size=3) * np.asarray(design.meas_std))


def jam_overshoot(truth, jam=2.0, after=3.0, **code):
    """Degrees past a 90 degree goal after the steering was jammed for ``jam`` s, then released,
    and the largest input-error estimate (V) meanwhile."""
    controller, step, sensor = controller_against(truth, **code)
    x = np.zeros(3)
    controller.enable(sensor(x))
    controller.set_goal(math.pi / 2, 0.0)
    thetas, estimates = [], []
    for k in range(int(round((jam + after) / 0.02))):
        x = step(x, controller.update(sensor(x)))
        if k * 0.02 < jam:  # jammed: theta and the common (steering) mode held, the wheel free
            d = (x[0] - x[1]) / 2
            x = np.array([d, -d, 0.0])
        thetas.append(x[2])
        estimates.append(np.abs(controller.input_error).max())
    return math.degrees(max(thetas) - math.pi / 2), max(estimates)


JAM_PLANTS = {"paper": ds.CoupledConstants(), "ks_0.3": ds.CoupledConstants(ks=0.3),
              "heavy_steering": ds.robust.true_constants(PAPER, ka_common=3.0, ks=0.3)}


@pytest.mark.parametrize("name", JAM_PLANTS)
def test_a_2_s_jam_overshoots_at_most_10_degrees_after_release(name):
    overshoot, estimate = jam_overshoot(JAM_PLANTS[name])
    assert overshoot <= 10.0 and estimate <= ds.robot.INPUT_ERROR_LIMIT + 1e-12, (overshoot, estimate)


@pytest.mark.parametrize("design, unbounded, bounded", [(ds.IMPROVED_DESIGN, 15.0, 1.0),
                                                       (ds.SECOND_IMPROVED_DESIGN, 60.0, 7.0)])
def test_the_jam_metric_sees_the_unbounded_estimate(design, unbounded, bounded):
    """Without the bound (input_error_limit = max_voltage) the estimate winds up to 12 V and the
    module overshoots: 17 degrees with the shipped design, 70 with the previous one (issue 26
    measured 77); the metric catches what the bound fixes (0.2 and 5.8 degrees with it)."""
    overshoot, estimate = jam_overshoot(JAM_PLANTS["paper"], design=design, input_error_limit=12.0)
    assert overshoot > unbounded and estimate > 11.0, (overshoot, estimate)
    assert jam_overshoot(JAM_PLANTS["paper"], design=design)[0] < bounded


KNOCK = math.radians(30.0)


def knock_overshoot(truth, *, disable, design=ds.IMPROVED_DESIGN, knock=KNOCK, wheel=0.0, off=1.0):
    """% of the knock past the goal after the module, holding its goal, was knocked while disabled
    and enabled again; disable=False: update() kept running while the motors were off (the bug)."""
    controller, step, sensor = controller_against(truth, design=design)
    w = wheel * PAPER.free_speed()
    x = np.array([w, -w, 0.0])
    controller.enable(sensor(x))
    controller.set_goal(0.0, w)
    for _ in range(100):
        x = step(x, controller.update(sensor(x), enabled=True))
    x = x + np.array([0.0, 0.0, knock])
    for _ in range(int(round(off / 0.02))):
        u = controller.update(sensor(x), enabled=False) if disable else controller.update(sensor(x))
        assert not disable or (u == 0.0).all()
        x = step(x, np.zeros(2))  # the motors are off: the module coasts
    start, thetas = x[2], []
    for _ in range(150):
        x = step(x, controller.update(sensor(x), enabled=True))
        thetas.append(x[2])
    return 100 * max(0.0, -min(thetas)) / start


@pytest.mark.parametrize("name", ["paper", "ks_0.3"])
@pytest.mark.parametrize("wheel", [0.0, 0.25])
def test_enabling_after_a_30_degree_knock_overshoots_at_most_5_percent(name, wheel):
    assert knock_overshoot(JAM_PLANTS[name], disable=True, wheel=wheel) <= 5.0


def fresh_turn_overshoot(truth, angle=-KNOCK):
    """% past the goal of an ordinary turn by ``angle`` from rest, enabled there."""
    controller, step, sensor = controller_against(truth)
    x = np.zeros(3)
    controller.enable(sensor(x))
    controller.set_goal(angle, 0.0)
    thetas = []
    for _ in range(150):
        x = step(x, controller.update(sensor(x)))
        thetas.append(x[2])
    return 100 * max(0.0, -min(thetas) / abs(angle) - 1.0)


def test_enabling_after_a_knock_on_heavy_steering_is_an_ordinary_turn():
    """Where steering is 3x heavier than the model the design's loop mode overshoots any turn (7 %
    for 30 degrees); enabling after the knock, with the reset, is no worse than that ordinary turn."""
    heavy = JAM_PLANTS["heavy_steering"]
    ordinary = fresh_turn_overshoot(heavy)
    assert knock_overshoot(heavy, disable=True) <= ordinary + 1.0, ordinary
    assert knock_overshoot(heavy, disable=False, design=ds.SECOND_IMPROVED_DESIGN) > ordinary + 10.0


def test_the_knock_metric_sees_a_controller_left_running_while_disabled():
    """The previous design, its update() left running while the motors were off: 25 % past the goal
    (issue 26 measured a 79 degree swing in its scenario); reset on enable: under 5 %."""
    assert knock_overshoot(JAM_PLANTS["paper"], disable=False, design=ds.SECOND_IMPROVED_DESIGN) > 15.0
    assert knock_overshoot(JAM_PLANTS["paper"], disable=True, design=ds.SECOND_IMPROVED_DESIGN) <= 5.0


def test_the_rejected_faster_estimate_hunts_with_friction():
    """Why IMPROVED_DESIGN is not x_max 0.2 with input_error_std 0.5, the best candidate by the
    simulated corners (1.60 s, 16 %): in this code, with steering 0.3x the model's, K_s 0.3 V and
    measurements a period old, its mode speeds' ripple grows through the run in the first of six noise
    trials (friction stick-slip the metric flags as not settled); the shipped one settles in all six."""
    corner = ds.robust.true_constants(PAPER, ka_common=0.3, ka_differential=0.3, kv=0.8, ks=0.3)
    faster = ds.IMPROVED_DESIGN.replace(x_max=(0.2, 0.2, 0.002), input_error_std=(0.5, 0.5))
    assert not run(PAPER, faster, corner, 0.0, trials=1, age=1.0)[1].settled
    assert run(PAPER, ds.IMPROVED_DESIGN, corner, 0.0, trials=1, age=1.0)[1].settled


def test_while_disabled_the_controller_neither_integrates_nor_drives():
    controller, _, _ = controller_against(JAM_PLANTS["paper"])
    assert not controller.enabled and (controller.update([0.0, 0.0, 1.0]) == 0.0).all()  # it starts disabled
    controller.enable([0.0, 0.0, 0.0])
    controller.set_goal(1.0, 0.0)
    assert np.abs(controller.update([0.0, 0.0, 0.0])).max() > 1.0
    controller.disable()
    xhat, r = controller.kalman.xhat.copy(), controller.r.copy()
    for _ in range(50):
        assert (controller.update([5.0, 5.0, 0.3]) == 0.0).all()
    assert (controller.kalman.xhat == xhat).all() and (controller.r == r).all()
    controller.update([0.0, 0.0, 0.3], enabled=True)  # the rising edge resets from the measurement
    assert controller.enabled and controller.kalman.xhat[2] == pytest.approx(0.3, abs=0.1)
    assert np.abs(controller.input_error).max() < 0.05 and controller.requested == (1.0, 0.0)
    controller.update([0.0, 0.0, 0.3], enabled=False)
    assert not controller.enabled


def test_a_non_finite_goal_is_refused_and_the_last_goal_kept():
    """Issue 27: set_goal(nan, 0) gave NaN volts. Now it is refused with nothing changed."""
    controller, step, sensor = controller_against(JAM_PLANTS["paper"])
    x = np.zeros(3)
    controller.enable(x)
    controller.set_goal(1.0, 0.0)
    goal = (controller.goal.position, controller.wheel_speed, controller.requested)
    for bad, match in (((math.nan, 0.0), "non-finite"), ((1.0, math.inf), "non-finite"),
                       ((1.0, 1e4), "free speed")):  # 1e4: a wheel speed in rpm
        with pytest.raises(ValueError, match=match):
            controller.set_goal(*bad)
        assert (controller.goal.position, controller.wheel_speed, controller.requested) == goal
    for _ in range(100):
        u = controller.update(sensor(x))
        assert np.isfinite(u).all()
        x = step(x, u)
    assert x[2] == pytest.approx(1.0, abs=0.02)


@pytest.mark.parametrize("bad, why", [([math.nan, 0.0, 0.0], "not finite"),
                                      ([5000.0, 0.0, 0.0], "free speed")])  # 5000: rpm, not rad/s
def test_a_refused_measurement_holds_the_last_output_then_gives_zero_volts(bad, why):
    controller, _, _ = controller_against(JAM_PLANTS["paper"])
    controller.enable([0.0, 0.0, 0.0])
    controller.set_goal(1.0, 0.0)
    last = controller.update([0.0, 0.0, 0.0])
    xhat = controller.kalman.xhat.copy()
    held = [controller.update(bad) for _ in range(8)]
    assert why in controller.fault and (controller.kalman.xhat == xhat).all()
    assert all((u == last).all() for u in held[:4]) and all((u == 0.0).all() for u in held[4:])
    u = controller.update([0.0, 0.0, 0.5])  # a good measurement: restarted from it, to the goal
    assert controller.fault is None and np.isfinite(u).all()
    assert controller.kalman.xhat[2] == pytest.approx(0.5, abs=0.1)
    with pytest.raises(ValueError, match="shape"):
        controller.update([0.0, 0.0])


def test_the_header_states_the_safe_use_the_bound_and_the_noise():
    header = python_code().split("import math")[0]
    for piece in ("starts disabled", "reset on enable", "bounded to +-1.5 V per motor",
                  "rad/s (not rot/s", "sensor noise", "(1.0, 1.0, 0.01)"):
        assert piece in header, piece


IDENTIFIED = ds.CoupledConstants(kv=0.0235, ka_common=0.0006, ka_differential=0.0021, turn_ratio=1 / 28, ks=0.1)


def test_the_exports_take_an_identified_coupled_model():
    """A CoupledConstants (as notebook 11 identifies it) goes into both exports; the code carries
    the coupled plant's gains and the steering mode's K_a."""
    plant = ds.coupled_plant_model(IDENTIFIED)
    namespace = load(IDENTIFIED, ds.IMPROVED_DESIGN)
    assert_close(namespace["A"], plant.A) and assert_close(namespace["B"], plant.B)
    assert namespace["KA"] == IDENTIFIED.ka_common
    controller = namespace["DiffSwerveModuleController"]()
    assert_close(controller.lqr.K(), ds.IMPROVED_DESIGN.lqr(plant).K)
    assert_close(namespace["FILTER_K"], ds.IMPROVED_DESIGN.kalman(plant).K)
    header = python_code(IDENTIFIED).split("import math")[0]
    assert "ka_differential = 0.0021" in header and "coupled_plant_model" in header and "NOT verified" in header
    assert "KalmanFilter<N5, N2, N3>" in java_code(IDENTIFIED)
    with pytest.raises(TypeError, match="ModuleConstants or a CoupledConstants"):
        python_code("paper")


def test_the_coupled_export_settles_on_its_own_module():
    """The code generated for the identified model turns its own (friction) module 90 degrees."""
    controller, step, sensor = controller_against(IDENTIFIED, constants=IDENTIFIED)
    x = np.zeros(3)
    controller.enable(sensor(x))
    controller.set_goal(math.pi / 2, 0.0)
    thetas = []
    for _ in range(150):
        x = step(x, controller.update(sensor(x)))
        thetas.append(x[2])
    assert abs(thetas[-1] - math.pi / 2) < 0.02 * math.pi / 2 and max(thetas) < 1.2 * math.pi / 2


def test_enable_restores_the_goal_angle_with_the_wheel_at_rest():
    """Review of issue 26, item 2: enable() restored the whole last goal, so after disable/enable the
    wheel spun up to the last requested speed on its own. Now it keeps the angle, the wheel at 0."""
    controller, _, _ = controller_against(JAM_PLANTS["paper"])
    controller.enable([0.0, 0.0, 0.0])
    controller.set_goal(1.0, 100.0)
    controller.update([0.0, 0.0, 0.0])
    controller.disable()
    controller.update([0.0, 0.0, 0.2], enabled=True)
    assert controller.requested == (1.0, 0.0) and controller.wheel_speed == 0.0
    assert controller.goal.position == pytest.approx(1.0)
