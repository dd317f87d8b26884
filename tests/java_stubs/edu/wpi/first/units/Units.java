package edu.wpi.first.units;

/** WPILib's Units (wpiunits), the units the generated code uses. */
public final class Units {
  private Units() {}

  public static final AngleUnit Rotations = null;
  public static final AngularVelocityUnit RotationsPerSecond = null;
  public static final VoltageUnit Volts = null;
}
