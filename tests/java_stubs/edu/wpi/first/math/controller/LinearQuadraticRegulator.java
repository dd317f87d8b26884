package edu.wpi.first.math.controller;

import edu.wpi.first.math.Matrix;
import edu.wpi.first.math.Num;
import edu.wpi.first.math.Vector;
import edu.wpi.first.math.numbers.N1;
import edu.wpi.first.math.system.LinearSystem;

/** WPILib's LinearQuadraticRegulator, the constructor and method the generated code calls. */
public class LinearQuadraticRegulator<States extends Num, Inputs extends Num, Outputs extends Num> {
  public LinearQuadraticRegulator(LinearSystem<States, Inputs, Outputs> plant, Vector<States> qelms,
      Vector<Inputs> relms, double dtSeconds) {}

  public Matrix<Inputs, N1> calculate(Matrix<States, N1> x, Matrix<States, N1> nextR) {
    throw new UnsupportedOperationException("stub");
  }
}
