"""The robot project (diffswerve_lite.robot_project): the command, and the project in WPILib's simulator.

The simulator test runs the generated project the way a team does (``python -m robotpy test``, pyfrc's
plugin: simulated time, the Driver Station enabled and disabled, the physics engine), on a simulated
module whose constants this test knows and the project does not: first the SysId routine on a project
generated from the paper's constants, then the design built from that fit.
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import subprocess
import sys
import types

import numpy as np
import pytest

from diffswerve_lite import robot_project, sysid
from diffswerve_lite.coupled import CoupledConstants, coupled_plant_model
from diffswerve_lite.model import ModuleConstants
from diffswerve_lite.simulation import SimulationResult, turn_summary

MISSING = [name for name in ("wpilib", "commands2", "pyfrc") if importlib.util.find_spec(name) is None]
needs_robotpy = pytest.mark.skipif(bool(MISSING), reason=(
    f"robotpy's {', '.join(MISSING)} not installed: the robot extra (python -m pip install -e \".[robot]\" in the "
    "clone, wheels for glibc >= 2.35) runs the project in WPILib's simulator"))

# The simulated module: another team's (diffswerve_lite.sysid.EXAMPLE_TEAMS), far from the paper's model
# the first project is generated from: K_v 15 % lower, steering 40 % lighter, driving 2.4x heavier, K_s.
TRUE_MODULE = CoupledConstants(kv=0.0195, ka_common=0.0006, ka_differential=0.0024, turn_ratio=1 / 28, ks=0.15)
NOMINAL_JSON = {"kv": 0.023, "ka": 0.001, "turn_ratio": 1 / 28}  # the paper's ModuleConstants


def write_json(path, data):
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


def generate(capsys, *args):
    """The command line: (exit status, stdout, stderr)."""
    status = robot_project.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return status, out, err


def snapshot(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


# The command ----------------------------------------------------------------------------------------

def test_the_project_holds_every_file_and_records_what_it_wrote(tmp_path, capsys):
    constants = write_json(tmp_path / "fit.json", NOMINAL_JSON)
    status, out, err = generate(capsys, tmp_path / "robot", "--constants", constants)
    assert status == 0, err
    files = set(snapshot(tmp_path / "robot"))
    assert {"robot.py", "module.py", "diff_swerve_controller.py", "sysid_commands.py", "physics.py", "constants.py",
            "hardware.py", "README.md", "pyproject.toml", "tests/pyfrc_test.py", "tests/test_module.py",
            robot_project.MANIFEST} == files
    manifest = json.loads((tmp_path / "robot" / robot_project.MANIFEST).read_text())
    assert set(manifest["files"]) == files - {robot_project.MANIFEST, "hardware.py"}
    assert manifest["team"] == ["hardware.py"]
    text = (tmp_path / "robot" / "constants.py").read_text()
    assert "KA_COMMON = 0.001" in text and "UNCERTAINTY_CORNERS = [" in text
    assert "TOP_MOTOR_PWM = 0" in (tmp_path / "robot" / "hardware.py").read_text()
    readme = (tmp_path / "robot" / "README.md").read_text()  # what constants.py and hardware.py refer to
    assert "## Bring-up on the real robot" in readme and "ABSOLUTE_ENCODER_OFFSET" in readme
    for name in files - {robot_project.MANIFEST, "pyproject.toml", "README.md"}:  # every Python file compiles
        compile((tmp_path / "robot" / name).read_text(), name, "exec")
    pyproject = (tmp_path / "robot" / "pyproject.toml").read_text()
    assert 'robotpy_version = "2026.' in pyproject and 'components = ["commands2"]' in pyproject
    # A second run overwrites its own files and nothing else.
    status, _, err = generate(capsys, tmp_path / "robot", "--constants", constants)
    assert status == 0, err


@pytest.mark.slow  # a fresh Python imports the package: about 5 s
def test_a_fresh_python_gets_one_line_and_no_traceback(tmp_path):
    done = subprocess.run([sys.executable, "-m", "diffswerve_lite.robot_project", str(tmp_path / "robot"),
                           "--constants", str(tmp_path / "missing.json")], capture_output=True, text=True,
                          timeout=300, cwd=tmp_path)
    assert done.returncode == 1 and done.stdout == "" and len(done.stderr.splitlines()) == 1, done.stderr
    assert "cannot read" in done.stderr and "Traceback" not in done.stderr


def test_coupled_constants_as_sysid_writes_them(tmp_path):
    data = {name: getattr(TRUE_MODULE, name) for name in ("kv", "ka_common", "ka_differential", "turn_ratio", "ks")}
    assert robot_project.read_constants(write_json(tmp_path / "c.json", data)) == TRUE_MODULE
    assert robot_project.read_constants(write_json(tmp_path / "m.json", NOMINAL_JSON)) == ModuleConstants(
        turn_ratio=1 / 28)


@pytest.mark.parametrize("content, message", [
    (None, "cannot read"),
    ("{", "is not JSON"),
    ("[1, 2]", "must hold a JSON object"),
    ('{"kv": 0.02}', "must hold"),
    ('{"kv": -0.02, "ka": 0.001, "turn_ratio": 0.03}', "kv"),
    ('{"kv": true, "ka": 0.001, "turn_ratio": 0.03}', "must be numbers"),
    ('{"kv": 0.02, "ka": 0.001, "turn_ratio": 0.03, "gear": 1}', "unknown keys"),
])
def test_bad_constants_are_one_line_and_write_nothing(tmp_path, capsys, content, message):
    path = tmp_path / "fit.json"
    if content is not None:
        path.write_text(content)
    status, out, err = generate(capsys, tmp_path / "robot", "--constants", path)
    assert status == 1 and message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert not (tmp_path / "robot").exists()


def test_a_bad_design_is_refused(tmp_path, capsys):
    constants = write_json(tmp_path / "fit.json", NOMINAL_JSON)
    for design, message in (({"x_max": [1, 1]}, "x_max"), ({"gain": 3}, "unknown fields"),
                            ({"latency_compensation": True}, "latency_compensation")):
        status, _, err = generate(capsys, tmp_path / "robot", "--constants", constants, "--design",
                                  write_json(tmp_path / "design.json", design))
        assert status == 1 and message in err and len(err.strip().splitlines()) == 1, err
        assert not (tmp_path / "robot").exists()


def test_it_refuses_a_folder_holding_files_it_did_not_write(tmp_path, capsys):
    constants = write_json(tmp_path / "fit.json", NOMINAL_JSON)
    outdir = tmp_path / "robot"
    outdir.mkdir()
    (outdir / "robot.py").write_text("# the team's own robot\n")
    (outdir / "notes.txt").write_text("ours\n")
    before = snapshot(outdir)
    status, _, err = generate(capsys, outdir, "--constants", constants)
    assert status == 1 and "did not write" in err and len(err.strip().splitlines()) == 1, err
    assert snapshot(outdir) == before
    # --force writes beside the team's files, but never over one of them.
    status, _, err = generate(capsys, outdir, "--constants", constants, "--force")
    assert status == 1 and "robot.py" in err and "not written by this command" in err, err
    assert snapshot(outdir) == before
    (outdir / "robot.py").unlink()
    status, _, err = generate(capsys, outdir, "--constants", constants, "--force")
    assert status == 0, err
    assert (outdir / "notes.txt").read_text() == "ours\n"


def test_it_refuses_to_overwrite_a_file_changed_since_unless_forced(tmp_path, capsys):
    constants = write_json(tmp_path / "fit.json", NOMINAL_JSON)
    outdir = tmp_path / "robot"
    assert generate(capsys, outdir, "--constants", constants)[0] == 0
    edited = (outdir / "constants.py").read_text().replace("SIM_START_ANGLE = 0.0", "SIM_START_ANGLE = 0.5")
    (outdir / "constants.py").write_text(edited)
    status, _, err = generate(capsys, outdir, "--constants", constants)
    assert status == 1 and "constants.py" in err and "changed" in err, err
    assert (outdir / "constants.py").read_text() == edited
    assert generate(capsys, outdir, "--constants", constants, "--force")[0] == 0
    assert "SIM_START_ANGLE = 0.0" in (outdir / "constants.py").read_text()


def test_regenerating_keeps_the_teams_bring_up_work_and_ignores_tool_output(tmp_path, capsys):
    """Review of issue 26, item 1: the bring-up answers went into constants.py, which the command owns:
    regenerating was refused (constants.py changed, and the simulator's logs/*.wpilog), and --force put
    the defaults back. Now they live in hardware.py, written once and never overwritten, and what
    robotpy writes (logs/, .wpilib/) is neither refused nor touched."""
    fit = write_json(tmp_path / "fit.json", NOMINAL_JSON)
    outdir = tmp_path / "robot"
    assert generate(capsys, outdir, "--constants", fit)[0] == 0
    hardware = outdir / "hardware.py"
    edited = hardware.read_text().replace("TOP_MOTOR_INVERTED = False", "TOP_MOTOR_INVERTED = True")
    assert edited != hardware.read_text()
    hardware.write_text(edited)
    (outdir / "logs").mkdir()
    (outdir / "logs" / "FRC_20260101.wpilog").write_bytes(b"WPILOG")
    (outdir / ".wpilib").mkdir()
    (outdir / ".wpilib" / "wpilib_preferences.json").write_text('{"teamNumber": 1234}')
    tool_output = {name: data for name, data in snapshot(outdir).items() if name.startswith(("logs/", ".wpilib/"))}
    refit = write_json(tmp_path / "refit.json", dict(NOMINAL_JSON, kv=0.021))
    for extra in ((), ("--force",)):
        status, out, err = generate(capsys, outdir, "--constants", refit, *extra)
        assert status == 0, err
        assert hardware.read_text() == edited and "KV = 0.021" in (outdir / "constants.py").read_text()
        assert {name: data for name, data in snapshot(outdir).items() if name in tool_output} == tool_output
    assert "hardware.py" in out


@pytest.mark.skipif(not hasattr(os, "symlink") or os.name == "nt", reason="symbolic links need a POSIX system")
def test_it_never_writes_through_a_symbolic_link(tmp_path, capsys):
    constants = write_json(tmp_path / "fit.json", NOMINAL_JSON)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (tmp_path / "linked").symlink_to(elsewhere, target_is_directory=True)
    status, _, err = generate(capsys, tmp_path / "linked", "--constants", constants)
    assert status == 1 and "symbolic link" in err, err
    outdir = tmp_path / "robot"
    assert generate(capsys, outdir, "--constants", constants)[0] == 0
    for name, link in (("robot.py", elsewhere / "robot.py"), ("tests", elsewhere)):
        target = outdir / name
        backup = tmp_path / "backup"
        target.rename(backup)
        target.symlink_to(link, target_is_directory=name == "tests")
        status, _, err = generate(capsys, outdir, "--constants", constants, "--force")
        assert status == 1 and "symbolic link" in err, err
        assert list(elsewhere.iterdir()) == []
        target.unlink()
        backup.rename(target)


# The project's code, in this process (fast: no simulator) -----------------------------------------------

@pytest.fixture
def project(tmp_path, capsys, monkeypatch):
    """The generated project's modules (robot, module, constants), imported from a fresh project."""
    if MISSING:
        pytest.skip(f"robotpy's {', '.join(MISSING)} not installed: the project's code imports it")
    constants = write_json(tmp_path / "fit.json", NOMINAL_JSON)
    assert generate(capsys, tmp_path / "robot", "--constants", constants)[0] == 0
    names = ("robot", "module", "constants", "hardware", "diff_swerve_controller", "sysid_commands")
    for name in names:
        monkeypatch.delitem(sys.modules, name, raising=False)
    monkeypatch.syspath_prepend(str(tmp_path / "robot"))
    import module
    import robot
    yield types.SimpleNamespace(robot=robot, module=module, folder=tmp_path / "robot")
    for name in names:
        sys.modules.pop(name, None)


class FakeModule:
    """The subsystem's interface as ModuleControl and teleop use it, with a real controller."""

    def __init__(self, controller, y=(0.0, 0.0, 0.0), goal=(0.0, 0.0)):
        self.controller, self.y, self.goal, self.volts, self.fault = controller, np.array(y, float), goal, None, None

    def set_goal(self, angle, wheel_speed=0.0):
        self.goal = (float(angle), float(wheel_speed))

    def drive_volts(self, top, bottom):
        self.volts = (top, bottom)

    def stop(self):
        self.drive_volts(0.0, 0.0)


class FakeDriver:
    def __init__(self, left=(0.0, 0.0), trigger=0.0):
        self.left, self.trigger = left, trigger

    def getLeftX(self):
        return self.left[0]

    def getLeftY(self):
        return self.left[1]

    def getRightTriggerAxis(self):
        return self.trigger


def test_the_wheel_stops_when_the_driver_lets_go(project):
    """Review of issue 26, item 2: the goal changed only while the stick was past half way, so letting
    go of the trigger kept the wheel spinning, and enabling again restored the last wheel speed."""
    controller = project.module.DiffSwerveModuleController()
    fake = types.SimpleNamespace(module=FakeModule(controller, y=(0.0, 0.0, 1.0), goal=(1.0, 100.0)),
                                 driver=FakeDriver())
    project.robot.MyRobot.teleopPeriodic(fake)  # stick and trigger released
    assert fake.module.goal == (1.0, 0.0)
    fake.driver.trigger = 1.0  # the trigger alone spins the wheel; the angle holds
    project.robot.MyRobot.teleopPeriodic(fake)
    assert fake.module.goal[0] == 1.0 and fake.module.goal[1] > 0.0
    fake.module.goal = (1.0, 100.0)
    command = types.SimpleNamespace(module=fake.module, goal=None)
    project.module.ModuleControl.initialize(command)  # on enable: the angle kept, the wheel at rest
    assert fake.module.goal == (1.0, 0.0)


@pytest.mark.parametrize("bad", [[math.nan, 0.0, 0.0], [5000.0, 0.0, 0.0]])  # 5000: rpm, not rad/s
def test_enabling_on_a_bad_measurement_is_zero_volts_and_a_fault_not_a_crash(project, bad):
    """Review of issue 26, item 3: ModuleControl.initialize called controller.enable(y), which raises
    ValueError on a measurement it cannot start from: an exception in a command ends the robot program."""
    controller = project.module.DiffSwerveModuleController()
    fake = FakeModule(controller, y=bad, goal=(1.0, 0.0))
    fake.io = types.SimpleNamespace(fault=None)
    command = types.SimpleNamespace(module=fake, goal=None)
    control = project.module.ModuleControl
    control.initialize(command)
    for _ in range(3):
        control.execute(command)
        assert fake.volts == (0.0, 0.0) and "refused" in fake.fault and not controller.enabled
    fake.y = np.zeros(3)  # a good measurement: enabled from it, driving to the goal
    control.execute(command)
    assert controller.enabled and fake.fault is None and abs(fake.volts[0]) > 0.0


class FakeAbsoluteEncoder:
    def __init__(self, connected, reading):
        self.connected, self.reading = connected, reading

    def isConnected(self):
        return self.connected

    def get(self):
        return self.reading


def test_the_angle_offset_waits_for_a_connected_absolute_encoder(project):
    """Review of issue 26, item 7: the offset was latched from the first reading, connected or not
    (a disconnected duty-cycle encoder reads 0): theta was silently wrong for the whole match."""
    io = types.SimpleNamespace(positions=lambda: np.array([28.0, 28.0]), velocities=lambda: np.zeros(2),
                               absolute=FakeAbsoluteEncoder(False, 0.0), angle_offset=None, fault=None)
    y = project.module.ModuleIO.measure(io)
    assert math.isnan(y[2]) and io.angle_offset is None and "not connected" in io.fault
    controller = project.module.DiffSwerveModuleController()
    fake = FakeModule(controller, y=y, goal=(0.0, 0.0))
    fake.io = io
    command = types.SimpleNamespace(module=fake, goal=None)
    project.module.ModuleControl.initialize(command)
    project.module.ModuleControl.execute(command)
    assert fake.volts == (0.0, 0.0) and "not connected" in fake.fault and not controller.enabled
    io.absolute = FakeAbsoluteEncoder(True, 0.5)
    y = project.module.ModuleIO.measure(io)
    assert y[2] == pytest.approx(0.5) and io.fault is None


# WPILib's simulator -------------------------------------------------------------------------------------

def robotpy_test(project, report, *select):
    """``python -m robotpy test`` in the project, on TRUE_MODULE; pytest's plugins limited to pyfrc's."""
    module = write_json(project.parent / "true_module.json", {
        name: getattr(TRUE_MODULE, name) for name in ("kv", "ka_common", "ka_differential", "turn_ratio", "ks")})
    # No outer pytest settings (.ci/run's PYTEST_ADDOPTS holds -n 2, which pyfrc's pytest does not know).
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST_")}
    env.update(DIFFSWERVE_SIM_MODULE=str(module), DIFFSWERVE_SIM_REPORT=str(report),
               PYTEST_DISABLE_PLUGIN_AUTOLOAD="1")  # this environment's other pytest plugins cost 20 s to load
    done = subprocess.run([sys.executable, "-m", "robotpy", "test", "--", "-q", "-p", "pytest_reraise.reraise",
                           "-p", "no:cacheprovider", *select], capture_output=True, text=True, timeout=900,
                          cwd=project, env=env)
    assert done.returncode == 0, done.stdout[-6000:] + done.stderr[-3000:]
    return done


def logged_turn(run, design, constants):
    """A turn the project's test logged, judged by diffswerve_lite's turn_summary (from theta = 0)."""
    t, x, u = (np.asarray(run[k], float) for k in ("t", "x", "u"))
    x = x - np.array([0.0, 0.0, run["start"]])
    loop = design.loop(coupled_plant_model(constants))  # turn_summary reads its voltage limit
    return turn_summary(SimulationResult(t - t[0], x, x, x, u, np.zeros_like(x), loop), run["target"] - run["start"])


@needs_robotpy
@pytest.mark.slow
def test_sysid_then_design_in_wpilibs_simulator(tmp_path, capsys):
    # 1. A project from the paper's constants, on a module it does not know: the SysId routine.
    nominal = write_json(tmp_path / "nominal.json", NOMINAL_JSON)
    first = tmp_path / "first"
    assert generate(capsys, first, "--constants", nominal)[0] == 0
    robotpy_test(first, tmp_path / "first-report", "-k", "sysid")
    fits = sysid.fit_file(tmp_path / "first-report" / "sysid.wpilog")
    fit = sysid.module_constants(fits, TRUE_MODULE.turn_ratio)
    errors = {name: getattr(fit, name) / getattr(TRUE_MODULE, name) - 1 for name in
              ("kv", "ka_common", "ka_differential")}
    print("SysId in the simulator, relative errors:", {k: f"{100 * v:+.2f} %" for k, v in errors.items()},
          f"ks {fit.ks:.3f} V (true {TRUE_MODULE.ks})")
    assert abs(errors["kv"]) <= 0.02 and abs(errors["ka_differential"]) <= 0.05 and abs(errors["ka_common"]) <= 0.15

    # 2. The shipped design built from that fit, exported, run at every corner, through a knock and a jam.
    fitted = write_json(tmp_path / "fit.json", {name: getattr(fit, name) for name in
                                                ("kv", "ka_common", "ka_differential", "turn_ratio", "ks")})
    second = tmp_path / "second"
    assert generate(capsys, second, "--constants", fitted)[0] == 0
    report = tmp_path / "second-report"
    # The module's tests (pyfrc's own tests, a practice match among them, are the team's to run: minutes)
    robotpy_test(second, report, "-k", "test_module and not sysid")
    design = robot_project.shipped_design()
    corners = json.loads((report / "corners.json").read_text())
    summaries = [logged_turn(run, design, fit) for run in corners]
    worst = max(summaries, key=lambda s: s.settling_time)
    print(f"{len(corners)} corners: worst settling {worst.settling_time:.2f} s, "
          f"worst overshoot {max(s.overshoot for s in summaries):.1f} %")
    assert all(s.settled for s in summaries)
    knock = json.loads((report / "knock.json").read_text())
    jam = json.loads((report / "jam.json").read_text())
    print(f"knock: overshoot {knock['overshoot_percent']:.2f} %, settled {knock['settling_time']:.2f} s; "
          f"jam: overshoot {jam['overshoot_deg']:.2f} deg after release, settled {jam['settling_time']:.2f} s")
    assert knock["overshoot_percent"] <= 5.0 and jam["overshoot_deg"] <= 10.0


def test_the_projects_robotpy_version_is_the_installed_wpilib(monkeypatch):
    """Review of issue 26, item 4: without the robotpy meta-package (the robot extra installs wpilib,
    commands2 and pyfrc, not it) the project asked for a hard-coded robotpy, not the installed one."""
    def installed(name):
        if name == "wpilib":
            return "2026.9.1"
        raise robot_project.PackageNotFoundError(name)
    monkeypatch.setattr(robot_project, "version", installed)
    assert robot_project._robotpy_version() == "2026.9.1"

