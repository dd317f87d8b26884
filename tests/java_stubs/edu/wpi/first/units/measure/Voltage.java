package edu.wpi.first.units.measure;

import edu.wpi.first.units.VoltageUnit;
import edu.wpi.first.units.Measure;

/** WPILib's Voltage measure (wpiunits, generated). */
public interface Voltage extends Measure<VoltageUnit> {}
