"""SysId's WPILOG as WPILib writes it: recorded by robotpy's own SysIdRoutine in simulation and fitted back;
the unit names of Java, C++ and robotpy; a test-state entry and motor entries chosen by name; routine names
that are suffixes of each other; the mode fits under per-motor frame timing and 50 Hz logging."""

import math
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import diffswerve_lite as ds
from diffswerve_lite import sysid
from wpilog_writer import write_recording

TRUTH = ds.CoupledConstants.from_mode_ratio(4.0, ks=0.2)  # ka_common 0.0005, ka_differential 0.002
SHORT = dict(quasistatic_seconds=4.0, ramp_rate=0.75, dynamic_seconds=0.8, velocity_period=0.01)
RECORDER = pathlib.Path(__file__).with_name("sysid_routine_recorder.py")


def wpiutil():
    return pytest.importorskip("wpiutil.log", reason="robotpy-wpiutil (the sysid extra) needs glibc >= 2.35")


def true_ka(mode):
    return TRUTH.ka_common if mode == "common" else TRUTH.ka_differential


def errors(fit, mode):
    radians = fit.per_radian()
    return radians.ks / TRUTH.ks - 1, radians.kv / TRUTH.kv - 1, radians.ka / true_ka(mode) - 1


# Recorded by WPILib's own SysIdRoutine ------------------------------------------------------------------

@pytest.mark.slow  # 5-10 s: a fresh interpreter imports robotpy and runs 2 x 4 tests at 50 Hz in simulation
def test_a_log_recorded_by_robotpys_sysidroutine_fits_back(tmp_path):
    """robotpy 2026's commands2.sysid.SysIdRoutine, 20 ms loop, on FrictionPlant with known constants: K_v within
    2 %, differential K_a within 5 %, common K_a within 15 % (measured: -0.1 %, -1.2 %, -13 %: the central
    difference over 20 ms on the common mode's 22 ms time constant, sinh(x)/x at x = 0.92 is 1.15)."""
    pytest.importorskip("commands2.sysid", reason="robotpy (wpilib, commands2) is not installed")
    result = subprocess.run([sys.executable, str(RECORDER), str(tmp_path), "sysid.wpilog"], capture_output=True,
                            text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-2000:]
    recordings = {rec.name: rec for rec in sysid.read(tmp_path / "sysid.wpilog")}
    assert set(recordings) == {"module-common", "module-differential"}
    for rec in recordings.values():
        assert rec.units == "rotations"  # robotpy writes 'turn' and 'turns_per_second'
        assert np.median(np.diff(rec.runs[0].t)) == pytest.approx(0.02, abs=1e-4)  # SysIdRoutine logs at 50 Hz
    fits = {fit.name: fit for fit in sysid.fit_file(tmp_path / "sysid.wpilog")}
    for mode, ka_tolerance in (("common", 0.15), ("differential", 0.05)):
        _, kv_error, ka_error = errors(fits[f"module-{mode}/{mode}"], mode)
        assert abs(kv_error) < 0.02 and abs(ka_error) < ka_tolerance, (mode, kv_error, ka_error)
    constants = sysid.module_constants(fits.values(), TRUTH.turn_ratio)
    assert constants.kv == pytest.approx(TRUTH.kv, rel=0.02)
    theirs = {fit.name: fit for fit in sysid.fit_file(tmp_path / "sysid.wpilog", method="sysid")}
    assert theirs["module-differential/top"].kv == pytest.approx(fits["module-differential/top"].kv, rel=0.02)


# Units and entries -----------------------------------------------------------------------------------

@pytest.mark.parametrize("position, velocity, units", [("Rotation", "Rotation per Second", "rotations"),
                                                       ("turn", "turns_per_second", "rotations"),
                                                       ("Radian", "Radian per Second", "radians"),
                                                       ("meter", "meters_per_second", "meters")])
def test_unit_names_of_java_cpp_and_robotpy(tmp_path, position, velocity, units):
    wpiutil()
    rec = sysid.synthetic_recording(TRUTH, "differential", seed=3, **SHORT)
    write_recording(rec, tmp_path / "log.wpilog", units={"position": position, "velocity": velocity})
    fits = sysid.fit_file(tmp_path / "log.wpilog")
    assert {fit.units for fit in fits} == {units}
    if units == "meters":
        with pytest.raises(ValueError, match="units must be angular"):
            fits[-1].per_radian()
    else:
        per_rotation = {"rotations": 2 * math.pi, "radians": 1.0}[units]
        assert fits[-1].per_radian().kv == pytest.approx(fits[-1].kv / per_rotation)


def test_the_state_entry_and_the_motor_entries_can_be_chosen(tmp_path, capsys):
    """AdvantageKit's /RealOutputs/ prefix is found; other names are chosen as SysId's data selector does."""
    wpiutil()
    rec = sysid.synthetic_recording(TRUTH, "differential", seed=3, **SHORT)
    write_recording(rec, tmp_path / "akit.wpilog", prefix="/RealOutputs/")
    expected = [x for f in sysid.fit_recording(rec) for x in (f.ks, f.kv, f.ka)]
    found = sysid.fit_file(tmp_path / "akit.wpilog")
    assert [x for f in found for x in (f.ks, f.kv, f.ka)] == pytest.approx(expected, rel=1e-9)
    name = rec.name
    chosen = sysid.fit_file(tmp_path / "akit.wpilog", state_entry=f"/RealOutputs/sysid-test-state-{name}",
                            entries={"voltage": f"/RealOutputs/voltage-top-{name}",
                                     "position": f"/RealOutputs/position-top-{name}",
                                     "velocity": f"/RealOutputs/velocity-top-{name}"})
    assert [f.name for f in chosen] == ["motor"] and chosen[0].kv == pytest.approx(found[0].kv, rel=1e-9)
    code = sysid.main([str(tmp_path / "akit.wpilog"), "--state-entry", "/nope"])
    err = capsys.readouterr().err
    assert code == 1 and "state_entry '/nope' is not in the log" in err and err.count("\n") == 1
    code = sysid.main([str(tmp_path / "akit.wpilog"), "--entry", f"voltage=/RealOutputs/voltage-top-{name}",
                       "--entry", f"position=/RealOutputs/position-top-{name}",
                       "--entry", f"velocity=/RealOutputs/velocity-top-{name}"])
    assert code == 0, capsys.readouterr().err


def test_routine_names_that_are_suffixes_of_each_other(tmp_path):
    """'drive' and 'swerve-drive' in one log: each routine gets its own entries (before, both were lost)."""
    wpiutil()
    common, differential = (sysid.synthetic_recording(TRUTH, mode, seed=3, **SHORT, name=name)
                            for mode, name in (("common", "x"), ("differential", "swerve")))
    drive = sysid.Recording("drive", common.motors, common.units, common.runs)
    swerve = sysid.Recording("swerve-drive", differential.motors, differential.units,
                             [sysid.Run(r.test, r.t + 1000.0, r.voltage, r.position, r.velocity)
                              for r in differential.runs])
    write_recording([drive, swerve], tmp_path / "both.wpilog")
    fits = {fit.name: fit for fit in sysid.fit_file(tmp_path / "both.wpilog")}
    assert set(fits) == {"drive/top", "drive/bottom", "drive/common", "swerve-drive/top", "swerve-drive/bottom",
                         "swerve-drive/differential"}
    assert fits["drive/common"].ka == pytest.approx(sysid.fit_recording(common)[-1].ka, rel=1e-9)


# Mode fits under real frame timing ---------------------------------------------------------------------

@pytest.mark.parametrize("mode, log_period, periods, offsets, ka_tolerance", [
    ("common", 0.005, 0.01, (0.0, 0.005), 0.06),  # frames 5 ms apart: before, -51 % common
    ("differential", 0.005, 0.01, (0.0, 0.005), 0.03),  # before, -42 % differential
    ("common", 0.005, (0.01, 0.02), (0.002, 0.013), 0.10),  # 10 and 20 ms frames
    ("differential", 0.02, (0.01, 0.02), (0.004, 0.009), 0.03),  # SysIdRoutine's 50 Hz log
])
def test_mode_fits_survive_per_motor_frame_timing(mode, log_period, periods, offsets, ka_tolerance):
    """Each motor's status frame on its own phase and period: the mode fit differentiates each motor's own
    fresh samples (measured: common -3 %, -7 %; differential -0.2 %, -1 %). The remaining common-mode bias is
    the central difference on its 22 ms time constant, which the 5 ms frames case shows going away."""
    rec = sysid.synthetic_recording(TRUTH, mode, seed=4, **{**SHORT, "velocity_period": periods},
                                    log_period=log_period, clock_jitter=0.0 if log_period > 0.01 else 0.001,
                                    frame_offsets=offsets)
    fit = {f.name: f for f in sysid.fit_recording(rec)}[mode]
    ks_error, kv_error, ka_error = errors(fit, mode)
    assert abs(kv_error) < 0.01 and abs(ka_error) < ka_tolerance, (kv_error, ka_error)


@pytest.mark.parametrize("mode, old_below, new_within", [("common", -0.5, 0.2), ("differential", -0.25, 0.03)])
def test_averaging_the_motors_row_by_row_was_the_cause(mode, old_below, new_within):
    """The mechanism, checked: 20 ms frames 5 ms apart, fitted on the row-by-row average of the two motors (the
    old mode channel) and on each motor's own rows (measured: common -62 % against -14 %, differential -38 %
    against -1 %): change that one thing and the bias comes back. (With 10 ms frames 5 ms apart the average
    happens to be a finer clock and its common K_a is closer: 0 % against -4 %.)"""
    rec = sysid.synthetic_recording(TRUTH, mode, seed=4, **{**SHORT, "velocity_period": 0.02},
                                    frame_offsets=(0.0, 0.005))
    sign = 1.0 if mode == "common" else -1.0
    averaged = [(run.test, run.t, (run.voltage[:, 0] + sign * run.voltage[:, 1]) / 2,
                 (run.velocity[:, 0] + sign * run.velocity[:, 1]) / 2) for run in rec.runs]
    old = sysid.fit_feedforward(averaged, units="rotations")
    new = {f.name: f for f in sysid.fit_recording(rec)}[mode]
    assert errors(old, mode)[2] < old_below and abs(errors(new, mode)[2]) < new_within
