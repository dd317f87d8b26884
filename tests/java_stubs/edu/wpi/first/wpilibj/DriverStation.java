package edu.wpi.first.wpilibj;

/** WPILib's DriverStation, the methods the generated code calls. */
public final class DriverStation {
  private DriverStation() {}

  public static void reportWarning(String warning, boolean printTrace) {
    throw new UnsupportedOperationException("stub");
  }

  public static boolean isEnabled() {
    throw new UnsupportedOperationException("stub");
  }
}
