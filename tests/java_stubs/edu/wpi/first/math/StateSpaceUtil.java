package edu.wpi.first.math;

import edu.wpi.first.math.numbers.N1;

/** WPILib's StateSpaceUtil, the method the generated code calls. */
public final class StateSpaceUtil {
  private StateSpaceUtil() {}

  public static <I extends Num> Matrix<I, N1> desaturateInputVector(Matrix<I, N1> u, double maxMagnitude) {
    throw new UnsupportedOperationException("stub");
  }
}
