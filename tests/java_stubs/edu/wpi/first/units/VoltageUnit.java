package edu.wpi.first.units;

import edu.wpi.first.units.measure.Voltage;

/** WPILib's VoltageUnit (wpiunits), the parts the generated code uses. */
public final class VoltageUnit extends Unit {
  private VoltageUnit() {}

  @Override
  public Voltage of(double magnitude) {
    throw new UnsupportedOperationException("stub");
  }
}
