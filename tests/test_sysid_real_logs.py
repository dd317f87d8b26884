"""SysId on real teams' logs (../shared/data/sysid beside the clone, with its README): the team's units, WPILib
SysId's own published gains reproduced by method='sysid', our common-mode fit beside the two sides', a dead
channel. Skipped, saying why, where the folder is absent."""

import pathlib
import subprocess
import sys

import numpy as np
import pytest

from diffswerve_lite import sysid

SHARED = pathlib.Path(__file__).resolve().parents[1].parent / "shared" / "data" / "sysid"
BUILTIN = "frc5409_dunkirk__builtin_sysid_data20220224-162846.json"  # Drivetrain, Meters, unitsPerRotation 0.3192
SHOOTER = "team581__compbot_spu_data_simple.json"  # Simple, Radians, unitsPerRotation 2 pi
DEAD_RIGHT = "frc5409_dunkirk__sysid_data20220224-153404.json"  # its right encoder reads 0 throughout
# What the teams published from SysId (the folder's README): Ks V, Kv V/(unit/s), Ka V/(unit/s^2).
PUBLISHED = {BUILTIN: (0.61192, 5.041, 0.31042), SHOOTER: (0.019184, 0.17836, 0.002161)}
SETTINGS = {BUILTIN: dict(test_duration=1.65), SHOOTER: {}}  # 5409's GUI: window 1, default threshold, 1.65 s


def shared(name):
    path = SHARED / name
    if not path.is_file():
        pytest.skip(f"the real SysId logs are not beside the clone (../shared/data/sysid/{name})")
    return path


def by_name(fits):
    return {fit.name: fit for fit in fits}


def fit_sysid(name):
    """method='sysid' on a shared log; 5409's "Combined" fit has SysId's own R^2 of 0.389, which is warned of."""
    if name != BUILTIN:
        return sysid.fit_file(shared(name), method="sysid", **SETTINGS[name])
    with pytest.warns(sysid.SysIdWarning, match=r"combined: SysId's R\^2 is 0\.389"):
        return sysid.fit_file(shared(name), method="sysid", **SETTINGS[name])


@pytest.mark.parametrize("name", [BUILTIN, SHOOTER])
def test_method_sysid_gives_the_published_gains(name):
    """WPILib SysId's analysis, reproduced: every gain within 1 % (measured: within 0.01 %)."""
    fits = by_name(fit_sysid(name))
    fit = fits["combined" if name == BUILTIN else "motor"]  # 5409 published SysId's "Combined" drivetrain fit
    assert fit.method == "sysid"
    assert (fit.ks, fit.kv, fit.ka) == pytest.approx(PUBLISHED[name], rel=0.01)
    if name == BUILTIN:
        assert fit.r2 == pytest.approx(0.38933, rel=0.01)  # SysId's acceleration R^2 in the same screenshot


@pytest.mark.parametrize("name", [BUILTIN, SHOOTER])
def test_default_fit_is_in_the_teams_units(name):
    """K_v in the team's units (V/(m/s), V/(rad/s)) within 5 % of the published one (measured: +0.4 %, +0.2 %)."""
    fits = sysid.fit_file(shared(name))
    expected_units = "meters" if name == BUILTIN else "radians"
    assert {fit.units for fit in fits} == {expected_units}
    for fit in fits:
        assert fit.kv == pytest.approx(PUBLISHED[name][1], rel=0.05), fit
        assert fit.ks == pytest.approx(PUBLISHED[name][0], rel=0.15), fit


def test_radian_log_converts_to_radians_unchanged():
    (fit,) = sysid.fit_file(shared(SHOOTER))
    assert fit.per_radian().kv == fit.kv and fit.per_radian().ka == fit.ka


def test_common_fit_agrees_with_the_two_sides():
    """Where the two sides agree (5409 built-in: their K_a within 3 %), the common fit's K_a is within 20 % of
    their mean (measured: +0.1 %); before, averaging the sides row by row put it 27-52 % below on real logs."""
    fits = by_name(sysid.fit_file(shared(BUILTIN)))
    left, right, common = fits["left"].ka, fits["right"].ka, fits["common"].ka
    assert abs(left / right - 1) < 0.05
    assert common == pytest.approx((left + right) / 2, rel=0.20)


def test_methods_differ_in_ka_as_notebook_10_says():
    """Ours is 2-3x SysId's per-side K_a on the 5409 log (it drops the repeated rows SysId keeps)."""
    ours, theirs = by_name(sysid.fit_file(shared(BUILTIN))), by_name(fit_sysid(BUILTIN))
    for side in ("left", "right"):
        assert 1.5 < ours[side].ka / theirs[side].ka < 3.5
        assert ours[side].kv == pytest.approx(theirs[side].kv, rel=0.02)


def test_a_dead_channel_fits_the_good_side_with_a_warning():
    path = shared(DEAD_RIGHT)
    with pytest.warns(sysid.SysIdWarning) as caught:
        fits = by_name(sysid.fit_file(path))
    messages = [str(w.message) for w in caught]
    assert any("'right' reads no motion" in m for m in messages), messages
    assert "right" not in fits and "left" in fits and fits["left"].ka > 0


@pytest.mark.slow  # 3 s: a fresh interpreter
def test_command_line_prints_both_methods_notes_and_no_traceback():
    path = shared(BUILTIN)
    for method, expected in (("ours", "--method sysid"), ("sysid", "default method")):
        result = subprocess.run([sys.executable, "-m", "diffswerve_lite.sysid", str(path), "--method", method],
                                capture_output=True, text=True, timeout=120)
        assert result.returncode == 0 and "Traceback" not in result.stderr, result.stderr
        assert expected in result.stdout.splitlines()[-1]
        assert "meters" in result.stdout
    kv = [float(line.split()[2]) for line in result.stdout.splitlines() if line.startswith("combined")]
    assert np.allclose(kv, 5.041, rtol=1e-3)
