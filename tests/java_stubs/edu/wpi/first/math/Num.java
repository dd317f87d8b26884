package edu.wpi.first.math;

/** A matrix dimension (WPILib's Num). */
public abstract class Num {
  public abstract int getNum();
}
