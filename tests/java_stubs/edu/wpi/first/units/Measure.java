package edu.wpi.first.units;

/** WPILib's Measure (wpiunits): a magnitude in a unit. */
public interface Measure<U extends Unit> extends Comparable<Measure<U>> {}
