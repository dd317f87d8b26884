"""The "Try it" checkers of notebook 12: your module, end to end (12.2 reuses ``sysid.check_sysid_mode``)."""

from __future__ import annotations

import math

from .feedback import Feedback, exercise, number_feedback, read_number

BATTERY = 12.0  # V: no steady answer can ask for more


def _steer_voltage(steer_rate_degrees: float = 90.0, ks: float = 0.15, kv: float = 0.0195, gear_ratio: float = 28.0):
    motor_speed = math.radians(steer_rate_degrees) * gear_ratio  # motor rad/s: theta' = turn_ratio * v (eq. 24)
    return math.copysign(ks, motor_speed) + kv * motor_speed     # V: a steady speed needs ks + kv v, no ka term


@exercise(_steer_voltage)
def check_steer_voltage(answer, expected, steer_rate_degrees, ks, kv, gear_ratio):
    """The voltage on each motor (common mode) that steers the module at a steady rate.

    The bring-up check of notebook 12 run backwards: from the module's rate to each motor's speed
    (the gearing), then to the volts that hold that speed (friction included).

    Parameters
    ----------
    answer : float or None
        The student's answer: the voltage on each motor, V (None: not answered yet).
    steer_rate_degrees : float
        The module's steady steering rate, degrees per second.
    ks : float
        Static friction, V.
    kv : float
        Motor velocity constant, V/(rad/s).
    gear_ratio : float
        Motor radians per module radian (1 / turn_ratio).

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    rate = math.radians(steer_rate_degrees)  # module rad/s
    speed = rate * gear_ratio  # motor rad/s
    friction = math.copysign(ks, speed)
    wrong = [(kv * speed, "That leaves friction out: at a steady speed each motor still needs K_s volts just to "
                          "keep turning, on top of the back-EMF."),
             (kv * speed - friction, "Friction takes volts away from the motion, so holding a speed needs K_s "
                                     "more, not less."),
             (friction + kv * steer_rate_degrees * gear_ratio, "That uses the rate in degrees per second as if "
                                                               "it were rad/s: the gearing and K_v work in radians."),
             (friction + kv * rate / gear_ratio, "That divides by the gearing where it multiplies: a motor turns "
                                                 "many times for one turn of the module, so it spins faster than "
                                                 "the module steers."),
             (friction + kv * rate, "That is the module's rate, not the motor's: the gearing comes between them."),
             (friction + kv * speed / 2, "The common mode is the mean of the two motors' speeds, (v_t + v_b)/2, not "
                                         "their sum: with both motors at v the module steers at turn_ratio v."),
             (speed, "That is the motor speed (rad/s); the question asks for the volts that hold it.")]
    value, refused = read_number(answer)
    if refused:
        return refused
    if abs(value) > BATTERY >= abs(expected) and not any(math.isclose(value, w, rel_tol=6e-3) for w, _ in wrong):
        return Feedback(False, f"Not yet: that is more than the battery's {BATTERY:g} V can give, and this steering "
                               "rate needs less. Hint: first each motor's speed from the module's rate (the "
                               "gearing), then the volts that hold it.")
    return number_feedback(value, expected, "Both motors at one speed v steer the module at turn_ratio v (eq. 24), "
                           "so v = rate / turn_ratio; holding a steady speed takes V = ks + kv v on each motor, with "
                           "no acceleration term.",
                           "first each motor's speed from the module's rate (the gearing, in radians), then the "
                           "volts that hold that speed, friction included.",
                           unit=" V", rel=2e-3, wrong=wrong)
