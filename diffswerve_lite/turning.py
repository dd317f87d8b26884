"""Turning the module near the physical limit (beyond the paper, notebook 07).

- ``time_optimal_turn``: the least time the sampled model needs for a turn under the voltage limit,
  exactly, as a linear-programming feasibility problem with bisection on the horizon; also the
  least time to enter a settling band and stay in it, and with the wheel speed held.
- ``profiled_turn``: a reference that obeys the model (velocities consistent with the turn), so the
  feedforward does the work and the LQR only corrects.
- ``continuous_turn_limit``: the same limit with no sampling, solved in closed form (bang-bang).
- ``ExponentialProfile`` and ``exponential_turn``: WPILib's ExponentialProfile written out, and the
  reference the robot code draws from it, without robotpy-wpimath.
- ``optimize_module_state``: never turn more than 90 degrees; reverse the wheel instead (WPILib's
  SwerveModuleState.optimize), with a continuous angle.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, brentq, linprog, milp

from . import _checks
from .model import ModuleConstants, discretize, plant_model

MAX_STEPS = 100_000  # a turn that needs longer than this is treated as unreachable


@dataclass(frozen=True)
class TurnPlan:
    """A planned turn: ``steps`` samples of input ``u``, and the states ``x`` they give.

    float(plan) is its duration in seconds.

    Parameters
    ----------
    time : float
        The duration, s.
    steps : int
        The number of input samples.
    u : numpy.ndarray
        The inputs, V, shape (steps, 2).
    x : numpy.ndarray
        The states (rad/s, rad/s, rad), shape (steps + 1, 3).
    """

    time: float
    steps: int
    u: np.ndarray
    x: np.ndarray

    def __float__(self) -> float:
        return self.time


@functools.lru_cache(maxsize=64)
def _sampled(constants: ModuleConstants, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The sampled plant's A and B (read-only), once per (constants, dt): a sweep asks for the same
    pair in every time_optimal_turn and profiled_turn, and python-control's sampling takes about half a
    millisecond a call. ModuleConstants is a frozen dataclass, so equal constants share an entry."""
    sampled = discretize(plant_model(constants), dt)
    A, B = np.array(sampled.A, float), np.array(sampled.B, float)
    A.flags.writeable = B.flags.writeable = False
    return A, B


def _check_profile(margin, hold, dt):
    """A reference's share of the spare voltage, in (0, 1], and its hold time, s: at least 0 and
    at most MAX_STEPS samples of dt (the rows of the reference are allocated)."""
    margin = _checks.positive_scalar(margin, "margin")
    if margin > 1.0:
        raise ValueError(f"margin must be in (0, 1], got {margin}")
    hold = _checks.finite_scalar(hold, "hold")
    if hold < 0.0:
        raise ValueError(f"hold must be zero or positive, got {hold}")
    if hold / dt > MAX_STEPS:
        raise ValueError(f"hold must be at most MAX_STEPS = {MAX_STEPS} samples of dt = {dt} s, got {hold} s")
    return margin, hold


def _check_turn(constants, dt, angle, wheel_speed, max_voltage):
    if not isinstance(constants, ModuleConstants):
        raise TypeError(f"constants must be a ModuleConstants, got {type(constants).__name__}")
    dt = _checks.positive_scalar(dt, "dt")
    angle = _checks.finite_scalar(angle, "angle")
    wheel_speed = _checks.finite_scalar(wheel_speed, "wheel_speed")
    max_voltage = _checks.positive_scalar(max_voltage, "max_voltage")
    if constants.kv * abs(wheel_speed) >= max_voltage:
        raise ValueError(f"wheel_speed must need less than max_voltage to hold: kv * |wheel_speed| = "
                         f"{constants.kv * abs(wheel_speed):.3f} V >= {max_voltage} V")
    return dt, angle, wheel_speed, max_voltage


def _reach(A, B, x0, target, steps, lower, upper, any_vertex=False):
    """Inputs u_0..u_{steps-1} within [lower, upper] that take x0 exactly to target, or None.

    x_N = A^N x0 + sum_k A^(N-1-k) B u_k is linear in u, so this is an LP with no cost.
    any_vertex: as _feasible's.
    """
    M, b = _reach_equations(A, B, x0, target, steps)
    m = B.shape[1]
    u = _feasible(np.zeros((0, steps * m)), np.zeros(0), M, b, steps * m, lower, upper, any_vertex=any_vertex)
    return None if u is None else u.reshape(steps, m)


def _reach_equations(A, B, x0, target, steps):
    """M u = b says that u_0..u_{steps-1} (stacked) take x0 to target in ``steps`` samples."""
    n = B.shape[0]
    columns, power = [], np.eye(n)
    for _ in range(steps):  # A^0 B, A^1 B, ... then reversed: u_k multiplies A^(N-1-k) B
        columns.append(power @ B)
        power = A @ power
    return np.hstack(columns[::-1]), target - power @ x0


def _front_loaded(A, B, x0, target, steps, lower, upper, method="milp"):
    """The one plan among the ``steps``-sample ones that pushes earliest: it maximizes
    sum_k (steps - k) u_k sign(turn), a moment that rewards voltage in the first samples.

    The minimum-horizon LP has many optimal solutions (any vertex HiGHS happens to return);
    this second stage, with strictly decreasing weights, has one, and it is bang-bang: full
    voltage from the first sample, one switch, at most two samples off the limit (the two
    equations x_N = target fix two unknowns; tests/test_turning.py checks the shape and that
    the plan does not depend on the solver's method). ``method``: "milp" (HiGHS through scipy's
    milp, the cheaper wrapping; profiled_turn's references came out the same floats as with
    linprog's "highs" on the 480 cases checked) or a linprog method. None if no plan of
    ``steps`` samples reaches the target, so that profiled_turn's search probes with this LP.
    """
    M, b = _reach_equations(A, B, x0, target, steps)
    sign = 1.0 if (target - x0)[-1] >= 0 else -1.0
    scale = 1.0 / np.maximum(np.abs(M).max(axis=1), 1e-300)
    cost = -sign * np.arange(steps, 0, -1, dtype=float)
    if method == "milp":
        result = milp(cost, constraints=LinearConstraint(M * scale[:, None], b * scale, b * scale),
                      bounds=Bounds(lower, upper))
    else:
        result = linprog(cost, A_eq=M * scale[:, None], b_eq=b * scale, bounds=[(lower, upper)] * steps, method=method)
    if result.status != 0:  # as _reach: no plan (or none found) at this horizon
        return None
    return np.clip(result.x, lower, upper).reshape(steps, 1)


def _feasible(A_ub, b_ub, A_eq, b_eq, size, lower, upper, *, any_vertex=False):
    """Some u in the box [lower, upper]^size with A_ub u <= b_ub and A_eq u = b_eq, or None.

    any_vertex=True: through scipy's milp (HiGHS too, no integer variables, one stacked constraint),
    which wraps the solver more cheaply than linprog (on the 588 band LPs of notebook 07's sweep,
    3 to 290 columns: about 13 % less time per LP; on its 604 exact LPs, 1 to 155 columns, about
    30 %) but may return another vertex of the feasible set. The two agreed on feasible or not on
    every LP of that sweep. The band search uses it (its exact stage too), as only its horizon (the
    time) is shown; the exact turn's plan is plotted in notebook 07, so its vertex stays linprog's.
    """
    def scaled(M, b):  # rows of similar size for the solver
        scale = 1.0 / np.maximum(np.abs(M).max(axis=1, initial=0.0), 1e-300)
        return M * scale[:, None], b * scale
    A_ub, b_ub = scaled(A_ub, b_ub)
    A_eq, b_eq = scaled(A_eq, b_eq)
    if any_vertex:
        rows = LinearConstraint(np.vstack([A_ub, A_eq]), np.concatenate([np.full(len(b_ub), -np.inf), b_eq]),
                                np.concatenate([b_ub, b_eq]))
        result = milp(np.zeros(size), constraints=rows, bounds=Bounds(lower, upper))
    else:
        result = linprog(np.zeros(size), A_ub=A_ub if len(b_ub) else None, b_ub=b_ub if len(b_ub) else None,
                         A_eq=A_eq, b_eq=b_eq, bounds=[(lower, upper)] * size, method="highs")
    return None if result.status != 0 else np.clip(result.x, lower, upper)


def _trajectory_matrices(A, B, x0, steps):
    """x_k = free[k] + forced[k] @ u (u stacked u_0..u_{steps-1}), for k = 0..steps."""
    n, m = B.shape
    free, forced = [x0], [np.zeros((n, steps * m))]
    for k in range(steps):
        step = A @ forced[-1]
        step[:, k * m:(k + 1) * m] += B
        free.append(A @ free[-1])
        forced.append(step)
    return np.array(free), np.array(forced)


def _run(A, B, x0, u):
    x = [x0]
    for u_k in u:
        x.append(A @ x[-1] + B @ u_k)
    return np.array(x)


def _shortest(A, B, x0, target, lower, upper, dt, infeasible=0, reach=_reach):
    """Bisection on the horizon: feasibility is monotone because the target can be held.

    ``infeasible``: a horizon known to be too short (the continuous limit gives one: a sampled
    input is also a continuous one), where the search starts. ``reach``: the probe, _reach's
    signature; the plan returned is the probe's at the shortest horizon.
    """
    if np.allclose(x0, target, rtol=0.0, atol=1e-12):
        return TurnPlan(0.0, 0, np.zeros((0, B.shape[1])), x0[None, :].copy())
    step = 1
    hi = infeasible + step
    u_hi = reach(A, B, x0, target, hi, lower, upper)
    while u_hi is None:
        infeasible, step = hi, 2 * step
        hi = infeasible + step
        if hi > MAX_STEPS:
            raise ValueError("the turn cannot be reached within MAX_STEPS samples under max_voltage "
                             "(is turn_ratio 0, or dt very small?)")
        u_hi = reach(A, B, x0, target, hi, lower, upper)
    lo = infeasible
    while hi - lo > 1:
        mid = (lo + hi) // 2
        u_mid = reach(A, B, x0, target, mid, lower, upper)
        if u_mid is None:
            lo = mid
        else:
            hi, u_hi = mid, u_mid
    return TurnPlan(hi * dt, hi, u_hi, _run(A, B, x0, u_hi))


def _settle_in_band(A, B, x0, angle, band, steps, tail, lower, upper):
    """Inputs that keep theta within band*|angle| of angle from sample ``steps`` to
    ``steps + tail`` and end there at rest (the velocities back at x0's), or None."""
    n, m = B.shape
    horizon = steps + tail
    free, forced = _trajectory_matrices(A, B, x0, horizon)
    theta = n - 1  # theta is the last state
    rows = forced[steps:, theta]  # theta_k for k = steps .. horizon
    offset = free[steps:, theta]
    width = band * abs(angle)
    A_ub = np.vstack([rows, -rows])
    b_ub = np.concatenate([angle + width - offset, -(angle - width) + offset])
    A_eq = forced[horizon, :theta]  # the velocities at the end: back to x0's, at rest
    b_eq = x0[:theta] - free[horizon, :theta]
    u = _feasible(A_ub, b_ub, A_eq, b_eq, horizon * m, lower, upper, any_vertex=True)
    return None if u is None else u.reshape(horizon, m)


def _shortest_in_band(A, B, x0, angle, band, lower, upper, dt, infeasible=0, reach_floor=0):
    exact = _shortest(A, B, x0, x0 + np.eye(len(x0))[-1] * angle, lower, upper, dt, infeasible,
                      reach=functools.partial(_reach, any_vertex=True))
    if exact.steps == 0:
        return exact
    tail = exact.steps  # samples allowed for coming to rest inside the band (see time_optimal_turn)
    # The exact plan is feasible with N = exact.steps; any N below ``reach_floor`` is not.
    lo, hi = min(reach_floor, exact.steps - 1), exact.steps
    u_hi = np.vstack([exact.u, np.tile(_hold_input(A, B, x0), (tail, 1))])
    while hi - lo > 1:
        mid = (lo + hi) // 2
        u_mid = _settle_in_band(A, B, x0, angle, band, mid, tail, lower, upper)
        if u_mid is None:
            lo = mid
        else:
            hi, u_hi = mid, u_mid
    return TurnPlan(hi * dt, hi, u_hi, _run(A, B, x0, u_hi))


def _hold_input(A, B, x0):
    """The constant input that keeps the velocities of x0 (theta drifts with their common mode)."""
    n = len(x0)
    velocities = slice(0, n - 1)
    return np.linalg.lstsq(B[velocities], x0[velocities] - A[velocities] @ x0, rcond=None)[0]


def _reach_floor(constants, angle, band, common_voltage, dt):
    """A horizon too short to enter the band: even full common-mode voltage from the start,
    never braking, covers theta(t) = |r| s (t - (1 - e^(-a t)) / a), s = common_voltage / kv,
    and entering the band needs (1 - band) |angle| of it. Saves the bisection most of its LPs."""
    if constants.turn_ratio == 0.0:
        return 0
    a, s = constants.kv / constants.ka, common_voltage / constants.kv
    need = (1.0 - band) * abs(angle) / (abs(constants.turn_ratio) * s)  # seconds of "full speed"
    covered = lambda t: t - (1.0 - math.exp(-a * t)) / a - need  # noqa: E731, increasing in t
    t_floor = brentq(covered, 0.0, need + 10.0 / a)
    return max(0, math.ceil(t_floor / dt * (1.0 - 1e-9)) - 1)


def _common_mode(A, B):
    """The sampled common mode alone: s = (v_top + v_bottom)/2 and theta, driven by
    c = (V_top + V_bottom)/2. The difference mode does not touch s or theta (A is symmetric in
    the two motors), so holding the wheel speed only costs kv*|w| volts of headroom."""
    A_c = A[np.ix_([0, 2], [0, 2])] + np.array([[0.0, 0.0], [A[2, 1], 0.0]])  # theta sees v_top + v_bottom
    B_c = (B @ [1.0, 1.0])[[0, 2]][:, None]
    return A_c, B_c


# Measured costs of one LP (HiGHS through scipy, dense): the exact turn's LP (n rows, N m columns)
# takes about EXACT_LP_SECONDS_PER_COLUMN * c + EXACT_LP_ILL_CONDITIONED * c * min(c, tau/dt) s for
# c = N m columns (its columns A^k B barely differ within one motor time constant tau = ka/kv, and the
# solver slows down); the band LP takes about BAND_LP_SECONDS_PER_ENTRY * rows * columns.
EXACT_LP_SECONDS_PER_COLUMN = 1.5e-5
EXACT_LP_ILL_CONDITIONED = 8e-8
BAND_LP_SECONDS_PER_ENTRY = 1.0e-6


def _floor_steps(constants, dt, angle, wheel_speed, max_voltage, hold_wheel_speed, band, states, inputs,
                 name) -> int:
    """Samples known to be too few for the turn: the continuous limit (a sampled input is a
    continuous one too), rounded down. A turn whose LPs, sized from it, would pass the time or
    memory bound (_checks.affordable) is refused here, before any is built."""
    if angle == 0.0:
        return 0
    if constants.turn_ratio == 0.0:
        raise ValueError("the turn cannot be reached: turn_ratio is 0, so no input moves theta")
    floor = continuous_turn_limit(constants, angle, wheel_speed=wheel_speed, max_voltage=max_voltage,
                                  hold_wheel_speed=hold_wheel_speed)
    steps = floor / dt + 1.0  # the sampled turn needs at least this many samples (a float: maybe huge)
    columns = steps * inputs
    per_exact = (EXACT_LP_SECONDS_PER_COLUMN * columns
                 + EXACT_LP_ILL_CONDITIONED * columns * min(columns, constants.time_constant / dt))
    seconds, nbytes = 2 * per_exact, 8.0 * 4 * states * columns  # about two LPs of the exact search
    if band > 0.0:  # then a bisection over horizons up to 2 N, each with 2 (N + 1) band rows
        rows, band_columns = 2 * (steps + 1) + states - 1, 2 * columns
        seconds += math.ceil(math.log2(max(2.0, min(steps, 1e300)))) * BAND_LP_SECONDS_PER_ENTRY * rows * band_columns
        nbytes += 8.0 * (2 * steps + 1) * states * band_columns + 3 * 8.0 * rows * band_columns
    _checks.affordable(seconds, nbytes, f"{name} with dt = {dt} s, angle = {angle} rad"
                       f"{f' and band = {band}' if band > 0.0 else ''} ({steps:.6g} samples or more)",
                       "use a larger dt or a smaller angle" + (", or band=0" if band > 0.0 else ""))
    return max(0, math.ceil(floor / dt * (1.0 - 1e-9)) - 1)


def time_optimal_turn(constants: ModuleConstants, dt: float, angle: float, *, wheel_speed: float = 0.0,
                      max_voltage: float = 12.0, band: float = 0.0,
                      hold_wheel_speed: bool = False) -> TurnPlan:
    """The least time in which the sampled model turns by ``angle`` within the voltage limit.

    The turn starts from [w, -w, 0], w = wheel_speed (motor rad/s), with |V_top|, |V_bottom|
    <= max_voltage at every sample.

    band = 0 (default): exact arrival at rest, x_N = [w, -w, angle]; the shortest N whose LP
    is feasible (bisection: a reachable target can be held).

    band > 0: the least N after which theta stays within band*|angle| of angle for good. The
    state reaches the band by sample N and then comes to rest inside it, velocities back to
    [w, -w], by sample N + T, where T is the exact turn's sample count (any longer tail gives
    the same N in every case tested; see tests/test_turning.py). This is the bound a 2 %
    settling time (band=0.02) must be compared with: it can only be shorter than the exact one.
    The plan's u and x run on to the rest sample N + T.

    hold_wheel_speed=True: (v_top - v_bottom)/2 = w at every sample, as a reference that keeps
    the robot driving must; the turn then has max_voltage - kv*|w| volts of common mode.

    Parameters
    ----------
    constants : ModuleConstants
        The module's constants.
    dt : float
        The loop period, s.
    angle : float
        The turn, rad.
    wheel_speed : float
        w, the wheel's motor speed, rad/s: the turn starts from [w, -w, 0].
    max_voltage : float
        The limit on |V_top| and |V_bottom|, V.
    band : float
        0 for an exact arrival, else the settling band as a fraction of |angle|, in [0, 1).
    hold_wheel_speed : bool
        True: (v_top - v_bottom)/2 stays at w at every sample.

    Returns
    -------
    TurnPlan
        The plan: its time (s), steps, inputs u and states x.

    Raises
    ------
    ValueError
        If a value is out of range, or the turn cannot be reached in ``MAX_STEPS`` samples.
    TypeError
        If constants is not a ModuleConstants, or hold_wheel_speed is not True or False.
    """
    dt, angle, wheel_speed, max_voltage = _check_turn(constants, dt, angle, wheel_speed, max_voltage)
    band = _checks.finite_scalar(band, "band")
    if not 0.0 <= band < 1.0:
        raise ValueError(f"band must be in [0, 1), got {band}")
    if not isinstance(hold_wheel_speed, bool):
        raise TypeError(f"hold_wheel_speed must be True or False, got {type(hold_wheel_speed).__name__}")
    A, B = _sampled(constants, dt)
    # A sampled input is a continuous one too, so the exact turn needs at least the continuous limit.
    infeasible = _floor_steps(constants, dt, angle, wheel_speed, max_voltage, hold_wheel_speed, band,
                              2 if hold_wheel_speed else 3, 1 if hold_wheel_speed else 2, "time_optimal_turn")
    if hold_wheel_speed:
        A_c, B_c = _common_mode(A, B)
        headroom = max_voltage - constants.kv * abs(wheel_speed)
        x0 = np.zeros(2)
        if band == 0.0:
            plan = _shortest(A_c, B_c, x0, np.array([0.0, angle]), -headroom, headroom, dt, infeasible)
        else:
            floor = _reach_floor(constants, angle, band, headroom, dt)
            plan = _shortest_in_band(A_c, B_c, x0, angle, band, -headroom, headroom, dt, infeasible, floor)
        hold = constants.kv * wheel_speed  # the difference voltage that holds w (the DC gain is 1/kv)
        u = plan.u[:, 0:1] + [[hold, -hold]]
        x = np.column_stack([wheel_speed + plan.x[:, 0], -wheel_speed + plan.x[:, 0], plan.x[:, 1]])
        return TurnPlan(plan.time, plan.steps, u, x)
    x0 = np.array([wheel_speed, -wheel_speed, 0.0])
    if band == 0.0:
        return _shortest(A, B, x0, x0 + [0.0, 0.0, angle], -max_voltage, max_voltage, dt, infeasible)
    floor = _reach_floor(constants, angle, band, max_voltage, dt)
    return _shortest_in_band(A, B, x0, angle, band, -max_voltage, max_voltage, dt, infeasible, floor)


def continuous_turn_limit(constants: ModuleConstants, angle: float, *, wheel_speed: float = 0.0,
                          max_voltage: float = 12.0, hold_wheel_speed: bool = False) -> float:
    """The least time in which the continuous model turns by ``angle``: the limit with no sampling.

    From [w, -w, 0] to [w, -w, angle] with |V_top|, |V_bottom| <= max_voltage.

    Solved, not simulated. The voltage limits are per motor, so each motor is its own problem:
    move as far as possible in time T, starting and ending at its own speed v0. By Pontryagin's
    principle that is bang-bang, +V then -V; with a = kv/ka and s = V/kv the end speed fixes the
    switch, and the motor gets s*T - 2*s*t2 of travel with e^(-a t2) = beta + alpha e^(-a T),
    alpha = (s - v0)/(2s), beta = (s + v0)/(2s). Adding the two motors (v0 = +w and -w, so
    alpha and beta swap) and theta = turn_ratio * (travel_top + travel_bottom)/2 gives, with
    E = e^(-a T), K = e^(-a |angle| / (|turn_ratio| s)) and p = alpha*beta = (1 - (w/s)^2)/4:

        p (1 - E)^2 = E (1/K - 1),   so   E = 2 / (2 + g + sqrt(g (g + 4))),  g = (1/K - 1) / p.

    At rest (p = 1/4) this is WPILib's ExponentialProfile time for the common mode.
    hold_wheel_speed=True keeps (v_top - v_bottom)/2 = w throughout: the common mode alone,
    with max_voltage - kv*|w| volts, which is the at-rest formula with a smaller s.

    Parameters
    ----------
    constants : ModuleConstants
        The module's constants.
    angle : float
        The turn, rad.
    wheel_speed : float
        w, the wheel's motor speed, rad/s.
    max_voltage : float
        The limit on |V_top| and |V_bottom|, V.
    hold_wheel_speed : bool
        True: (v_top - v_bottom)/2 stays at w throughout.

    Returns
    -------
    float
        The least time, s (0 for a zero angle).

    Raises
    ------
    ValueError
        If turn_ratio is 0, a value is out of range, or no voltage is left after holding w.
    TypeError
        If constants is not a ModuleConstants, or hold_wheel_speed is not True or False.
    """
    _, angle, wheel_speed, max_voltage = _check_turn(constants, 1.0, angle, wheel_speed, max_voltage)
    if not isinstance(hold_wheel_speed, bool):
        raise TypeError(f"hold_wheel_speed must be True or False, got {type(hold_wheel_speed).__name__}")
    if constants.turn_ratio == 0.0:
        raise ValueError("the turn cannot be reached: turn_ratio is 0")
    if angle == 0.0:
        return 0.0
    a = constants.kv / constants.ka  # 1/s, the motor pole
    # max_voltage - kv |w| exactly (as fractions), rounded once: near the free speed it is all there is.
    spare = float(Fraction(max_voltage) - Fraction(constants.kv) * Fraction(abs(wheel_speed)))
    if hold_wheel_speed:
        s, p = spare / constants.kv, 0.25
    else:
        s = max_voltage / constants.kv  # motor rad/s, free speed at max_voltage
        below = spare / max_voltage  # 1 - |w|/s
        p = below * (2.0 - below) / 4.0  # (1 - (w/s)^2)/4 = (1 - |w|/s)(1 + |w|/s)/4, no cancellation
    if not (s > 0.0 and p > 0.0 and math.isfinite(s)):
        raise ValueError(f"the turn limit cannot be computed: the voltage left after holding wheel_speed = "
                         f"{wheel_speed} is within rounding of 0 (kv * |wheel_speed| = "
                         f"{constants.kv * abs(wheel_speed)!r} V, max_voltage = {max_voltage!r} V)")
    return _bang_bang_time(a, angle, constants.turn_ratio, s, p)


def _bang_bang_time(a: float, angle: float, turn_ratio: float, s: float, p: float) -> float:
    """T = -log(E) / a from continuous_turn_limit's closed form, in log space: x = a |angle| /
    (|turn_ratio| s), log g = log(e^x - 1) - log p, -log E = log(1 + h) with
    h = (g + sqrt(g (g + 4)))/2. No intermediate overflows (e^x, g and g^2 reach 1e300 and far
    beyond on turns a module can make: 300 rad, or 0.05 V)."""
    log_p = math.log(p)
    log_full_speed = math.log(abs(angle)) - math.log(abs(turn_ratio)) - math.log(s)  # log(|angle| / (|r| s))
    log_x = math.log(a) + log_full_speed  # every factor is a positive finite float
    if log_x <= 0.0:  # x <= 1: e^x - 1 and g are moderate (g is large only for a tiny p)
        x = math.exp(log_x)
        log_g = (math.log(math.expm1(x)) if x > 0.0 else log_x) - log_p  # x = 0: underflow, e^x - 1 = x
        if log_g <= 0.0:
            g = math.exp(log_g)
            if g > 0.0:
                time = math.log1p((g + math.sqrt(g * (g + 4.0))) / 2.0) / a
            else:  # g underflows: -log E = sqrt(g) (1 + O(sqrt g))
                time = math.exp(log_g / 2.0 - math.log(a))
        else:
            time = _log_one_plus_h(log_g) / a
    else:  # x > 1 (maybe beyond the float range): T = x/a + (-log E - x)/a, the bracket is moderate
        x = math.exp(log_x) if log_x < 709.0 else math.inf
        log_em1_minus_x = math.log1p(-math.exp(-x))  # log(e^x - 1) - x
        log_g_minus_x = log_em1_minus_x - log_p
        log_g = x + log_g_minus_x
        log_h_minus_log_g = _log_h_minus_log_g(log_g)
        log_h = log_g + log_h_minus_log_g
        full_speed = abs(angle) / abs(turn_ratio) / s  # s at the common mode's free speed: x / a
        if not (0.0 < full_speed < math.inf):  # an intermediate left the float range, not the quotient
            full_speed = math.exp(log_full_speed) if log_full_speed < 709.0 else math.inf
        time = full_speed + (log_g_minus_x + log_h_minus_log_g + math.log1p(math.exp(-log_h))) / a
    if not (math.isfinite(time) and time > 0.0):
        raise ValueError(f"the turn limit for angle = {angle} cannot be computed: it is "
                         f"{'beyond the float range' if time > 0 else 'below the smallest float'} (s)")
    return time


def _log_h_minus_log_g(log_g: float) -> float:
    """log(h / g) = log((1 + sqrt(1 + 4/g)) / 2) for g = e^log_g >= 1."""
    return math.log((1.0 + math.sqrt(1.0 + 4.0 * math.exp(-log_g))) / 2.0)


def _log_one_plus_h(log_g: float) -> float:
    """log(1 + h), h = (g + sqrt(g (g + 4)))/2, for g = e^log_g >= 1, without forming g^2."""
    log_h = log_g + _log_h_minus_log_g(log_g)
    return log_h + math.log1p(math.exp(-log_h))


def profiled_turn(constants: ModuleConstants, dt: float, angle: float, *, wheel_speed: float = 0.0,
                  max_voltage: float = 12.0, margin: float = 0.95, hold: float = 0.5) -> np.ndarray:
    """A (steps, 3) reference for turning by ``angle`` while the wheel spins at ``wheel_speed``.

    Row k is r_{k+1}, the reference handed to ``set_next_r`` at step k, starting from
    x0 = [w, -w, 0]. The turn is the time-optimal common-mode plan for ``margin`` times the
    voltage left after holding the wheel speed, so the rest is headroom for feedback; it is
    run through the model, so v_top + v_bottom = 2 theta_dot / turn_ratio and
    (v_top - v_bottom) / 2 = wheel_speed hold exactly (sampled). ``hold`` seconds of the
    final state follow, to watch it settle.

    This is the discrete-time cousin of WPILib's ExponentialProfile: full voltage one way,
    then the other, for a first-order velocity system. Of the many minimum-time plans the LP
    admits, it is the one that pushes earliest (``_front_loaded``): full common-mode voltage
    from the first sample, one switch, at most two samples off the limit.

    Parameters
    ----------
    constants : ModuleConstants
        The module's constants.
    dt : float
        The loop period, s.
    angle : float
        The turn, rad.
    wheel_speed : float
        w, the wheel's motor speed, rad/s: the turn starts from [w, -w, 0].
    max_voltage : float
        The limit on |V_top| and |V_bottom|, V.
    margin : float
        The share of the voltage left after holding the wheel speed that the turn uses, in (0, 1].
    hold : float
        Seconds of the final state after the turn, to watch it settle.

    Returns
    -------
    numpy.ndarray
        The reference states (rad/s, rad/s, rad), shape (steps, 3).

    Raises
    ------
    ValueError
        If a value is out of range, or the turn needs more than ``MAX_STEPS`` samples.
    TypeError
        If constants is not a ModuleConstants.
    """
    dt, angle, wheel_speed, max_voltage = _check_turn(constants, dt, angle, wheel_speed, max_voltage)
    margin, hold = _check_profile(margin, hold, dt)
    A, B = _sampled(constants, dt)
    # The common mode alone: s = (v_top + v_bottom)/2 and theta, driven by c = (V_top + V_bottom)/2.
    # The difference stays at wheel_speed, held by +-kv*w, which does not touch s or theta.
    A_c, B_c = _common_mode(A, B)
    headroom = margin * (max_voltage - constants.kv * abs(wheel_speed))
    # The continuous limit with the same common-mode voltage is a floor, as in time_optimal_turn.
    infeasible = _floor_steps(constants, dt, angle, 0.0, headroom, False, 0.0, 2, 1, "profiled_turn")
    target = np.array([0.0, angle])
    # The horizon search probes with the front-loaded LP itself: its plan at the shortest horizon
    # is the one wanted, and a feasibility LP first would solve that horizon twice.
    plan = _shortest(A_c, B_c, np.zeros(2), target, -headroom, headroom, dt, infeasible, reach=_front_loaded)
    s, theta = plan.x[1:, 0], plan.x[1:, 1]
    turn = np.column_stack([wheel_speed + s, -wheel_speed + s, theta])
    tail = np.tile([wheel_speed, -wheel_speed, angle], (int(round(hold / dt)), 1))
    return np.vstack([turn, tail]) if len(turn) else tail


def _log(x: float) -> float:
    """C++'s std::log: NaN for a negative argument, -inf at 0."""
    return math.log(x) if x > 0 else (-math.inf if x == 0 else math.nan)


class ExponentialProfile:
    """WPILib's ExponentialProfile (frc/trajectory/ExponentialProfile.h), in numpy-free Python.

    The voltage-limited motion of a first-order velocity system V = kv x' + ka x'': full input
    one way, then the other. Written here so that no notebook needs robotpy-wpimath; the tests
    compare it with wpimath's ExponentialProfileMeterVolts where that is installed. States are
    (position, velocity) tuples. Each method follows the C++ line by line.

    Parameters
    ----------
    max_input : float
        The input limit, V.
    kv : float
        V per unit of velocity.
    ka : float
        V per unit of acceleration.

    Raises
    ------
    ValueError
        If one of them is not positive and finite.
    """

    def __init__(self, max_input: float, kv: float, ka: float) -> None:
        self.max_input = _checks.positive_scalar(max_input, "max_input")
        kv, ka = _checks.positive_scalar(kv, "kv"), _checks.positive_scalar(ka, "ka")
        self.A, self.B = -kv / ka, 1.0 / ka  # Constraints.fromCharacteristics

    @property
    def max_velocity(self) -> float:
        """The top speed at max_input, in position units per second (max_input / kv)."""
        return -self.max_input * self.B / self.A

    def calculate(self, t: float, current: tuple[float, float], goal: tuple[float, float]) -> tuple[float, float]:
        """The (position, velocity) of the profile ``t`` seconds after ``current``.

        Parameters
        ----------
        t : float
            The time since current, s.
        current : tuple of float
            (position, velocity) now.
        goal : tuple of float
            (position, velocity) at the end.

        Returns
        -------
        tuple of float
            (position, velocity) at t.

        Raises
        ------
        ValueError
            If the profile has no solution (a velocity beyond max_velocity, say).
        """
        current, goal = self._state(current, "current"), self._state(goal, "goal")
        t = _checks.finite_scalar(t, "t")
        u = (-1.0 if self._should_flip_input(current, goal) else 1.0) * self.max_input
        inflection = self._inflection_point(current, goal, u)
        inflection_time, total_time = self._timing(current, inflection, goal, u)
        if t < 0.0:
            return current
        if t < inflection_time:
            state = (self._distance_from_time(t, u, current), self._velocity_from_time(t, u, current))
        elif t < total_time:
            state = (self._distance_from_time(t - total_time, -u, goal),
                     self._velocity_from_time(t - total_time, -u, goal))
        else:
            state = goal
        return self._finite(state, current, goal)

    def timing(self, current: tuple[float, float], goal: tuple[float, float]) -> tuple[float, float]:
        """(inflection time, total time) in seconds: CalculateProfileTiming.

        Parameters
        ----------
        current : tuple of float
            (position, velocity) now.
        goal : tuple of float
            (position, velocity) at the end.

        Returns
        -------
        tuple of float
            The time of the switch and the total time, s.

        Raises
        ------
        ValueError
            If the profile has no solution.
        """
        current, goal = self._state(current, "current"), self._state(goal, "goal")
        u = (-1.0 if self._should_flip_input(current, goal) else 1.0) * self.max_input
        return self._finite(self._timing(current, self._inflection_point(current, goal, u), goal, u),
                            current, goal)

    def _finite(self, values, current, goal):
        # WPILib's C++ lets a log of a negative number become NaN (a velocity beyond
        # max_velocity, say); here that is an error, not a silent NaN.
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"the profile has no solution from current={current} to goal={goal} "
                             f"(max_velocity is {self.max_velocity:.6g})")
        return values

    @staticmethod
    def _state(state, name):
        values = _checks.vector(state, name, 2)
        return float(values[0]), float(values[1])

    def _inflection_point(self, current, goal, u):
        if current == goal:
            return current
        velocity = self._inflection_velocity(u, current, goal)
        return (self._distance_from_velocity(velocity, -u, goal), velocity)

    def _timing(self, current, inflection, goal, u):
        u_dir = abs(u) / u
        epsilon = 1e-9
        if abs(u_dir * self.max_velocity - inflection[1]) < epsilon:
            solvable_v = inflection[1]
            if abs(current[1] - inflection[1]) < epsilon:
                t_to_solvable_v, x_at_solvable_v = 0.0, current[0]
            else:
                solvable_v += u_dir * epsilon if abs(current[1]) > self.max_velocity else -u_dir * epsilon
                t_to_solvable_v = self._time_from_velocity(solvable_v, u, current[1])
                x_at_solvable_v = self._distance_from_velocity(solvable_v, u, current)
            forward = t_to_solvable_v + u_dir * (inflection[0] - x_at_solvable_v) / self.max_velocity
        else:
            forward = self._time_from_velocity(inflection[1], u, current[1])
        backward = self._time_from_velocity(inflection[1], -u, goal[1])
        return forward, forward - backward

    def _distance_from_time(self, t, u, initial):
        A, B = self.A, self.B
        return initial[0] + (-B * u * t + (initial[1] + B * u / A) * (math.exp(A * t) - 1)) / A

    def _velocity_from_time(self, t, u, initial):
        A, B = self.A, self.B
        return (initial[1] + B * u / A) * math.exp(A * t) - B * u / A

    def _time_from_velocity(self, velocity, u, initial):
        A, B = self.A, self.B
        return _log((A * velocity + B * u) / (A * initial + B * u)) / A

    def _distance_from_velocity(self, velocity, u, initial):
        A, B = self.A, self.B
        return (initial[0] + (velocity - initial[1]) / A
                - B * u / (A * A) * _log((A * velocity + B * u) / (A * initial[1] + B * u)))

    def _inflection_velocity(self, u, current, goal):
        A, B = self.A, self.B
        u_dir = u / abs(u)
        position_delta, velocity_delta = goal[0] - current[0], goal[1] - current[1]
        scalar = (A * current[1] + B * u) * (A * goal[1] - B * u)
        power = -A / B / u * (A * position_delta - velocity_delta)
        a = -A * A
        c = B * B * u * u + scalar * math.exp(power)
        if -1e-9 < c < 0:  # as WPILib: numeric noise around 0
            return 0.0
        return u_dir * math.sqrt(-c / a) if -c / a >= 0 else math.nan

    def _should_flip_input(self, current, goal):
        u = self.max_input
        v0, xf, vf = current[1], goal[0], goal[1]
        x_forward = self._distance_from_velocity(vf, u, current)
        x_reverse = self._distance_from_velocity(vf, -u, current)
        if v0 >= self.max_velocity:
            return xf < x_reverse
        if v0 <= -self.max_velocity:
            return xf < x_forward
        a, b, c, d = v0 >= 0, vf >= 0, xf >= x_forward, xf >= x_reverse
        return (a and not d) or (b and not c) or (not c and not d)


def exponential_turn(constants: ModuleConstants, dt: float, angle: float, *, wheel_speed: float = 0.0,
                     max_voltage: float = 12.0, margin: float = 0.95, hold: float = 0.5) -> np.ndarray:
    """The reference the robot code draws from WPILib's ExponentialProfile, as ``profiled_turn``'s.

    Row k of the (steps, 3) array is r_{k+1}, from x0 = [w, -w, 0].

    The profile plans theta for the common-mode voltage c = (kv/|r|) theta' + (ka/|r|) theta''
    (r = turn_ratio) with ``margin`` times the voltage left after holding the wheel speed, and is
    stepped as a robot steps it: state = calculate(dt, state, goal) once per loop period.
    It is continuous, so it does not obey the sampled model exactly (unlike profiled_turn).

    Parameters
    ----------
    constants : ModuleConstants
        The module's constants.
    dt : float
        The loop period, s.
    angle : float
        The turn, rad.
    wheel_speed : float
        w, the wheel's motor speed, rad/s: the turn starts from [w, -w, 0].
    max_voltage : float
        The limit on |V_top| and |V_bottom|, V.
    margin : float
        The share of the voltage left after holding the wheel speed that the turn uses, in (0, 1].
    hold : float
        Seconds of the final state after the turn, to watch it settle.

    Returns
    -------
    numpy.ndarray
        The reference states (rad/s, rad/s, rad), shape (steps, 3).

    Raises
    ------
    ValueError
        If a value is out of range, or the turn needs more than ``MAX_STEPS`` samples.
    TypeError
        If constants is not a ModuleConstants.
    """
    dt, angle, wheel_speed, max_voltage = _check_turn(constants, dt, angle, wheel_speed, max_voltage)
    margin, hold = _check_profile(margin, hold, dt)
    if constants.turn_ratio == 0.0:
        raise ValueError("the turn cannot be reached: turn_ratio is 0")
    if abs(angle) > _checks.MAX_MAGNITUDE:
        raise ValueError(f"angle must be at most {_checks.MAX_MAGNITUDE:.0e} rad in magnitude, got {angle}")
    ratio = abs(constants.turn_ratio)
    sign = math.copysign(1.0, constants.turn_ratio)
    profile = ExponentialProfile(margin * (max_voltage - constants.kv * abs(wheel_speed)),
                                 constants.kv / ratio, constants.ka / ratio)
    if not np.finfo(float).tiny <= profile.max_velocity < math.inf:
        raise ValueError(f"max_voltage = {max_voltage} V and margin = {margin} make the profile's top speed "
                         f"{profile.max_velocity:.3g} rad/s, not a normal positive float")
    state, goal = (0.0, 0.0), (sign * angle, 0.0)
    _, total = profile.timing(state, goal)
    if not total / dt <= MAX_STEPS - 1:  # refused, not cut short: a cut would jump to the target
        raise ValueError(f"the profiled turn by angle = {angle} rad takes {total:.6g} s, more than MAX_STEPS = "
                         f"{MAX_STEPS} samples of dt = {dt} s: use a larger dt or a smaller angle")
    rows = []
    for _ in range(math.ceil(total / dt * (1 + 1e-12)) + 1):
        if state == goal:
            break
        state = profile.calculate(dt, state, goal)
        common = state[1] / ratio  # motor rad/s of common mode
        rows.append([wheel_speed + common, -wheel_speed + common, sign * state[0]])
    if state != goal:  # the profile ends at t = total: stepping dt past it lands on the goal
        raise RuntimeError(f"the profiled turn by angle = {angle} rad did not reach its goal in {len(rows)} "
                         f"samples of dt = {dt} s (please report)")
    rows += [[wheel_speed, -wheel_speed, angle]] * int(round(hold / dt))
    return np.array(rows, float).reshape(-1, 3)


def optimize_module_state(angle: float, speed: float, current_angle: float) -> tuple[float, float]:
    """WPILib's SwerveModuleState.optimize, for a continuous module angle.

    The target angle is moved by a whole number of turns to lie within pi of
    ``current_angle`` (so the reference never jumps at +-pi), and if that still means turning
    more than 90 degrees, the angle is moved by half a turn and the wheel speed reversed instead.

    Parameters
    ----------
    angle : float
        The target module angle, rad.
    speed : float
        The target wheel speed (any unit).
    current_angle : float
        The module's angle now, rad (continuous, not wrapped).

    Returns
    -------
    angle : float
        The angle to command, rad.
    speed : float
        The speed to command, the same unit.
    """
    angle = _checks.finite_scalar(angle, "angle")
    speed = _checks.finite_scalar(speed, "speed")
    current_angle = _checks.finite_scalar(current_angle, "current_angle")
    delta = math.remainder(angle - current_angle, 2 * math.pi)  # in [-pi, pi]
    if abs(delta) > math.pi / 2:
        delta -= math.copysign(math.pi, delta)
        speed = -speed
    return current_angle + delta, speed
