package edu.wpi.first.wpilibj.sysid;

import edu.wpi.first.units.measure.Angle;
import edu.wpi.first.units.measure.AngularVelocity;
import edu.wpi.first.units.measure.Voltage;

/** WPILib's SysIdRoutineLog, the parts the generated code uses. */
public class SysIdRoutineLog {
  public SysIdRoutineLog(String logName) {}

  public enum State {
    kQuasistaticForward,
    kQuasistaticReverse,
    kDynamicForward,
    kDynamicReverse,
    kNone
  }

  public final class MotorLog {
    private MotorLog() {}

    public MotorLog voltage(Voltage voltage) {
      throw new UnsupportedOperationException("stub");
    }

    public MotorLog angularPosition(Angle position) {
      throw new UnsupportedOperationException("stub");
    }

    public MotorLog angularVelocity(AngularVelocity velocity) {
      throw new UnsupportedOperationException("stub");
    }
  }

  public MotorLog motor(String motorName) {
    throw new UnsupportedOperationException("stub");
  }

  public void recordState(State state) {
    throw new UnsupportedOperationException("stub");
  }
}
