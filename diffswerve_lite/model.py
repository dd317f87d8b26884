"""The module's constants and its continuous state-space model (paper section 2).

States x = [v_top, v_bottom, theta] (motor rad/s, motor rad/s, module rad), eq. 3.
Inputs u = [V_top, V_bottom] (volts), eq. 4. Outputs y = x (C = I, D = 0), eqs. 5, 18, 19.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from . import _checks

STATE_NAMES = ("v_top", "v_bottom", "theta")
INPUT_NAMES = ("V_top", "V_bottom")
STATE_UNITS = ("rad/s", "rad/s", "rad")


@dataclass(frozen=True)
class ModuleConstants:
    """Motor and gearing constants of one differential swerve module (eqs. 22-24).

    Parameters
    ----------
    kv : float
        Motor velocity constant, V per (rad/s) of motor speed (eq. 22).
    ka : float
        Motor acceleration constant, V per (rad/s^2) of motor acceleration (eq. 23).
    turn_ratio : float
        Module rad per motor rad of the common mode, theta_dot = turn_ratio *
        (v_top + v_bottom) / 2 (eq. 24). Any finite value; 0 makes theta uncontrollable.

    Raises
    ------
    ValueError
        If kv or ka is not a positive finite number, turn_ratio is not finite, or kv/ka,
        1/ka or ka/kv leaves the float range.
    """

    kv: float = 0.023
    ka: float = 0.001
    turn_ratio: float = 1 / 28

    def __post_init__(self) -> None:
        # Frozen dataclass: store the checked float values with object.__setattr__.
        object.__setattr__(self, "kv", _checks.positive_scalar(self.kv, "kv"))
        object.__setattr__(self, "ka", _checks.positive_scalar(self.ka, "ka"))
        object.__setattr__(self, "turn_ratio", _checks.finite_scalar(self.turn_ratio, "turn_ratio"))
        # The model divides by ka and by kv (eqs. 13-17, the time constant): refuse constants
        # whose quotients leave the float range (kv/ka = 0 would drop the motor's back-EMF).
        for quotient, text in ((self.kv / self.ka, "kv/ka"), (1.0 / self.ka, "1/ka"),
                               (self.ka / self.kv, "ka/kv")):
            if not (np.finfo(float).tiny <= quotient < math.inf):
                raise ValueError(f"kv = {self.kv} and ka = {self.ka} are out of range: {text} = "
                                 f"{quotient} is not a normal positive float")

    @property
    def time_constant(self) -> float:
        """Motor velocity time constant ka/kv in seconds (the pole is at -kv/ka)."""
        return self.ka / self.kv

    def free_speed(self, voltage: float = 12.0) -> float:
        """Steady motor speed under a constant voltage (eq. 7 with v_dot = 0).

        Parameters
        ----------
        voltage : float
            The constant motor voltage, V.

        Returns
        -------
        float
            The motor speed, rad/s (voltage / kv).

        Raises
        ------
        ValueError
            If voltage is not finite, or voltage / kv overflows.
        """
        speed = _checks.finite_scalar(voltage, "voltage") / self.kv
        if not math.isfinite(speed):
            raise ValueError(f"voltage / kv overflows: voltage = {voltage} is too large")
        return speed


def plant_model(constants: ModuleConstants | None = None) -> control.StateSpace:
    """The continuous plant of eqs. 16-21 as a python-control StateSpace.

    Parameters
    ----------
    constants : ModuleConstants, optional
        The module's constants; ``ModuleConstants()`` (the paper's) when None.

    Returns
    -------
    control.StateSpace
        The plant, states ``STATE_NAMES`` (eq. 3), inputs ``INPUT_NAMES`` (eq. 4), y = x.

    Raises
    ------
    TypeError
        If constants is not a ModuleConstants.
    """
    if constants is None:
        constants = ModuleConstants()
    if not isinstance(constants, ModuleConstants):
        raise TypeError(f"constants must be a ModuleConstants, got {type(constants).__name__}")
    kv, ka, ratio = constants.kv, constants.ka, constants.turn_ratio
    A = np.array([[-kv / ka, 0.0, 0.0],  # eq. 13
                  [0.0, -kv / ka, 0.0],  # eq. 14
                  [ratio / 2, ratio / 2, 0.0]])  # eq. 15
    B = np.array([[1 / ka, 0.0],
                  [0.0, 1 / ka],
                  [0.0, 0.0]])  # eq. 17
    C = np.eye(3)  # eq. 18
    D = np.zeros((3, 2))  # eq. 19
    return control.ss(A, B, C, D, states=list(STATE_NAMES), inputs=list(INPUT_NAMES),
                      outputs=list(STATE_NAMES), name="diffswerve_module")


def discretize(plant: control.StateSpace, dt: float) -> control.StateSpace:
    """Zero-order-hold discretization, as WPILib's DiscretizeAB (A_d = e^(A dt)).

    Parameters
    ----------
    plant : control.StateSpace
        A continuous plant.
    dt : float
        The sample period, s.

    Returns
    -------
    control.StateSpace
        The sampled plant (its ``dt`` is the sample period).

    Raises
    ------
    ValueError
        If dt is not positive, or so large that e^(A dt) overflows.
    """
    plant = _checks.continuous_plant(plant)
    dt = _checks.positive_scalar(dt, "dt")
    with np.errstate(all="ignore"):  # an overflow is refused just below, with its cause
        sampled = control.c2d(plant, dt, method="zoh")
    for matrix in ("A", "B"):
        _checks.finite_result(getattr(sampled, matrix), f"the sampled {matrix}_d",
                              f"dt = {dt} s is too large for this plant (e^(A dt) overflows)")
    return sampled


def augment_with_input_error(plant: control.StateSpace) -> control.StateSpace:
    """The plant with one more state per input: e, the volts the model misses on that input.

    x_dot = A x + B (u + e), e_dot = 0, y = C x + D u. A Kalman filter on this plant estimates
    e, and the loop subtracts it (WPILib's input-error estimation): a 20 % error in kv, say,
    becomes an input error the loop cancels instead of a steady-state error.

    Parameters
    ----------
    plant : control.StateSpace
        A continuous plant with n states and m inputs.

    Returns
    -------
    control.StateSpace
        The augmented plant, n + m states (the last m named ``<input>_error``), the same inputs
        and outputs.
    """
    plant = _checks.continuous_plant(plant)
    n, m = plant.nstates, plant.ninputs
    A = np.block([[plant.A, plant.B], [np.zeros((m, n + m))]])
    B = np.vstack([plant.B, np.zeros((m, m))])
    C = np.hstack([plant.C, np.zeros((plant.noutputs, m))])
    return control.ss(A, B, C, plant.D, states=list(plant.state_labels) + [f"{u}_error" for u in plant.input_labels],
                      inputs=list(plant.input_labels), outputs=list(plant.output_labels),
                      name=f"{plant.name}_with_input_error")
