package edu.wpi.first.units.measure;

import edu.wpi.first.units.AngularVelocityUnit;
import edu.wpi.first.units.Measure;

/** WPILib's AngularVelocity measure (wpiunits, generated). */
public interface AngularVelocity extends Measure<AngularVelocityUnit> {}
