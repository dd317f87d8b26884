package edu.wpi.first.math;

/** WPILib's Matrix, the methods the generated code calls. */
public class Matrix<R extends Num, C extends Num> {
  public Matrix(Nat<R> rows, Nat<C> columns) {}

  public static <D extends Num> Matrix<D, D> eye(Nat<D> dim) {
    throw new UnsupportedOperationException("stub");
  }

  public double get(int row, int col) {
    throw new UnsupportedOperationException("stub");
  }

  public void set(int row, int col, double value) {
    throw new UnsupportedOperationException("stub");
  }

  public <R2 extends Num, C2 extends Num> Matrix<R2, C2> block(
      Nat<R2> height, Nat<C2> width, int startingRow, int startingCol) {
    throw new UnsupportedOperationException("stub");
  }

  public <R2 extends Num, C2 extends Num> void assignBlock(int startingRow, int startingCol, Matrix<R2, C2> other) {
    throw new UnsupportedOperationException("stub");
  }

  public Matrix<R, C> plus(Matrix<R, C> value) {
    throw new UnsupportedOperationException("stub");
  }

  public Matrix<R, C> minus(Matrix<R, C> value) {
    throw new UnsupportedOperationException("stub");
  }
}
