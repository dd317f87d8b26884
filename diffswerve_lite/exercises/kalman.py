"""The "Try it" checkers of notebook 05: the Kalman filter."""

from __future__ import annotations

import math

from ..kalman import KalmanFilter
from ..model import plant_model
from .feedback import Feedback, ParameterError, exercise, number_feedback, positive


def _per_sample_std(meas_std: float = 0.02, dt: float = 0.005):
    positive(dt=dt)
    return meas_std / math.sqrt(dt)


@exercise(_per_sample_std)
def check_per_sample_std(answer, expected, meas_std, dt):
    """Per-sample measurement std the filter assumes: sqrt(R_d) = sigma / sqrt(dt).

    Parameters
    ----------
    answer : float or None
        The student's answer: the per-sample std (None: not answered yet).
    meas_std : float
        The continuous measurement std sigma.
    dt : float
        The loop period, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return number_feedback(answer, expected, "WPILib's DiscretizeR uses R_d = R / dt, so the per-sample std is "
                           "sigma / sqrt(dt).", "R_d = R_c / dt is a variance; the std is its square root.",
                           unit=" rad/s",
                           wrong=[(meas_std * math.sqrt(dt), "That is sigma * sqrt(dt), the rule for the "
                                                             "process noise: "
                                                             "a measurement averaged over one period is noisier."),
                                  (meas_std / dt, "That divides the std by dt: R_d = R_c / dt divides the variance, "
                                                  "the square of the std."),
                                  (meas_std**2 / dt, "That is the variance R_d: the question asks for the std.")])


def _velocity_gain(meas_std: float = 0.05, dt: float = 0.02):
    return float(KalmanFilter(plant_model(), (0.1, 0.1, 0.1), (meas_std,) * 3, dt).K[0, 0])


@exercise(_velocity_gain)
def check_velocity_gain(answer, expected, meas_std, dt):
    """K[0, 0] (filter form) of the Kalman filter with every measurement std set to ``meas_std``.

    Parameters
    ----------
    answer : float or None
        The student's answer: K[0, 0] (None: not answered yet).
    meas_std : float
        Every measurement's std.
    dt : float
        The loop period, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    kf = KalmanFilter(plant_model(), (0.1, 0.1, 0.1), (meas_std,) * 3, dt)
    return number_feedback(answer, expected, "Noisier sensors get a smaller gain: the filter leans on the model.",
                           "build the filter with the new measurement stds and read the entry of K for a v_top "
                           "measurement (row 1, column 1).",
                           wrong=[(float(kf.predictor_gain[0, 0]), "That is the predictor-form gain L = A_d K "
                                                                   "(python-control's dlqe): WPILib's filter uses K."),
                                  (float(kf.K[2, 2]), "That is the theta entry: the question asks for v_top's.")])


# Issue 28: a chain and a choice (the second parts of 05.1 and 05.2) -------------------------

def _continuous_std(per_sample_std: float = 0.25, dt: float = 0.005):
    if not per_sample_std > 0 or not dt > 0:
        raise ParameterError("per_sample_std and dt must be positive")
    return per_sample_std * math.sqrt(dt)  # the filter divides by sqrt(dt) again (R becomes R / dt)


@exercise(_continuous_std)
def check_continuous_std(answer, expected, per_sample_std, dt):
    """The continuous ``meas_std`` to give the filter for a sensor whose per-sample std is known.

    Parameters
    ----------
    answer : float or None
        The student's answer: meas_std, (rad/s) * sqrt(s) (None: not answered yet).
    per_sample_std : float
        The sensor's standard deviation per sample, rad/s.
    dt : float
        The loop period, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return number_feedback(answer, expected, "The filter turns meas_std into a per-sample std by dividing by sqrt(dt), "
                           "so going back multiplies: meas_std = per-sample std * sqrt(dt).",
                           "undo what the filter does with meas_std (the exercise above).",
                           wrong=[(per_sample_std / math.sqrt(dt), "That is the step above again, forwards: undo it."),
                                  (per_sample_std * dt, "The filter divides the variance by dt, so the std by "
                                                        "sqrt(dt)."),
                                  (per_sample_std, "The filter does not take per-sample stds: it divides by "
                                                   "sqrt(dt).")])


def _better_upgrade(dt: float = 0.02):
    plant = plant_model()
    paper_state, paper_meas = (0.1, 0.1, 0.1), (0.01, 0.01, 0.01)
    sensor = KalmanFilter(plant, paper_state, tuple(s / 2 for s in paper_meas), dt)    # A: half the sensor noise
    model = KalmanFilter(plant, tuple(s / 2 for s in paper_state), paper_meas, dt)     # B: half the model's drift
    return "A" if sensor.P_posterior[0, 0] < model.P_posterior[0, 0] else "B"


@exercise(_better_upgrade)
def check_better_upgrade(answer, expected, dt):
    """Which of two upgrades ("A": half the sensor noise, "B": half the process noise) helps the v_t estimate more.

    Parameters
    ----------
    answer : str or None
        The student's answer: "A" or "B" (None: not answered yet).
    dt : float
        The loop period, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    if not isinstance(answer, str) or answer.strip().upper() not in ("A", "B"):
        return Feedback(False, f"Not yet: the answer is one of two letters, \"A\" or \"B\"; you gave {answer!r}.")
    if answer.strip().upper() == expected:
        return Feedback(True, "Correct. Per sample the sensor's noise is meas_std / sqrt(dt), large "
                              "against what the model drifts in one sample (about state_std * sqrt(dt)): the "
                              "filter leans on the model, so a better model helps it more.")
    return Feedback(False, "Not yet: compare both as the filter sees them, per sample: meas_std / sqrt(dt) against "
                           "state_std * sqrt(dt), or build both filters and compare sqrt(P+[0, 0]).")
