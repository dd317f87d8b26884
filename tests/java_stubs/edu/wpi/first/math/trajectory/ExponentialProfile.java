package edu.wpi.first.math.trajectory;

/** WPILib's ExponentialProfile, the parts the generated code uses. */
public class ExponentialProfile {
  public ExponentialProfile(Constraints constraints) {}

  public State calculate(double t, State current, State goal) {
    throw new UnsupportedOperationException("stub");
  }

  public static class Constraints {
    private Constraints() {}

    public static Constraints fromCharacteristics(double maxInput, double kV, double kA) {
      throw new UnsupportedOperationException("stub");
    }
  }

  public static class State {
    public double position;
    public double velocity;

    public State(double position, double velocity) {}
  }
}
