"""A controller design: everything the section 4 loop is built from, in one validated object.

The paper's design (sections 4.2-4.3) is ``PAPER_DESIGN``; notebook 07's is ``IMPROVED_DESIGN``
(its predecessors, for comparison: ``SECOND_IMPROVED_DESIGN`` and ``FIRST_IMPROVED_DESIGN``).
A design is what a team chooses and puts on the robot. The scenario it is tried in (the true
plant, the start state, noise trials and seed, a measurement delay) is given to ``simulate``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import control
import numpy as np

from . import _checks
from .coupled import CoupledConstants, coupled_plant_model
from .feedforward import PlantInversionFeedforward
from .kalman import KalmanFilter
from .loop import FEEDBACK_REFERENCES, StateSpaceLoop, delay_in_steps
from .lqr import LQR
from .model import ModuleConstants, augment_with_input_error, plant_model


def model_plant(model: ModuleConstants | CoupledConstants) -> control.StateSpace:
    """The linear plant a design on ``model`` is built on.

    Parameters
    ----------
    model : ModuleConstants or CoupledConstants
        The constants the design is built on: the paper's model, or an identified coupled one.

    Returns
    -------
    control.StateSpace
        ``plant_model`` or ``coupled_plant_model`` of it.

    Raises
    ------
    TypeError
        If model is neither.
    """
    if isinstance(model, ModuleConstants):
        return plant_model(model)
    if isinstance(model, CoupledConstants):
        return coupled_plant_model(model)
    raise TypeError(f"model must be a ModuleConstants or a CoupledConstants, got {type(model).__name__}")


def _plant(plant) -> control.StateSpace:
    """A design's methods take the controller's model as a plant or as the constants it is built from."""
    return model_plant(plant) if isinstance(plant, (ModuleConstants, CoupledConstants)) else plant


def _tuple(value, name: str, length: int, what: str, *, allow_inf: bool = False) -> tuple:
    array = _checks.vector(value, name, length, allow_inf=allow_inf)
    if (array <= 0.0).any():
        raise ValueError(f"{name} must hold only positive numbers, got {array}")
    _checks.squarable(array, name, what)  # as LQR and KalmanFilter will, but when the design is made
    return tuple(float(v) for v in array)


@dataclass(frozen=True)
class Design:
    """The section 4 controller: LQR weights, Kalman noise model, voltage limit, loop period.

    Parameters
    ----------
    dt : float
        Loop period, s.
    x_max : tuple of float
        Bryson state tolerances (rad/s, rad/s, rad; inf = don't care), eq. 31.
    u_max : tuple of float
        Bryson input tolerances, V.
    state_std : tuple of float
        Continuous process noise standard deviations, one per state (section 4.3).
    meas_std : tuple of float
        Continuous measurement noise standard deviations, one per output (section 4.3).
    max_voltage : float
        The desaturation limit, V.
    feedback_reference : {"next", "current"}
        "next" (WPILib's LinearSystemLoop, the LQR acts on r_{k+1} - x_hat) or "current"
        (r_k - x_hat).
    input_error_std : tuple of float or None
        None, or V per input: the Kalman filter also estimates an input error with that
        process noise, and the loop cancels it.
    latency_compensation : bool
        WPILib's LQR latency compensation for the scenario's measurement delay.
    delay_aware_estimate : bool
        The estimator knows that delay (``StateSpaceLoop``'s measurement_delay).

    Raises
    ------
    ValueError
        If a number is not positive (x_max may be inf) or a tuple has the wrong length, its
        weight or variance leaves the float range, or feedback_reference is neither "next"
        nor "current".
    TypeError
        If latency_compensation or delay_aware_estimate is not a bool.
    """

    dt: float = 0.020
    x_max: tuple = (0.1, 0.1, 0.01)
    u_max: tuple = (12.0, 12.0)
    state_std: tuple = (0.1, 0.1, 0.1)
    meas_std: tuple = (0.01, 0.01, 0.01)
    max_voltage: float = 12.0
    feedback_reference: str = "next"
    input_error_std: tuple | None = None
    latency_compensation: bool = False
    delay_aware_estimate: bool = False

    def __post_init__(self) -> None:
        # Frozen dataclass: store the checked values with object.__setattr__.
        checked = {
            "dt": _checks.positive_scalar(self.dt, "dt"),
            "x_max": _tuple(self.x_max, "x_max", 3, "the weight 1/max^2", allow_inf=True),
            "u_max": _tuple(self.u_max, "u_max", 2, "the weight 1/max^2"),
            "state_std": _tuple(self.state_std, "state_std", 3, "the variance std^2"),
            "meas_std": _tuple(self.meas_std, "meas_std", 3, "the variance std^2"),
            "max_voltage": _checks.positive_scalar(self.max_voltage, "max_voltage"),
            "input_error_std": None if self.input_error_std is None
            else _tuple(self.input_error_std, "input_error_std", 2, "the variance std^2"),
        }
        if not isinstance(self.feedback_reference, str) or self.feedback_reference not in FEEDBACK_REFERENCES:
            raise ValueError(f"feedback_reference must be 'next' or 'current', got {self.feedback_reference!r}")
        for name in ("latency_compensation", "delay_aware_estimate"):
            if not isinstance(getattr(self, name), bool):
                raise TypeError(f"{name} must be True or False, got {getattr(self, name)!r}")
        for name, value in checked.items():
            object.__setattr__(self, name, value)

    def replace(self, **changes: Any) -> Design:
        """A copy with some fields changed (and checked), e.g. ``design.replace(dt=0.005)``.

        Parameters
        ----------
        **changes
            New values, by field name.

        Returns
        -------
        Design
            The copy, checked as a new Design is.

        Raises
        ------
        TypeError
            If a name is no field of Design.
        ValueError
            If a new value is refused, as ``Design`` refuses it.
        """
        unknown = set(changes) - {f.name for f in dataclasses.fields(self)}
        if unknown:
            raise TypeError(f"Design has no field {', '.join(sorted(unknown))}")
        return dataclasses.replace(self, **changes)

    def lqr(self, plant: control.StateSpace | ModuleConstants | CoupledConstants) -> LQR:
        """The design's LQR on ``plant`` (sections 4.2, eqs. 30-31).

        Parameters
        ----------
        plant : control.StateSpace, ModuleConstants or CoupledConstants
            The controller's model, continuous, or the constants it is built from
            (``model_plant``).

        Returns
        -------
        LQR
            Built from x_max, u_max and dt.
        """
        return LQR(_plant(plant), self.x_max, self.u_max, self.dt)

    def kalman(self, plant: control.StateSpace | ModuleConstants | CoupledConstants) -> KalmanFilter:
        """The design's Kalman filter on ``plant``, augmented with the input error if asked.

        Parameters
        ----------
        plant : control.StateSpace, ModuleConstants or CoupledConstants
            The controller's model, continuous, or the constants it is built from
            (``model_plant``).

        Returns
        -------
        KalmanFilter
            Built from state_std, meas_std and dt; on ``augment_with_input_error(plant)`` (two
            more states, noise input_error_std) when input_error_std is set.
        """
        plant = _plant(plant)
        if self.input_error_std is None:
            return KalmanFilter(plant, self.state_std, self.meas_std, self.dt)
        return KalmanFilter(augment_with_input_error(plant), self.state_std + self.input_error_std,
                            self.meas_std, self.dt)

    def loop(self, plant: control.StateSpace | ModuleConstants | CoupledConstants,
             measurement_delay: float = 0.0) -> StateSpaceLoop:
        """The section 4.4 loop for ``plant`` (the controller's model), as WPILib builds it.

        Parameters
        ----------
        plant : control.StateSpace, ModuleConstants or CoupledConstants
            The controller's model, continuous, or the constants it is built from
            (``model_plant``).
        measurement_delay : float
            How late each measurement arrives, s (a multiple of dt); the design uses it only
            where ``latency_compensation`` or ``delay_aware_estimate`` say so.

        Returns
        -------
        StateSpaceLoop
            The design's LQR, feedforward and Kalman filter, reset to rest.

        Raises
        ------
        ValueError
            If measurement_delay is not a whole number of loop periods up to ``MAX_DELAY_STEPS``.
        """
        steps = delay_in_steps(measurement_delay, self.dt)
        plant = _plant(plant)
        lqr = self.lqr(plant)
        if self.latency_compensation:
            lqr.latency_compensate(steps * self.dt)
        return StateSpaceLoop(lqr, PlantInversionFeedforward(plant, self.dt), self.kalman(plant), self.max_voltage,
                              feedback_reference=self.feedback_reference,
                              measurement_delay=steps * self.dt if self.delay_aware_estimate else 0.0)

    def gains(self, plant: control.StateSpace | ModuleConstants | CoupledConstants) -> tuple[np.ndarray, np.ndarray]:
        """(LQR K, steady-state Kalman K in filter form) of this design on ``plant``.

        Parameters
        ----------
        plant : control.StateSpace, ModuleConstants or CoupledConstants
            The controller's model, continuous, or the constants it is built from
            (``model_plant``).

        Returns
        -------
        lqr_gain : numpy.ndarray
            The LQR's K, (2, 3), V per unit of state error.
        kalman_gain : numpy.ndarray
            The Kalman filter's steady-state K in filter (a-posteriori) form, (3, 3), or (5, 3)
            with the input error.
        """
        plant = _plant(plant)
        return self.lqr(plant).K, self.kalman(plant).K


PAPER_DESIGN = Design()  # sections 4.2-4.3 as the paper gives them, in WPILib's loop

# Notebooks 07-08: tolerances that weigh theta much more (velocities 30x looser, theta 5x tighter
# than the paper's), feedback on the current reference, and a slow input-error estimate: the
# filter is told that the velocity measurements are noisy (meas_std 1 rad/s, a continuous density
# as WPILib takes it: R_d = 1^2 / dt, 7 rad/s per sample at 20 ms; a CAN velocity's quantization
# and age justify distrust, not that number) and that the input error drifts slowly (0.3 V per
# sqrt(s)), so it leans on the model and its gains stay low. simulate's sensors default to
# meas_std per sample (pass sensor_std to vary).
# Chosen over diffswerve_lite.robust.UNCERTAINTY (issue 26's independent retune; the candidates and
# their figures are in tests/test_robust.py and notebook 08): stable on every plant of the
# 9 x 9 x 3 x 3 grid (worst radius 0.958), and the 90 degree turn settles at every corner with
# friction, saturation and noise, the worst in 1.66 s with 26 % overshoot (SECOND_IMPROVED_DESIGN:
# 2.34 s, 43 %), nominal unchanged (0.18 s), a steady input error on the wheel cleared in 0.3 s
# (0.8 s). Its price: turn_ratio 20 % low settles in 1.1 s (0.6 s), the wheel speed jitters
# 1.1 rad/s at the end (0.5). Rejected: x_max 0.2 with input_error_std 0.5 (1.60 s, 16 %; a friction
# hunt where steering is light and K_s 0.3 V), meas_std 0.5 (at a cliff: input_error_std 0.4 or
# meas_std 0.4 is unstable on the set).
# SECOND_IMPROVED_DESIGN (x_max 1 rad/s, input_error_std 0.1) shipped before; the first version
# (input_error_std=(5, 5), the paper's meas_std) had a velocity gain of 0.99994 and became
# unstable with one mode's K_a 22 % low or a measurement 8.5 ms old (notebook 08).
IMPROVED_DESIGN = Design(x_max=(0.3, 0.3, 0.002), feedback_reference="current", meas_std=(1.0, 1.0, 0.01),
                         input_error_std=(0.3, 0.3))
SECOND_IMPROVED_DESIGN = Design(x_max=(1.0, 1.0, 0.002), feedback_reference="current", meas_std=(1.0, 1.0, 0.01),
                                input_error_std=(0.1, 0.1))
FIRST_IMPROVED_DESIGN = Design(x_max=(1.0, 1.0, 0.002), feedback_reference="current", input_error_std=(5.0, 5.0))
