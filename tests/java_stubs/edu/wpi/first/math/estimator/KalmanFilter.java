package edu.wpi.first.math.estimator;

import edu.wpi.first.math.Matrix;
import edu.wpi.first.math.Nat;
import edu.wpi.first.math.Num;
import edu.wpi.first.math.numbers.N1;
import edu.wpi.first.math.system.LinearSystem;

/** WPILib's KalmanFilter, the constructor and methods the generated code calls. */
public class KalmanFilter<States extends Num, Inputs extends Num, Outputs extends Num> {
  public KalmanFilter(Nat<States> states, Nat<Outputs> outputs, LinearSystem<States, Inputs, Outputs> plant,
      Matrix<States, N1> stateStdDevs, Matrix<Outputs, N1> measurementStdDevs, double dtSeconds) {}

  public Matrix<States, N1> getXhat() {
    throw new UnsupportedOperationException("stub");
  }

  public void setXhat(Matrix<States, N1> xhat) {}

  public void correct(Matrix<Inputs, N1> u, Matrix<Outputs, N1> y) {}

  public void predict(Matrix<Inputs, N1> u, double dtSeconds) {}
}
