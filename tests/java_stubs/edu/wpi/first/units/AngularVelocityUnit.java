package edu.wpi.first.units;

import edu.wpi.first.units.measure.AngularVelocity;

/** WPILib's AngularVelocityUnit (wpiunits), the parts the generated code uses. */
public final class AngularVelocityUnit extends PerUnit<AngleUnit, TimeUnit> {
  private AngularVelocityUnit() {}

  @Override
  public AngularVelocity of(double magnitude) {
    throw new UnsupportedOperationException("stub");
  }
}
