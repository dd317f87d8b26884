package edu.wpi.first.math.controller;

import edu.wpi.first.math.Matrix;
import edu.wpi.first.math.Num;
import edu.wpi.first.math.numbers.N1;
import edu.wpi.first.math.system.LinearSystem;

/** WPILib's LinearPlantInversionFeedforward, the methods the generated code calls. */
public class LinearPlantInversionFeedforward<States extends Num, Inputs extends Num, Outputs extends Num> {
  public LinearPlantInversionFeedforward(LinearSystem<States, Inputs, Outputs> plant, double dtSeconds) {}

  public void reset(Matrix<States, N1> initialState) {}

  public Matrix<Inputs, N1> calculate(Matrix<States, N1> nextR) {
    throw new UnsupportedOperationException("stub");
  }
}
