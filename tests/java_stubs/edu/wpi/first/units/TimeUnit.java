package edu.wpi.first.units;

/** WPILib's TimeUnit (wpiunits), the denominator of AngularVelocityUnit. */
public final class TimeUnit extends Unit {
  private TimeUnit() {}

  @Override
  public Measure<?> of(double magnitude) { // Time in WPILib, not needed by the generated code
    throw new UnsupportedOperationException("stub");
  }
}
