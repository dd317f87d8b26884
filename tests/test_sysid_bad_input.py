"""SysId's hostile and silent cases: each gets one clear line (or a warning) naming what was expected."""

import json
import os

import numpy as np
import pytest

import diffswerve_lite as ds
from diffswerve_lite import sysid
from wpilog_writer import WpilogWriter, write_recording

TRUTH = ds.CoupledConstants.from_mode_ratio(4.0, ks=0.2)
SHORT = dict(quasistatic_seconds=4.0, ramp_rate=0.75, dynamic_seconds=0.8, velocity_period=0.01)


def cli(capsys, *args):
    code = sysid.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(capsys, *args):
    code, out, err = cli(capsys, *args)
    assert code == 1 and out == "" and err.count("\n") == 1 and "Traceback" not in err, err
    return err


def wpiutil():
    return pytest.importorskip("wpiutil.log", reason="robotpy-wpiutil (the sysid extra) needs glibc >= 2.35")


def simple_json(tmp_path, rows_of, **extra):
    data = {"test": "Simple", "units": "Rotations", "unitsPerRotation": 1.0, **extra}
    for key in sysid.JSON_TESTS:
        data[key] = rows_of(key)
    path = tmp_path / "log.json"
    path.write_text(json.dumps(data))
    return path


# Files that are not files ---------------------------------------------------------------------------

@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this system")
def test_a_fifo_is_refused_without_blocking(tmp_path, capsys):
    os.mkfifo(tmp_path / "pipe")
    err = one_line_error(capsys, tmp_path / "pipe")
    assert "not a regular file" in err


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero on this system")
def test_an_endless_device_is_refused_without_reading(capsys):
    err = one_line_error(capsys, "/dev/zero")
    assert "not a regular file" in err


def test_a_file_beyond_the_size_bound_is_refused_before_reading(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("diffswerve_lite.sysid.reading.MAX_FILE_BYTES", 1000)
    (tmp_path / "big.json").write_bytes(b" " * 2000)
    err = one_line_error(capsys, tmp_path / "big.json")
    assert "more than the bound" in err and "MAX_FILE_BYTES" in err


# JSON that would overflow or recurse ----------------------------------------------------------------

def test_a_huge_integer_is_refused(tmp_path, capsys):
    path = tmp_path / "huge.json"
    path.write_text('{"test": "Simple", "slow-forward": [[0, 1, 10' + "0" * 400 + ', 0]]}')
    err = one_line_error(capsys, path)
    assert "beyond the float range" in err


def test_deep_nesting_is_refused(tmp_path, capsys):
    path = tmp_path / "deep.json"
    path.write_text('{"test": "Simple", "slow-forward": ' + "[" * 100000 + "]" * 100000 + "}")
    err = one_line_error(capsys, path)
    assert "nested too deeply" in err


def test_missing_units_per_rotation_is_named(tmp_path, capsys):
    path = simple_json(tmp_path, lambda key: [[0, 1, 0, 0]])
    data = json.loads(path.read_text())
    del data["unitsPerRotation"]
    path.write_text(json.dumps(data))
    assert "'unitsPerRotation' must be a positive number" in one_line_error(capsys, path)


# Silent wrong fits, now refused or warned -------------------------------------------------------------

def test_a_drivetrain_layout_labelled_simple_is_refused(tmp_path, capsys):
    rec = sysid.synthetic_recording(TRUTH, "common", seed=3, **SHORT)
    sysid.write_json(rec, tmp_path / "drive.json")
    data = json.loads((tmp_path / "drive.json").read_text())
    data["test"] = "Simple"
    (tmp_path / "drive.json").write_text(json.dumps(data))
    err = one_line_error(capsys, tmp_path / "drive.json")
    assert "rows must have 4 numbers for 'Simple'" in err and "'Drivetrain' layout" in err


def test_a_velocity_column_holding_a_position_is_refused():
    """The wrong-layout case that used to fit silently (R^2 near 1): what is read as velocity is a position."""
    rec = sysid.synthetic_recording(TRUTH, "differential", seed=3, **SHORT)
    swapped = sysid.Recording("", rec.motors, rec.units, [sysid.Run(r.test, r.t, r.voltage, r.position, r.position)
                                                           for r in rec.runs])
    with pytest.raises(sysid.SysIdError, match="the position changes .* times the integral of the velocity"):
        sysid.fit_recording(swapped)


def test_a_negative_kv_is_refused():
    """A ramp where more voltage goes with less speed: V does not drive v (a sign or layout error)."""
    t = np.arange(0, 4, 0.005)
    speed = 1 + 5 * t
    runs = [(test, t, sign * (2 - 0.05 * speed), sign * speed)
            for test, sign in (("quasistatic-forward", 1.0), ("quasistatic-reverse", -1.0))]
    with pytest.raises(sysid.SysIdError, match="negative K_v"):
        sysid.fit_feedforward(runs)


def test_constant_voltage_is_refused():
    t = np.arange(0, 4, 0.005)
    rng = np.random.default_rng(0)
    runs = [(test, t, np.full_like(t, 3.0 if test.endswith("forward") else -3.0),
             (1.0 if test.endswith("forward") else -1.0) * (1 + 0.01 * rng.standard_normal(t.size)))
            for test in sysid.TESTS]
    with pytest.raises(sysid.SysIdError, match="quasistatic voltage is constant"):
        sysid.fit_feedforward(runs)


def test_an_empty_test_warns(tmp_path):
    rec = sysid.synthetic_recording(TRUTH, "differential", seed=3, **SHORT)
    sysid.write_json(rec, tmp_path / "log.json")
    data = json.loads((tmp_path / "log.json").read_text())
    data["fast-forward"] = []
    (tmp_path / "log.json").write_text(json.dumps(data))
    with pytest.warns(sysid.SysIdWarning, match="'fast-forward' test is empty"):
        fits = sysid.fit_file(tmp_path / "log.json")
    assert fits[-1].ka > 0


def test_a_low_r2_warns_and_says_what_it_means():
    rec = sysid.synthetic_recording(TRUTH, "differential", seed=3, **SHORT, velocity_noise=1.0)
    with pytest.warns(sysid.SysIdWarning, match=r"R\^2 is 0\.\d+: the fit explains only \d+ % of"):
        sysid.fit_recording(rec)


def test_a_low_r2_warns_with_method_sysid_too():
    """SysId's own R^2 (a real 2023 drivetrain log gives 0.09) gets the same warning as ours, saying whose it is."""
    rec = sysid.synthetic_recording(TRUTH, "differential", seed=3, **SHORT, velocity_noise=1.0)
    with pytest.warns(sysid.SysIdWarning, match=r"SysId's R\^2 is 0\.\d+: the fit explains only"):
        sysid.fit_recording(rec, method="sysid")


def with_voltage_offset(rec, offset):
    """``rec`` with each driven voltage ``offset`` V nearer 0 than the motors got (K_s comes out ``offset`` lower)."""
    return sysid.Recording(rec.name, rec.motors, rec.units,
                           [sysid.Run(r.test, r.t, r.voltage - offset * np.sign(r.voltage), r.position, r.velocity)
                            for r in rec.runs])


@pytest.mark.parametrize("method", sysid.METHODS)
def test_a_negative_ks_warns(method):
    """A real swerve log fitted K_s -0.68 V on one side without a word; friction cannot push, so it warns."""
    rec = sysid.synthetic_recording(TRUTH, "differential", seed=3, **SHORT)
    with pytest.warns(sysid.SysIdWarning, match=r"K_s is negative \(-0\.\d+ V\): friction cannot push") as caught:
        fits = sysid.fit_recording(with_voltage_offset(rec, 0.5), method=method)
    assert all(fit.ks < sysid.NEGATIVE_KS for fit in fits)
    assert len([w for w in caught if "K_s is negative" in str(w.message)]) == len(fits)  # one warning per fit


def test_a_positive_ks_does_not_warn():
    """The check can fail: the same log without the offset fits K_s 0.2 V, and nothing is said."""
    rec = sysid.synthetic_recording(TRUTH, "differential", seed=3, **SHORT)
    for method in sysid.METHODS:
        assert all(fit.ks > 0.1 for fit in sysid.fit_recording(rec, method=method))  # warnings are errors here


def test_sysid_logger_configuration_is_named(tmp_path, capsys):
    """Teams commit SysId's logger configuration (motor ports, gearing) beside their logs; it is not data."""
    config = {"counts per rotation": 2048.0, "gearing numerator": 6.75, "gearing denominator": 1.0,
              "is drivetrain": True, "motor controllers": ["TalonFX", "TalonFX"], "primary motor ports": [0, 2]}
    (tmp_path / "config.json").write_text(json.dumps(config))
    err = one_line_error(capsys, tmp_path / "config.json")
    assert "SysId's logger configuration" in err and "not recorded data" in err


@pytest.mark.parametrize("method, unit", [("ours", "rms [V]"), ("sysid", "rms [u/s^2]")])
def test_the_table_names_the_rms_unit_of_each_method(tmp_path, capsys, method, unit):
    """Ours is a voltage residual, SysId's an acceleration RMSE (a 100x larger number on a real shooter log)."""
    rec = sysid.synthetic_recording(TRUTH, "differential", seed=3, **SHORT)
    sysid.write_json(rec, tmp_path / "log.json")
    code, out, _ = cli(capsys, tmp_path / "log.json", "--method", method)
    assert code == 0 and unit in out.splitlines()[0]


def test_the_command_line_prints_warnings_on_one_line_each(tmp_path, capsys):
    rec = sysid.synthetic_recording(TRUTH, "differential", seed=3, **SHORT)
    sysid.write_json(rec, tmp_path / "log.json")
    data = json.loads((tmp_path / "log.json").read_text())
    data["fast-forward"] = []
    (tmp_path / "log.json").write_text(json.dumps(data))
    code, out, err = cli(capsys, tmp_path / "log.json")
    assert code == 0 and err.startswith("python -m diffswerve_lite.sysid: warning: log.json: the 'fast-forward'")
    assert "Traceback" not in err and all(line.startswith("python -m") for line in err.splitlines())


def test_one_dead_channel_fits_the_good_side_with_a_warning():
    rec = sysid.synthetic_recording(TRUTH, "common", seed=3, **SHORT)
    dead = sysid.Recording(rec.name, rec.motors, rec.units,
                           [sysid.Run(r.test, r.t, r.voltage, r.position * [1, 0], r.velocity * [1, 0])
                            for r in rec.runs])
    with pytest.warns(sysid.SysIdWarning, match="motor 'bottom' reads no motion"):
        fits = {fit.name: fit for fit in sysid.fit_recording(dead)}
    assert list(fits) == ["top", "common"] and fits["common"].ka == pytest.approx(fits["top"].ka)


# WPILOG ----------------------------------------------------------------------------------------------

def test_a_truncated_wpilog_says_truncated(tmp_path, capsys):
    wpiutil()
    rec = sysid.synthetic_recording(TRUTH, "differential", seed=3, **SHORT)
    write_recording(rec, tmp_path / "cut.wpilog", cut=5)
    with pytest.warns(sysid.SysIdWarning, match="truncated"):
        sysid.fit_file(tmp_path / "cut.wpilog")
    writer = WpilogWriter()
    writer.append(0.0, "sysid-test-state-x", "quasistatic-forward")
    writer.append(0.1, "voltage-m-x", 1.0, "Volt")
    writer.write(tmp_path / "short.wpilog", cut=3)
    err = one_line_error(capsys, tmp_path / "short.wpilog")
    assert "truncated" in err


def test_an_int64_state_entry_is_named(tmp_path, capsys):
    wpiutil()
    writer = WpilogWriter()
    writer.append(0.0, "sysid-test-state-x", 3, kind="int64")
    writer.write(tmp_path / "int.wpilog")
    err = one_line_error(capsys, tmp_path / "int.wpilog")
    assert "must be a string entry" in err and "'int64'" in err


def test_a_state_entry_without_data_is_named(tmp_path, capsys):
    wpiutil()
    writer = WpilogWriter()
    writer.append(0.0, "voltage-m-x", 1.0, "Volt")
    writer.append(0.0, "sysid-test-state-x", "none")
    writer.records.pop()  # the state entry's start record stays, its one value goes
    writer.write(tmp_path / "empty.wpilog")
    err = one_line_error(capsys, tmp_path / "empty.wpilog")
    assert "has no data" in err


# The generator's bounds -----------------------------------------------------------------------------

@pytest.mark.parametrize("options", [dict(quasistatic_seconds=1e6), dict(log_period=1e-7, clock_jitter=0.0),
                                     dict(quasistatic_seconds=1e300), dict(repeats=1000, quasistatic_seconds=600)])
def test_a_huge_synthetic_log_is_refused_before_allocating(options):
    with pytest.raises(ValueError, match="more than the bound of 10 s and 1 GiB"):
        sysid.synthetic_recording(TRUTH, "common", **options)


@pytest.mark.parametrize("seed", [-1, 1.5, True, "1"])
def test_a_bad_seed_is_named(seed):
    with pytest.raises(ValueError, match="seed must be a non-negative integer"):
        sysid.synthetic_recording(TRUTH, "common", seed=seed)


def test_bad_frame_timing_is_named():
    with pytest.raises(ValueError, match="frame_offsets must be a pair"):
        sysid.synthetic_recording(TRUTH, "common", velocity_period=0.01, frame_offsets=(0.0, 0.02))
    with pytest.raises(ValueError, match="velocity_period must be a number or a pair"):
        sysid.synthetic_recording(TRUTH, "common", velocity_period=(0.01, 0.02, 0.03))


def test_method_is_named():
    rec = sysid.synthetic_recording(TRUTH, "common", seed=3, **SHORT)
    with pytest.raises(ValueError, match="method must be one of 'ours', 'sysid'"):
        sysid.fit_recording(rec, method="frc-char")
    with pytest.raises(ValueError, match="test_duration is SysId's setting"):
        sysid.fit_recording(rec, test_duration=1.0)

