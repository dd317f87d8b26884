package edu.wpi.first.units;

import edu.wpi.first.units.measure.Angle;

/** WPILib's AngleUnit (wpiunits), the parts the generated code uses. */
public final class AngleUnit extends Unit {
  private AngleUnit() {}

  @Override
  public Angle of(double magnitude) {
    throw new UnsupportedOperationException("stub");
  }
}
