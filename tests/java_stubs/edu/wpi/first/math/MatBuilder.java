package edu.wpi.first.math;

/** WPILib's MatBuilder.fill (row-major data). */
public class MatBuilder<R extends Num, C extends Num> {
  public static <R extends Num, C extends Num> Matrix<R, C> fill(Nat<R> rows, Nat<C> cols, double... data) {
    throw new UnsupportedOperationException("stub");
  }
}
