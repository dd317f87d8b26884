package edu.wpi.first.math;

import edu.wpi.first.math.numbers.N1;

/** WPILib's Vector: a column. */
public class Vector<R extends Num> extends Matrix<R, N1> {
  public Vector(Nat<R> rows) {
    super(rows, Nat.N1());
  }
}
