package edu.wpi.first.units;

/** WPILib's Unit (wpiunits), the base of the unit types the generated code uses. */
public abstract class Unit {
  public abstract Measure<?> of(double magnitude);
}
