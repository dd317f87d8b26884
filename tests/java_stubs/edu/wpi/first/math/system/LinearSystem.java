package edu.wpi.first.math.system;

import edu.wpi.first.math.Matrix;
import edu.wpi.first.math.Num;

/** WPILib's LinearSystem: x' = A x + B u, y = C x + D u. */
public class LinearSystem<States extends Num, Inputs extends Num, Outputs extends Num> {
  public LinearSystem(Matrix<States, States> A, Matrix<States, Inputs> B, Matrix<Outputs, States> C,
      Matrix<Outputs, Inputs> D) {}
}
