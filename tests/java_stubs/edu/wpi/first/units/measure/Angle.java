package edu.wpi.first.units.measure;

import edu.wpi.first.units.AngleUnit;
import edu.wpi.first.units.Measure;

/** WPILib's Angle measure (wpiunits, generated). */
public interface Angle extends Measure<AngleUnit> {}
