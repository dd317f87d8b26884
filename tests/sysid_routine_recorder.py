"""Record the eight SysId tests of a known module with robotpy's own commands2.sysid.SysIdRoutine, in simulation.

    python sysid_routine_recorder.py OUT_DIR FILE_NAME

The HAL's simulated clock is paused and stepped 20 ms per robot loop (no real-time waits); the
CommandScheduler runs the routine's commands as a robot's TimedRobot would; each loop the module
(ds.FrictionPlant on TRUTH) is stepped under the voltages the routine set. wpilib.DataLogManager writes the
WPILOG, with the units robotpy's SysIdRoutineLog writes ('volt', 'turn', 'turns_per_second'). Run in its own
process: DataLogManager and the HAL's clock are process-wide.
"""

import math
import os
import sys
import time

import commands2
import numpy as np
import wpilib
import wpilib.simulation as sim
from commands2.sysid import SysIdRoutine
from wpiutil.log import DataLogReader, StringLogEntry

import diffswerve_lite as ds

TRUTH = ds.CoupledConstants.from_mode_ratio(4.0, ks=0.2)  # ka_common 0.0005, ka_differential 0.002 V/(rad/s^2)
LOOP = 0.02  # s: TimedRobot's period, the rate SysIdRoutine logs at
QUASISTATIC, DYNAMIC, REST = 5.0, 1.2, 0.5  # s
END_ENTRY = "recorder/end"  # written last: once it is in the file, so is everything before it
WRITER_TIMEOUT = 120.0  # s of real time for the DataLog writer to finish the file


class Module(commands2.Subsystem):
    """The simulated module: its state (motor rad/s, rad/s, module rad), motor positions and the voltages set."""

    def __init__(self):
        super().__init__()
        self.x = np.zeros(3)
        self.u = np.zeros(2)
        self.position = np.zeros(2)  # motor rad


def main(out_dir: str, file_name: str) -> None:
    sim.pauseTiming()
    sim.DriverStationSim.setEnabled(True)
    sim.DriverStationSim.notifyNewData()
    wpilib.DataLogManager.start(out_dir, file_name, 0.25)
    plant = ds.FrictionPlant(TRUTH).sampled(LOOP)
    module = Module()
    scheduler = commands2.CommandScheduler.getInstance()

    def loop():
        scheduler.run()
        module.x = plant.step(module.x, module.u)
        sim.stepTiming(LOOP)

    for mode, sign in (("common", 1.0), ("differential", -1.0)):
        def drive(volts, sign=sign):
            module.u = np.array([volts, sign * volts])

        def log(routine_log):
            for i, motor in enumerate(("top", "bottom")):
                routine_log.motor(motor).voltage(float(module.u[i])).angularPosition(
                    float(module.position[i] / (2 * math.pi))).angularVelocity(float(module.x[i] / (2 * math.pi)))

        routine = SysIdRoutine(SysIdRoutine.Config(rampRate=1.5, stepVoltage=6.0, timeout=QUASISTATIC),
                               SysIdRoutine.Mechanism(drive, log, module, f"module-{mode}"))
        module.position = np.zeros(2)
        for command in (routine.quasistatic(SysIdRoutine.Direction.kForward),
                        routine.quasistatic(SysIdRoutine.Direction.kReverse),
                        routine.dynamic(SysIdRoutine.Direction.kForward).withTimeout(DYNAMIC),
                        routine.dynamic(SysIdRoutine.Direction.kReverse).withTimeout(DYNAMIC)):
            for _ in range(int(REST / LOOP)):
                loop()
            scheduler.schedule(command)
            while command.isScheduled():
                before = module.x[:2].copy()
                loop()
                module.position += (before + module.x[:2]) / 2 * LOOP  # motor rad, trapezoids
            module.u = np.zeros(2)
    # DataLogManager writes in a background thread, in real time, and nothing says when it is done: the file
    # was cut at a varying point (the last test or two) when the process ended first. Append a last entry and
    # wait until it can be read back from the file (the writer's state, not a fixed time), then stop.
    log = wpilib.DataLogManager.getLog()
    StringLogEntry(log, END_ENTRY).append("done")
    path = os.path.join(out_dir, file_name)
    deadline = time.monotonic() + WRITER_TIMEOUT
    while not _written(path):
        if time.monotonic() > deadline:
            raise SystemExit(f"the DataLog writer did not finish {path} within {WRITER_TIMEOUT:g} s")
        log.flush()
        time.sleep(0.05)
    wpilib.DataLogManager.stop()


def _written(path: str) -> bool:
    """Whether the file holds END_ENTRY's record yet (a half-written file reads as far as it goes)."""
    if not os.path.exists(path):
        return False
    started = set()
    for record in DataLogReader(path):
        if record.isStart():
            if record.getStartData().name == END_ENTRY:
                started.add(record.getStartData().entry)
        elif not record.isControl() and record.getEntry() in started:
            return True
    return False


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
    sys.stdout.flush()
    os._exit(0)  # skip the HAL's teardown at exit (slow, and nothing is left to write)
