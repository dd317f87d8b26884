package edu.wpi.first.math;

import edu.wpi.first.math.numbers.N1;
import edu.wpi.first.math.numbers.N2;
import edu.wpi.first.math.numbers.N3;
import edu.wpi.first.math.numbers.N4;
import edu.wpi.first.math.numbers.N5;

/** WPILib's VecBuilder: the vector's size is the number of arguments. */
public final class VecBuilder {
  private VecBuilder() {}

  public static Vector<N1> fill(double n1) {
    throw new UnsupportedOperationException("stub");
  }

  public static Vector<N2> fill(double n1, double n2) {
    throw new UnsupportedOperationException("stub");
  }

  public static Vector<N3> fill(double n1, double n2, double n3) {
    throw new UnsupportedOperationException("stub");
  }

  public static Vector<N4> fill(double n1, double n2, double n3, double n4) {
    throw new UnsupportedOperationException("stub");
  }

  public static Vector<N5> fill(double n1, double n2, double n3, double n4, double n5) {
    throw new UnsupportedOperationException("stub");
  }
}
