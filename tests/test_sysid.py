"""SysId: the fit recovers K_s, K_v and K_a per mode from logs where the truth is known, in both file
formats, agrees with independent fits, handles messy logs step by step, and refuses bad input in one line."""

import functools
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import lsq_linear

import diffswerve_lite as ds
from diffswerve_lite import sysid
from diffswerve_lite.robot import python_code
from wpilog_writer import SysIdRoutineSink, WpilogWriter, write_recording

TRUTH = ds.CoupledConstants.from_mode_ratio(4.0, ks=0.2)  # ka_common 0.0005, ka_differential 0.002
PER_ROTATION = 2 * math.pi  # the logs are in rotations: V/(rot/s) = 2 pi V/(rad/s)
SHORT = dict(quasistatic_seconds=6.0, ramp_rate=0.5, dynamic_seconds=1.0)  # fewer steps, same physics


def truth(mode, constants=TRUTH):
    ka = constants.ka_common if mode == "common" else constants.ka_differential
    return constants.ks, constants.kv * PER_ROTATION, ka * PER_ROTATION


@functools.lru_cache(maxsize=None)
def recording(mode, seed=1, **options):
    return sysid.synthetic_recording(TRUTH, mode, seed=seed, **{**SHORT, **options})


def relative_errors(fit, mode):
    return np.abs(np.array([fit.ks, fit.kv, fit.ka]) / np.array(truth(mode)) - 1)


def wpiutil():
    return pytest.importorskip("wpiutil.log", reason="robotpy-wpiutil (the sysid extra) needs glibc >= 2.35")


def robot_code_namespace() -> dict:
    """The generated robotpy code, executed: it imports robotpy-wpimath (the oracle extra)."""
    pytest.importorskip("wpimath", reason="the generated robot code imports robotpy-wpimath (the oracle extra), "
                                          "which needs glibc >= 2.35")
    namespace = {}
    exec(compile(python_code(), "<robot code>", "exec"), namespace)
    return namespace


# The fit recovers the truth ----------------------------------------------------------------------

# Tolerances, relative, for a 200 Hz log with 10 ms status frames, noise, 2048-count encoder, uneven
# clock: K_v 1 %, K_s 5 %, K_a 8 % (K_a has the fewest informative samples: the first 100 ms of a step).
TOLERANCE = np.array([0.05, 0.01, 0.08])


@pytest.mark.parametrize("mode", ["common", "differential"])
def test_fit_recovers_each_modes_constants(mode):
    fits = {fit.name: fit for fit in sysid.fit_recording(recording(mode, velocity_period=0.01))}
    assert list(fits) == ["top", "bottom", mode]  # one fit per motor and one for the excited mode
    for fit in fits.values():
        assert fit.units == "rotations" and 0.9 < fit.r2 <= 1.0 and fit.rms < 0.1
        assert np.all(relative_errors(fit, mode) < TOLERANCE), (fit, truth(mode))
    radians = fits[mode].per_radian()
    ka = TRUTH.ka_common if mode == "common" else TRUTH.ka_differential
    assert radians.kv == pytest.approx(TRUTH.kv, rel=0.01) and radians.ka == pytest.approx(ka, rel=0.08)


def test_the_two_modes_give_the_mode_ratio():
    common, differential = (sysid.fit_recording(recording(mode, velocity_period=0.01))[-1]
                            for mode in ("common", "differential"))
    assert differential.ka / common.ka == pytest.approx(TRUTH.mode_ratio, rel=0.12)


@pytest.mark.slow  # 4 s: fits at four data sizes
def test_error_shrinks_with_four_times_the_data():
    """Over 6 seeds, the differential mode (where the finite-difference bias is below 0.1 %): the RMS
    relative error of each of (ks, kv, ka) at 4x the runs is below the one at 1x by 1.4 or more
    (sqrt(4) = 2 for pure noise; measured 2.1 to 2.6)."""
    noisy = dict(velocity_noise=0.05, velocity_period=0.005, quasistatic_seconds=3.0, dynamic_seconds=0.5)
    rms = {}
    for repeats in (1, 4):
        errors = [relative_errors(sysid.fit_recording(recording("differential", seed, repeats=repeats,
                                                                **noisy))[-1], "differential")
                  for seed in range(6)]
        rms[repeats] = np.sqrt(np.mean(np.square(errors), axis=0))
    assert np.all(rms[4] * 1.4 < rms[1]), rms
    assert np.all(rms[1] < TOLERANCE), rms  # the stated tolerance holds for the small log too


def test_20_ms_frames_bias_the_fast_modes_ka_as_the_central_difference_predicts():
    """The common mode's time constant (ka_c / kv = 22 ms) is as short as a 20 ms frame: the central
    difference over +-h overestimates an exponential's slope by sinh(h/tau) / (h/tau)."""
    fit = sysid.fit_recording(recording("common", velocity_period=0.02))[-1]
    tau = TRUTH.ka_common / TRUTH.kv
    predicted = (0.02 / tau) / math.sinh(0.02 / tau)
    assert fit.ka / truth("common")[2] == pytest.approx(predicted, rel=0.05)
    assert fit.ka / truth("common")[2] < 0.9  # a real bias, not noise
    assert fit.kv == pytest.approx(truth("common")[1], rel=0.01)  # the quasistatic constants are unaffected


# Independent fits on the same data ----------------------------------------------------------------

def prepared(rec, channel):
    rows = [sysid.prepare(t, V, v, test, motion_threshold=0.0)
            for test, t, V, v in sysid.channels(rec)[channel]]
    return [np.concatenate(part) for part in zip(*rows)]


@pytest.mark.parametrize("mode", ["common", "differential"])
def test_agrees_with_scipys_lsq_linear_on_the_voltage_form(mode):
    """scipy regresses V on (sgn v, v, a), the other way round from SysId: on clean data both find the
    same constants (they differ by the errors-in-variables effect only, small here)."""
    rec = recording(mode, velocity_period=0.005, velocity_noise=0.0, encoder_counts=2**30)
    ours = sysid.fit_feedforward(sysid.channels(rec)[mode], motion_threshold=0.0)
    v, V, a = prepared(rec, mode)
    theirs = lsq_linear(np.column_stack([np.sign(v), v, a]), V).x
    assert np.allclose([ours.ks, ours.kv, ours.ka], theirs, rtol=0.02), (ours, theirs)
    X = np.column_stack([v, V, np.sign(v)])  # SysId's form by numpy: the same numbers to rounding
    alpha, beta, gamma = np.linalg.lstsq(X, a, rcond=None)[0]
    assert np.allclose([ours.ks, ours.kv, ours.ka], [-gamma / beta, -alpha / beta, 1 / beta], rtol=1e-9)


def test_agrees_with_a_fit_of_the_integrated_discrete_model():
    """No derivative at all: on an even clock with fresh samples every period, the zero-order hold gives
    v[k+1] = alpha v[k] + beta V[k] + gamma sgn(v[k]) exactly, with alpha = exp(-kv dt / ka)."""
    dt = 0.005
    rec = recording("differential", velocity_period=dt, velocity_noise=0.0, encoder_counts=2**30,
                    clock_jitter=0.0, log_period=dt)
    ours = sysid.fit_recording(rec)[-1]
    rows = []
    for _, _, V, v in sysid.channels(rec)["differential"]:
        # a fresh frame every row: v[k + 1] follows from v[k] under V[k] (from the second row on)
        moving = (np.abs(v[1:-1]) > 0.05) & (np.abs(v[2:]) > 0.05) & (np.abs(V[1:-1]) > 0)
        rows.append(np.column_stack([v[1:-1], V[1:-1], np.sign(v[1:-1]), v[2:]])[moving])
    rows = np.vstack(rows)
    alpha, beta, gamma = np.linalg.lstsq(rows[:, :3], rows[:, 3], rcond=None)[0]
    kv, ks = (1 - alpha) / beta, -gamma / beta
    ka = -kv * dt / math.log(alpha)
    assert np.allclose([ks, kv, ka], truth("differential"), rtol=0.01), ([ks, kv, ka], truth("differential"))
    assert np.allclose([ours.ks, ours.kv, ours.ka], [ks, kv, ka], rtol=0.03)


# Preprocessing, step by step ---------------------------------------------------------------------

def test_stale_rows_are_dropped():
    """20 ms frames in a 5 ms log: each velocity repeats about 4 times; only the changes are kept."""
    rec = recording("differential", velocity_period=0.02)
    run = next(r for r in rec.runs if r.test == "quasistatic-forward")
    v, _, a = sysid.prepare(run.t, run.voltage[:, 0], run.velocity[:, 0], run.test)
    assert v.size < 0.3 * run.t.size and np.all(np.diff(v) != 0)
    # Without the step, differentiating the held values gives zeros and spikes four times the slope.
    held = np.gradient(run.velocity[:, 0], run.t)
    moving = np.abs(run.velocity[:, 0]) > 1
    assert np.mean(np.abs(held[moving]) < 1e-6) > 0.4 and held[moving].max() > 2.5 * np.median(a)
    fit = sysid.fit_recording(rec)[-1]
    assert np.all(relative_errors(fit, "differential") < TOLERANCE), fit


def test_uneven_clock_is_differentiated_against_its_own_timestamps():
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.choice([0.002, 0.005, 0.009], 400))
    v = 10 * np.sin(3 * t) + 20
    _, _, a = sysid.prepare(t, np.ones_like(t), v, "dynamic-forward")
    exact = 30 * np.cos(3 * t)
    first = int(np.argmax(exact[1:-1])) + 2  # prepare keeps the rows after the largest acceleration
    assert np.allclose(a, exact[first:-1], atol=0.02)
    even = np.gradient(v, np.mean(np.diff(t)))  # SysId's mean-period difference: far off here
    assert np.abs(even[first:-1] - exact[first:-1]).max() > 1.0


def test_rest_samples_before_motion_are_dropped():
    """A ramp spends K_s / ramp_rate = 0.4 s at rest; with 3 s more at 0 V before it, the fit is the same."""
    rested = recording("differential", velocity_period=0.01, rest_seconds=3.0)
    run = next(r for r in rested.runs if r.test == "quasistatic-forward")
    v, V, _ = sysid.prepare(run.t, run.voltage[:, 0], run.velocity[:, 0], run.test, motion_threshold=1e-9)
    assert np.all(v != 0) and np.all(V > TRUTH.ks * 0.9)  # no row at rest is left
    fit = sysid.fit_recording(rested)[-1]
    assert np.all(relative_errors(fit, "differential") < TOLERANCE), fit


def test_the_dynamic_step_is_trimmed_up_to_the_largest_acceleration():
    rec = recording("differential", velocity_period=0.005)
    run = next(r for r in rec.runs if r.test == "dynamic-reverse")
    v, V, a = sysid.prepare(run.t, run.voltage[:, 0], run.velocity[:, 0], run.test)
    assert np.all(v < 0) and np.all(V == -6.0)
    assert -a[0] > 0.9 * np.max(-a)  # starts just after the peak: rest and the step's first sample are gone
    full = np.gradient(run.velocity[:, 0], run.t)
    assert np.sum(full != 0) > v.size  # something was dropped


def test_clipped_voltages_are_dropped():
    """A ramp to 15 V logged as commanded: the motors got 12 V. Kept, the clipped rows bias K_v."""
    clipped = recording("differential", velocity_period=0.01, ramp_rate=1.5, quasistatic_seconds=10.0)
    assert max(np.abs(r.voltage).max() for r in clipped.runs) > 14
    fit = sysid.fit_recording(clipped)[-1]
    assert np.all(relative_errors(fit, "differential") < TOLERANCE), fit
    with pytest.warns(sysid.SysIdWarning) as caught:  # the clipped rows do not fit the model
        naive = sysid.fit_recording(clipped, max_voltage=100.0)[-1]
    assert naive.kv > truth("differential")[1] * 1.05
    said = " ".join(str(w.message) for w in caught)
    assert "R^2 is" in said and "K_s is negative" in said  # and they pull K_s below 0


# Both file formats ------------------------------------------------------------------------------------

def test_json_round_trip_gives_the_same_fits(tmp_path):
    rec = recording("common", velocity_period=0.01)
    sysid.write_json(rec, tmp_path / "common.json")
    data = json.loads((tmp_path / "common.json").read_text())
    assert data["test"] == "Drivetrain" and len(data["slow-forward"][0]) == 9
    ours = sysid.fit_recording(rec)
    read = sysid.fit_file(tmp_path / "common.json")
    assert [f.name for f in read] == ["left", "right", "common"]
    for a, b in zip(ours, read):
        assert (a.ks, a.kv, a.ka) == pytest.approx((b.ks, b.kv, b.ka), rel=1e-12)


def test_json_simple_mechanism(tmp_path):
    rec = recording("differential", velocity_period=0.01)
    one = sysid.Recording("", ("motor",), "rotations", [sysid.Run(r.test, r.t, r.voltage[:, :1], r.position[:, :1],
                                                                   r.velocity[:, :1]) for r in rec.runs])
    sysid.write_json(one, tmp_path / "simple.json")
    (fit,) = sysid.fit_file(tmp_path / "simple.json")
    assert fit.name == "motor" and fit.ka == pytest.approx(sysid.fit_recording(rec)[0].ka, rel=1e-12)


def test_wpilog_written_as_sysidroutine_writes_it(tmp_path):
    wpiutil()
    rec = recording("differential", velocity_period=0.01)
    write_recording(rec, tmp_path / "differential.wpilog")
    fits = sysid.fit_file(tmp_path / "differential.wpilog")
    assert [f.name for f in fits] == ["top", "bottom", "differential"]
    for a, b in zip(sysid.fit_recording(rec), fits):
        assert (a.ks, a.kv, a.ka) == pytest.approx((b.ks, b.kv, b.ka), rel=1e-9)


def test_wpilog_reader_reads_the_test_writer_exactly(tmp_path):
    """The hand-written writer, checked by WPILib's reader: names, types, units, times, values."""
    log = wpiutil()
    writer = WpilogWriter()
    writer.append(0.5, "sysid-test-state-x", "dynamic-forward")
    writer.append(0.500001, "voltage-m-x", 7.25, "Volt")
    writer.append(1.25, "voltage-m-x", -1e-300, "Volt")
    writer.write(tmp_path / "x.wpilog")
    starts, values = {}, []
    for record in log.DataLogReader(str(tmp_path / "x.wpilog")):
        if record.isStart():
            data = record.getStartData()
            starts[data.entry] = (data.name, data.type, data.metadata)
        elif not record.isControl():
            name, kind, _ = starts[record.getEntry()]
            values.append((record.getTimestamp(), name, record.getString() if kind == "string"
                           else record.getDouble()))
    assert sorted(starts.values()) == [("sysid-test-state-x", "string", ""), ("voltage-m-x", "double", "Volt")]
    assert values == [(500000, "sysid-test-state-x", "dynamic-forward"), (500001, "voltage-m-x", 7.25),
                      (1250000, "voltage-m-x", -1e-300)]


def test_two_routines_in_one_log_are_named_by_routine(tmp_path):
    wpiutil()
    common, differential = (recording(mode, velocity_period=0.01) for mode in ("common", "differential"))
    later = sysid.Recording(differential.name, differential.motors, differential.units,
                            [sysid.Run(r.test, r.t + 1000.0, r.voltage, r.position, r.velocity)
                             for r in differential.runs])
    write_recording([common, later], tmp_path / "both.wpilog")
    names = [fit.name for fit in sysid.fit_file(tmp_path / "both.wpilog")]
    assert names == ["diffswerve-common/top", "diffswerve-common/bottom", "diffswerve-common/common",
                     "diffswerve-differential/top", "diffswerve-differential/bottom",
                     "diffswerve-differential/differential"]


# The robot code's recorder, against the simulated plant ------------------------------------------------

def test_robot_code_records_both_modes_and_the_log_fits_back(tmp_path):
    """The generated robotpy DiffSwerveSysId runs the eight tests on ds.FrictionPlant at 200 Hz (10 ms
    frames), logging through a SysIdRoutineLog-shaped sink into a WPILOG; item 1 fits it back."""
    wpiutil()
    namespace = robot_code_namespace()
    clock = {"now": 0.0}
    writer = WpilogWriter()
    routine = namespace["DiffSwerveSysId"](SysIdRoutineSink(writer, lambda: clock["now"]), ramp_rate=0.5,
                                           timeout=6.0)
    dt, frame = 0.005, 0.01
    step = ds.FrictionPlant(TRUTH).sampled(dt).step
    rng = np.random.default_rng(0)
    for mode in ("common", "differential"):
        for test, seconds in (("quasistatic-forward", 6.0), ("quasistatic-reverse", 6.0),
                              ("dynamic-forward", 1.0), ("dynamic-reverse", 1.0)):
            x, position, measured = np.zeros(3), np.zeros(2), (np.zeros(2), np.zeros(2))
            routine.start(mode, test, clock["now"])
            for k in range(int(seconds / dt)):
                if k % int(frame / dt) == 0:  # a new status frame: noisy velocity, 2048-count position
                    noise = np.where(x[:2] != 0, rng.normal(0, 0.02 * 2 * np.pi, 2), 0.0)
                    measured = (np.round(position / (2 * np.pi) * 2048) / 2048 * 2 * np.pi, x[:2] + noise)
                u = routine.update(clock["now"], *measured)
                x_next = step(x, u)
                position = position + (x[:2] + x_next[:2]) / 2 * dt
                x = x_next
                clock["now"] += dt
            routine.stop()
            clock["now"] += 1.0
    writer.write(tmp_path / "robot.wpilog")
    fits = {fit.name: fit for fit in sysid.fit_file(tmp_path / "robot.wpilog")}
    for mode in ("common", "differential"):
        fit = fits[f"diffswerve-{mode}/{mode}"]
        assert np.all(relative_errors(fit, mode) < TOLERANCE), (fit, truth(mode))
    voltages = [fits["diffswerve-common/top"].kv, fits["diffswerve-differential/bottom"].kv]
    assert voltages == pytest.approx([truth("common")[1]] * 2, rel=0.01)


def test_robot_code_refuses_an_unknown_mode_and_stops_after_its_timeout():
    namespace = robot_code_namespace()
    states = []

    class Sink:
        def record_state(self, routine, state):
            states.append((routine, state))

        def log_motor(self, *args):
            pass

    routine = namespace["DiffSwerveSysId"](Sink(), timeout=1.0)
    with pytest.raises(ValueError, match="mode must be one of"):
        routine.start("steer", "dynamic-forward", 0.0)
    routine.start("differential", "dynamic-forward", 0.0)
    assert list(routine.update(0.5, [0, 0], [0, 0])) == [7.0, -7.0]
    assert list(routine.update(1.5, [0, 0], [0, 0])) == [0.0, 0.0] and not routine.running
    assert states == [("diffswerve-differential", "dynamic-forward"), ("diffswerve-differential", "none")]


# Bad input: one clear line ------------------------------------------------------------------------------

def cli(capsys, *args):
    code = sysid.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def test_quasistatic_alone_does_not_give_ka(tmp_path, capsys):
    rec = recording("differential", velocity_period=0.01)
    ramps = sysid.Recording("", rec.motors, rec.units, [r for r in rec.runs if r.test.startswith("quasistatic")])
    fit = sysid.fit_recording(ramps)[-1]
    assert fit.ka is None and "K_a is not determined" in fit.note
    assert fit.kv == pytest.approx(truth("differential")[1], rel=0.01)
    sysid.write_json(ramps, tmp_path / "ramps.json")
    code, out, err = cli(capsys, tmp_path / "ramps.json")
    assert code == 2 and "not determined" in out and "K_a is not determined" in err
    code, out, _ = cli(capsys, tmp_path / "ramps.json", "--json")
    assert code == 2 and all(f["ka"] is None for f in json.loads(out)["fits"])


def test_dynamic_alone_is_refused(tmp_path):
    rec = recording("differential", velocity_period=0.01)
    steps = sysid.Recording("", rec.motors, rec.units, [r for r in rec.runs if r.test.startswith("dynamic")])
    with pytest.raises(sysid.SysIdError, match="no quasistatic test"):
        sysid.fit_recording(steps)


def bad_files(tmp_path):
    files = {}
    files["random bytes"] = tmp_path / "noise.bin"
    files["random bytes"].write_bytes(bytes(range(256)) * 4)
    files["json without SysId keys"] = tmp_path / "other.json"
    files["json without SysId keys"].write_text('{"hello": [1, 2, 3]}')
    files["an arm"] = tmp_path / "arm.json"
    files["an arm"].write_text(json.dumps({"test": "Arm", "units": "Rotations", "slow-forward": [[0, 1, 0, 0]]}))
    files["a mechanism we do not know"] = tmp_path / "turret.json"
    files["a mechanism we do not know"].write_text(json.dumps({"test": "Turret", "slow-forward": [[0, 1, 0, 0]]}))
    files["bad rows"] = tmp_path / "rows.json"
    files["bad rows"].write_text(json.dumps({"test": "Simple", "slow-forward": [[0, 1]]}))
    t = np.arange(0, 5, 0.005)
    still = {"test": "Simple", "units": "Rotations", "unitsPerRotation": 1.0}
    for key in sysid.JSON_TESTS:
        still[key] = np.column_stack([t, np.full_like(t, 3.0), 0 * t, 0 * t]).tolist()
    files["a test with no motion"] = tmp_path / "still.json"
    files["a test with no motion"].write_text(json.dumps(still))
    files["missing"] = tmp_path / "missing.json"
    files["a folder"] = tmp_path
    files["a WPILOG that is not SysId's"] = tmp_path / "other.wpilog"
    files["a WPILOG that is not SysId's"].write_bytes(b"WPILOG" + bytes([0, 1, 0, 0, 0, 0]))
    return files


@pytest.mark.parametrize("case", ["random bytes", "json without SysId keys", "an arm", "a mechanism we do not know",
                                  "bad rows", "a test with no motion", "missing", "a folder",
                                  "a WPILOG that is not SysId's"])
def test_bad_input_gets_one_line(tmp_path, capsys, case):
    if "WPILOG" in case:
        wpiutil()
    code, out, err = cli(capsys, bad_files(tmp_path)[case])
    assert code == 1 and out == "" and err.count("\n") == 1 and "Traceback" not in err, err
    expected = {"random bytes": "not SysId data", "json without SysId keys": "not SysId data",
                "an arm": "'Arm' is not supported", "a mechanism we do not know": "'Turret' is not supported",
                "bad rows": "rows must have 4 numbers", "a test with no motion": "no motion",
                "missing": "cannot read", "a folder": "cannot read", "a WPILOG that is not SysId's": "not SysId data"}
    assert expected[case] in err, err


def test_missing_wpiutil_is_one_line(tmp_path, monkeypatch, capsys):
    (tmp_path / "x.wpilog").write_bytes(b"WPILOG" + bytes([0, 1, 0, 0, 0, 0]))
    monkeypatch.setitem(sys.modules, "wpiutil.log", None)  # import wpiutil.log raises ImportError
    code, _, err = cli(capsys, tmp_path / "x.wpilog")
    assert code == 1 and "robotpy-wpiutil" in err and "diffswerve-lite[sysid]" in err and err.count("\n") == 1


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="test must be one of"):
        sysid.fit_feedforward([("sideways", [0, 1, 2], [1, 1, 1], [0, 1, 2])])
    with pytest.raises(ValueError, match="must have one length"):
        sysid.fit_feedforward([("dynamic-forward", [0, 1, 2], [1, 1], [0, 1, 2])])
    with pytest.raises(ValueError, match="max_voltage must be positive"):
        sysid.fit_feedforward([], max_voltage=-1)
    with pytest.raises(ValueError, match="mode must be 'common' or 'differential'"):
        sysid.synthetic_recording(TRUTH, "sideways")
    with pytest.raises(TypeError, match="constants must be a CoupledConstants"):
        sysid.synthetic_recording(ds.ModuleConstants())
    with pytest.raises(ValueError, match="units must be angular"):
        sysid.Fit("x", 0.1, 0.1, 0.1, 1.0, 0.0, "meters", 10).per_radian()


@pytest.mark.slow  # 5 s: a fresh interpreter imports the package and the WPILOG reader
def test_command_line_runs_as_a_module(tmp_path):
    """python -m: no warning (the package does not import sysid eagerly), a table, exit 0."""
    sysid.write_json(recording("common", velocity_period=0.01), tmp_path / "c.json")
    # Warnings are errors, but for the third-party ones pyproject.toml's filterwarnings ignores (matplotlib < 3.9
    # on pyparsing >= 3.3, in the floor environment).
    ignored = ["-W", "ignore::DeprecationWarning:matplotlib._fontconfig_pattern",
               "-W", "ignore::DeprecationWarning:matplotlib._mathtext"]
    result = subprocess.run([sys.executable, "-W", "error", *ignored, "-m", "diffswerve_lite.sysid",
                             str(tmp_path / "c.json")], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and result.stderr == "", result.stderr
    assert result.stdout.splitlines()[3].startswith("common")
    bad = subprocess.run([sys.executable, "-m", "diffswerve_lite.sysid", str(tmp_path / "none.json")],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 1 and bad.stderr.count("\n") == 1 and "Traceback" not in bad.stderr


def test_robot_sink_calls_wpilibs_sysidroutinelog(monkeypatch):
    """WpilibSysIdLog against a stand-in for robotpy's wpilib.sysid (wpilib itself runs on the robot only):
    one SysIdRoutineLog per routine, recordState with WPILib's State, voltage() and the units Java logs."""
    import enum
    import types
    calls = []

    class State(enum.Enum):
        kQuasistaticForward, kQuasistaticReverse, kDynamicForward, kDynamicReverse, kNone = range(5)

    class MotorLog:
        def __init__(self, name):
            self.name = name

        def voltage(self, volts):
            calls.append((self.name, "voltage", volts))
            return self

        def value(self, quantity, value, unit):
            calls.append((self.name, quantity, value, unit))
            return self

    class SysIdRoutineLog:
        def __init__(self, name):
            calls.append(("log", name))

        def recordState(self, state):
            calls.append(("state", state))

        def motor(self, name):
            return MotorLog(name)

    module = types.ModuleType("wpilib.sysid")
    module.State, module.SysIdRoutineLog = State, SysIdRoutineLog
    monkeypatch.setitem(sys.modules, "wpilib", types.ModuleType("wpilib"))
    monkeypatch.setitem(sys.modules, "wpilib.sysid", module)
    namespace = robot_code_namespace()
    routine = namespace["DiffSwerveSysId"](namespace["WpilibSysIdLog"]())
    routine.start("common", "quasistatic-reverse", 10.0)
    routine.update(12.0, [2 * math.pi, 0.0], [math.pi, -math.pi])
    routine.stop()
    assert calls == [("log", "diffswerve-common"),
                     ("top", "voltage", -0.5), ("top", "position", 1.0, "Rotation"),
                     ("top", "velocity", 0.5, "Rotation per Second"),
                     ("bottom", "voltage", -0.5), ("bottom", "position", 0.0, "Rotation"),
                     ("bottom", "velocity", -0.5, "Rotation per Second"),
                     ("state", State.kQuasistaticReverse), ("state", State.kNone)]


def test_java_code_mirrors_the_sysid_routine():
    from diffswerve_lite.robot import java_code
    java = java_code()
    for piece in ("public static class SysId", 'new SysIdRoutineLog("diffswerve-" + m)', "RAMP_RATE = 0.25",
                  "STEP_VOLTAGE = 7.0", "TIMEOUT = 10.0", "recordState(SysIdRoutineLog.State.kNone)",
                  "angularPosition(Rotations.of(positions[i] / (2 * Math.PI)))",
                  "angularVelocity(RotationsPerSecond.of(velocities[i] / (2 * Math.PI)))",
                  'mode.equals("common") ? top : -top'):
        assert piece in java, piece
    python = python_code()
    assert "SYSID_RAMP_RATE = 0.25" in python and "SYSID_STEP_VOLTAGE = 7.0" in python


# One module's constants, for the robot code ------------------------------------------------------

def both_modes_fits():
    return [fit for mode in ("common", "differential")
            for fit in sysid.fit_recording(recording(mode, velocity_period=0.01), prefix=f"diffswerve-{mode}/")]


def test_module_constants_from_both_modes():
    fits = both_modes_fits()
    constants = sysid.module_constants(fits, TRUTH.turn_ratio)
    assert isinstance(constants, ds.CoupledConstants) and constants.turn_ratio == TRUTH.turn_ratio
    common, differential = (next(f for f in fits if f.name.endswith("/" + m)).per_radian()
                            for m in ("common", "differential"))
    assert constants.kv == pytest.approx((common.kv + differential.kv) / 2, rel=1e-12)
    assert constants.ks == pytest.approx((common.ks + differential.ks) / 2, rel=1e-12)
    assert (constants.ka_common, constants.ka_differential) == (common.ka, differential.ka)
    assert constants.kv == pytest.approx(TRUTH.kv, rel=0.01) and constants.ks == pytest.approx(TRUTH.ks, rel=0.05)
    assert constants.ka_differential == pytest.approx(TRUTH.ka_differential, rel=0.08)


def test_module_constants_refuses_a_missing_mode_or_ka():
    fits = both_modes_fits()
    with pytest.raises(ValueError, match="got no 'differential' fit"):
        sysid.module_constants([f for f in fits if not f.name.endswith("differential")], 0.05)
    no_ka = [sysid.Fit(f.name, f.ks, f.kv, None, f.r2, f.rms, f.units, f.samples, "no dynamic test")
             if f.name.endswith("/common") else f for f in fits]
    with pytest.raises(ValueError, match="the 'common' fit has no K_a .no dynamic test"):
        sysid.module_constants(no_ka, 0.05)
    with pytest.raises(ValueError, match="one 'common' fit, got two"):
        sysid.module_constants(fits + fits, 0.05)
    with pytest.raises(TypeError, match="fits must hold Fit objects"):
        sysid.module_constants([1.0], 0.05)
    with pytest.raises(ValueError, match="turn_ratio"):
        sysid.module_constants(fits, float("nan"))


def test_command_line_writes_the_constants_file(tmp_path, capsys):
    wpiutil()
    common, differential = (recording(mode, velocity_period=0.01) for mode in ("common", "differential"))
    later = sysid.Recording(differential.name, differential.motors, differential.units,
                            [sysid.Run(r.test, r.t + 1000.0, r.voltage, r.position, r.velocity)
                             for r in differential.runs])
    write_recording([common, later], tmp_path / "both.wpilog")
    before = set(tmp_path.iterdir())
    code, out, err = cli(capsys, tmp_path / "both.wpilog", "--constants", str(tmp_path / "module.json"),
                         "--turn-ratio", "0.05")
    assert code == 0 and err == "", err
    assert set(tmp_path.iterdir()) - before == {tmp_path / "module.json"}  # that file only
    data = json.loads((tmp_path / "module.json").read_text())
    constants = ds.CoupledConstants(**{k: data[k] for k in ("kv", "ka_common", "ka_differential", "turn_ratio", "ks")})
    assert constants == sysid.module_constants(sysid.fit_file(tmp_path / "both.wpilog"), 0.05)
    with pytest.raises(SystemExit) as exit_:
        sysid.main([str(tmp_path / "both.wpilog"), "--constants", str(tmp_path / "module.json")])
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and "--turn-ratio" in err and err.count("\n") == 1
    code, _, err = cli(capsys, tmp_path / "both.wpilog", "--constants", str(tmp_path / "both.wpilog"),
                       "--turn-ratio", "0.05")
    assert code == 1 and "other than the log" in err and err.count("\n") == 1
    sysid.write_json(common, tmp_path / "common.json")
    code, _, err = cli(capsys, tmp_path / "common.json", "--constants", str(tmp_path / "c.json"), "--turn-ratio", "1")
    assert code == 1 and "no 'differential' fit" in err and not (tmp_path / "c.json").exists()
