package edu.wpi.first.units;

/** WPILib's PerUnit (wpiunits): N per D. */
public class PerUnit<N extends Unit, D extends Unit> extends Unit {
  @Override
  public Measure<? extends PerUnit<N, D>> of(double magnitude) {
    throw new UnsupportedOperationException("stub");
  }
}
