package edu.wpi.first.math;

import edu.wpi.first.math.numbers.N1;
import edu.wpi.first.math.numbers.N2;
import edu.wpi.first.math.numbers.N3;
import edu.wpi.first.math.numbers.N4;
import edu.wpi.first.math.numbers.N5;

/** A dimension known at compile time (WPILib's Nat). */
public interface Nat<T extends Num> {
  int getNum();

  static Nat<N1> N1() {
    return N1.instance;
  }

  static Nat<N2> N2() {
    return N2.instance;
  }

  static Nat<N3> N3() {
    return N3.instance;
  }

  static Nat<N4> N4() {
    return N4.instance;
  }

  static Nat<N5> N5() {
    return N5.instance;
  }
}
