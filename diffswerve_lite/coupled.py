"""Beyond the paper's model: coupled inertia and static friction (notebook 10).

The paper's eqs. 10-11 give each motor its own copy of eq. 7 with one K_a. In a differential the
two motors drive one load through two modes:

- the common mode s = (v_top + v_bottom) / 2 turns the module (eq. 12); it is loaded by the
  module's rotational inertia about its steering axis;
- the differential mode d = (v_top - v_bottom) / 2 spins the wheel; it is loaded by the wheel and
  by the robot's mass the wheel pushes.

Each mode obeys eq. 6 on its own, V_mode = K_v v_mode + K_a,mode a_mode, with its own
acceleration constant. We take those two acceleration constants as the parameters (not the
inertias): they are what a SysId run per mode measures (both motors the same voltage, then
opposite voltages), in the same units as the paper's K_a, V per (rad/s^2) of motor
acceleration. Each is R / K_t times the inertia one motor sees in that mode at its shaft, so a
heavier mode has the larger K_a. K_v, the back-EMF, belongs to the motor and is the same in
both modes.

In motor coordinates that is V = K_v v + M v_dot with the acceleration matrix
M = [[a + b, a - b], [a - b, a + b]] / 2 (a = K_a,common, b = K_a,differential), so
A = -K_v M^-1 and B = M^-1 carry off-diagonal terms: the motors are coupled. With a = b the
matrix is K_a I and the model is exactly the paper's.

Static friction K_s (WPILib's SimpleMotorFeedforward kS, in volts per motor) makes the plant
nonlinear: each moving motor loses K_s volts against its direction of motion. ``FrictionPlant``
steps that exactly enough for a simulation; see ``SampledFrictionPlant.step``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import ArrayLike

from . import _checks
from .model import INPUT_NAMES, STATE_NAMES, ModuleConstants, discretize

MAX_MODE_RATIO = 1e6  # ka_differential / ka_common (or its inverse): M^-1 keeps 1e-10 of relative accuracy


@dataclass(frozen=True)
class CoupledConstants:
    """Physical constants of one module with coupled modes and static friction.

    Parameters
    ----------
    kv : float
        V per (rad/s) of motor speed, both motors, both modes (eq. 22).
    ka_common : float
        V per (rad/s^2) of common-mode (steering) motor acceleration.
    ka_differential : float
        V per (rad/s^2) of differential-mode (driving) motor acceleration.
    turn_ratio : float
        Module rad per motor rad of the common mode (eq. 24).
    ks : float
        Static-friction voltage per motor, V (0: no friction, the plant is linear).

    Raises
    ------
    ValueError
        If a constant is out of range, or ka_differential / ka_common is outside
        1/MAX_MODE_RATIO to MAX_MODE_RATIO (the model would be numerically singular).
    """

    kv: float = 0.023
    ka_common: float = 0.001
    ka_differential: float = 0.001
    turn_ratio: float = 1 / 28
    ks: float = 0.0

    def __post_init__(self) -> None:
        for name in ("kv", "ka_common", "ka_differential"):
            object.__setattr__(self, name, _checks.positive_scalar(getattr(self, name), name))
        object.__setattr__(self, "turn_ratio", _checks.finite_scalar(self.turn_ratio, "turn_ratio"))
        ks = _checks.finite_scalar(self.ks, "ks")
        if ks < 0.0:
            raise ValueError(f"ks must be zero or positive (volts), got {ks}")
        object.__setattr__(self, "ks", ks)
        # The model divides by each K_a and by kv (as ModuleConstants): those quotients must be normal floats.
        for ka_name in ("ka_common", "ka_differential"):
            ka = getattr(self, ka_name)
            for quotient, text in ((self.kv / ka, f"kv/{ka_name}"), (1.0 / ka, f"1/{ka_name}"),
                                   (ka / self.kv, f"{ka_name}/kv")):
                if not (np.finfo(float).tiny <= quotient < math.inf):
                    raise ValueError(f"kv = {self.kv} and {ka_name} = {ka} are out of range: {text} = "
                                     f"{quotient} is not a normal positive float")
        # M = [[a + b, a - b], [a - b, a + b]] / 2 has eigenvalues a and b: beyond this ratio a + b
        # rounds the smaller one away and M^-1 (the model) is numerically singular.
        ratio = self.ka_differential / self.ka_common
        if not 1.0 / MAX_MODE_RATIO <= ratio <= MAX_MODE_RATIO:
            raise ValueError(f"ka_differential / ka_common must be from {1 / MAX_MODE_RATIO:g} to {MAX_MODE_RATIO:g}, "
                             f"got {ratio:.3g} (ka_common = {self.ka_common}, ka_differential = "
                             f"{self.ka_differential}): the coupled model would be numerically singular")

    @classmethod
    def from_mode_ratio(cls, mode_ratio: float, base: ModuleConstants | None = None,
                        ks: float = 0.0) -> CoupledConstants:
        """Constants whose ka_differential / ka_common is ``mode_ratio``, around ``base``'s K_a.

        ka_common = ka / sqrt(ratio), ka_differential = ka * sqrt(ratio): their geometric mean
        stays the paper's ka, so neither mode is favoured.

        Parameters
        ----------
        mode_ratio : float
            ka_differential / ka_common, 1/MAX_MODE_RATIO to MAX_MODE_RATIO.
        base : ModuleConstants, optional
            Where kv, ka and turn_ratio come from; ``ModuleConstants()`` when None.
        ks : float
            Static-friction voltage per motor, V.

        Returns
        -------
        CoupledConstants
            The coupled constants.

        Raises
        ------
        TypeError
            If base is not a ModuleConstants.
        ValueError
            If mode_ratio is not positive or out of range.
        """
        base = ModuleConstants() if base is None else base
        if not isinstance(base, ModuleConstants):
            raise TypeError(f"base must be a ModuleConstants, got {type(base).__name__}")
        ratio = _checks.positive_scalar(mode_ratio, "mode_ratio")
        if not 1.0 / MAX_MODE_RATIO <= ratio <= MAX_MODE_RATIO:
            raise ValueError(f"mode_ratio must be from {1 / MAX_MODE_RATIO:g} to {MAX_MODE_RATIO:g} (beyond, the "
                             f"coupled model is numerically singular), got {ratio:g}")
        root = math.sqrt(ratio)
        return cls(kv=base.kv, ka_common=base.ka / root, ka_differential=base.ka * root,
                   turn_ratio=base.turn_ratio, ks=ks)

    @property
    def mode_ratio(self) -> float:
        """ka_differential / ka_common: above 1 the wheel is harder to spin up than to steer."""
        return self.ka_differential / self.ka_common

    @property
    def acceleration_matrix(self) -> np.ndarray:
        """M in V = K_v v + M v_dot (motor coordinates), V per (rad/s^2)."""
        a, b = self.ka_common, self.ka_differential
        return np.array([[a + b, a - b], [a - b, a + b]]) / 2

    def paper_constants(self) -> ModuleConstants:
        """The paper's uncoupled model closest to this one.

        Returns
        -------
        ModuleConstants
            One K_a for both modes, equal to ka_common (the mode that steers).
        """
        return ModuleConstants(kv=self.kv, ka=self.ka_common, turn_ratio=self.turn_ratio)


def coupled_plant_model(constants: CoupledConstants | None = None) -> control.StateSpace:
    """The linear part of the coupled model: x = [v_top, v_bottom, theta], u = [V_top, V_bottom].

    v_dot = M^-1 (V - K_v v) and theta_dot = turn_ratio (v_top + v_bottom) / 2 (eq. 12); K_s is
    left out (it is not linear; ``FrictionPlant`` adds it). Still a 3-state, 2-input, 3-output
    model with C = I, D = 0, so every WPILib tool takes it as a LinearSystem_3_2_3.

    Parameters
    ----------
    constants : CoupledConstants, optional
        The module's constants; ``CoupledConstants()`` when None (the paper's model).

    Returns
    -------
    control.StateSpace
        The continuous plant, named like ``plant_model``'s.

    Raises
    ------
    TypeError
        If constants is not a CoupledConstants.
    """
    constants = CoupledConstants() if constants is None else constants
    if not isinstance(constants, CoupledConstants):
        raise TypeError(f"constants must be a CoupledConstants, got {type(constants).__name__}")
    M_inv = np.linalg.inv(constants.acceleration_matrix)
    A = np.zeros((3, 3))
    A[:2, :2] = -constants.kv * M_inv
    A[2, :2] = constants.turn_ratio / 2  # eq. 15
    B = np.vstack([M_inv, np.zeros((1, 2))])
    return control.ss(A, B, np.eye(3), np.zeros((3, 2)), states=list(STATE_NAMES),
                      inputs=list(INPUT_NAMES), outputs=list(STATE_NAMES), name="coupled_module")


class FrictionPlant:
    """The true plant of a simulation: the coupled linear model plus K_s per motor.

    ``simulate(..., true_plant=FrictionPlant(constants))`` steps it with ``sampled(dt).step``.

    Limitation: K_s acts per motor. While the wheel spins the two motors turn opposite ways, so
    their friction is purely differential and steering (the common mode) sees none; a real
    wheel's scrub on the floor, which resists steering, is not modelled (notebook 10).

    Parameters
    ----------
    constants : CoupledConstants
        The true module's constants, ks included.
    ks_feedforward : float
        Friction compensation below the loop, V per motor (default 0): it adds ks_feedforward
        volts in the direction the motor turns (the direction it is commanded, while it is at
        rest), clipped to +-max_voltage. The loop neither sees nor models it, so its Kalman
        filter still predicts with the loop's own input. (A TalonFX's kS is not this: Phoenix 6
        applies it only in its own closed-loop modes, not to a plain voltage request.)
    max_voltage : float
        The clip on the compensated voltage, V.

    Raises
    ------
    TypeError
        If constants is not a CoupledConstants.
    ValueError
        If ks_feedforward is negative or max_voltage is not positive.
    """

    def __init__(self, constants: CoupledConstants, ks_feedforward: float = 0.0,
                 max_voltage: float = 12.0) -> None:
        if not isinstance(constants, CoupledConstants):
            raise TypeError(f"constants must be a CoupledConstants, got {type(constants).__name__}")
        ks_feedforward = _checks.finite_scalar(ks_feedforward, "ks_feedforward")
        if ks_feedforward < 0.0:
            raise ValueError(f"ks_feedforward must be zero or positive (volts), got {ks_feedforward}")
        self.ks_feedforward = ks_feedforward
        self.max_voltage = _checks.positive_scalar(max_voltage, "max_voltage")
        self.constants = constants
        self.linear = coupled_plant_model(constants)
        self.nstates, self.ninputs, self.noutputs = 3, 2, 3
        self.C, self.D = np.eye(3), np.zeros((3, 2))

    def sampled(self, dt: float) -> SampledFrictionPlant:
        """The plant stepped one loop period at a time.

        Parameters
        ----------
        dt : float
            The loop period, s.

        Returns
        -------
        SampledFrictionPlant
            Its ``step(x, u)`` gives the state dt later.
        """
        return SampledFrictionPlant(self, dt)

    def __repr__(self) -> str:
        c = self.constants
        return (f"FrictionPlant(kv={c.kv}, ka_common={c.ka_common}, ka_differential={c.ka_differential}, "
                f"turn_ratio={c.turn_ratio}, ks={c.ks}), ks_feedforward={self.ks_feedforward}")


class SampledFrictionPlant:
    """One loop period of the friction plant, for states held as columns (3,) or (3, trials).

    Discretization: the linear part by the zero-order hold, x_next = A_d x + B_d (u - f), with
    the friction voltage f (one per motor) held over the sample next to u. f is chosen
    implicitly, against each motor's motion at the END of the sample (Coulomb friction, as in
    time-stepping rigid-body simulators):
    - a motor that ends the sample moving gets f = K_s sign(v_next);
    - a motor that ends it at exactly 0 gets whatever |f| <= K_s holds it there: a motor at rest
      breaks away only when the rest of the input beats K_s, and a coasting motor that friction
      would reverse within the sample stops at 0 instead: friction never pushes. So there is
      no chattering through zero, however coarse dt is.
    With the two motors coupled, that is a box-constrained problem in f (the 2x2 B_d block is
    symmetric positive definite, so it has one solution); it is solved exactly by trying the
    nine combinations of (+K_s, -K_s, held at 0) per motor.

    Parameters
    ----------
    plant : FrictionPlant
        The continuous friction plant.
    dt : float
        The loop period, s.

    Raises
    ------
    TypeError
        If plant is not a FrictionPlant.
    ValueError
        If dt is not positive.
    """

    _CASES = [(a, b) for a in (1.0, -1.0, 0.0) for b in (1.0, -1.0, 0.0)]  # +ks, -ks, held at 0

    def __init__(self, plant: FrictionPlant, dt: float) -> None:
        if not isinstance(plant, FrictionPlant):
            raise TypeError(f"plant must be a FrictionPlant, got {type(plant).__name__}")
        self.dt = _checks.positive_scalar(dt, "dt")
        sampled = discretize(plant.linear, self.dt)
        self.A_d, self.B_d = np.asarray(sampled.A, float), np.asarray(sampled.B, float)
        self.ks = plant.constants.ks
        # Per case, the held motors, the moving ones and the inverse of the held block of B_d
        # (computed once: a friction step is in the inner loop of every simulation).
        self._solves = []
        for case in self._CASES:
            held = [i for i in range(2) if case[i] == 0.0]
            moving = [i for i in range(2) if case[i] != 0.0]
            self._solves.append((held, moving, np.linalg.inv(self.B_d[np.ix_(held, held)])) if held else None)
        # Per case, what _friction uses at every step, built once: the friction voltages of the case
        # as a column and the coupling block B_d[held, moving] (None without held or moving motors).
        self._case_columns = [np.array(case, float)[:, None] * self.ks for case in self._CASES]
        self._couplings = [self.B_d[:2][np.ix_(solve[0], solve[1])] if solve is not None and solve[1] else None
                           for solve in self._solves]
        # The nine cases at once (_friction): the sign of each moving motor's friction (0 where held)
        # and the scalars of the one-held-motor cases.
        self._signs = np.array(self._CASES)[:, :, None]  # (9, 2, 1)
        self._case_volts = self._signs * self.ks  # V, each case's +-ks per moving motor (0 where held)
        self._one_held = [(index, solve[0][0], solve[1][0], float(solve[2][0, 0]), float(coupling[0, 0]))
                          for index, (solve, coupling) in enumerate(zip(self._solves, self._couplings))
                          if solve is not None and len(solve[0]) == 1]  # (case, held, moving, 1/B_hh, B_hm)
        # Per one-held case, the held motor's row, 1/B_hh and what the moving motor's +-ks pushes on it,
        # B_hm * (+-ks), V: the product _friction formed at every step (the same float: one multiplication).
        pushes = [(index, held, inverse, coupling * (self._CASES[index][moving] * self.ks))
                  for index, held, moving, inverse, coupling in self._one_held]
        # As arrays, so that _friction solves the four cases in one expression (the same products, elementwise).
        self._one_held_cases, self._one_held_motors = (np.array([entry[i] for entry in pushes]) for i in (0, 1))
        self._one_held_inverses, self._one_held_pushes = (np.array([[entry[i]] for entry in pushes]) for i in (2, 3))
        self._both_held = next(index for index, solve in enumerate(self._solves)
                               if solve is not None and len(solve[0]) == 2)
        # One trial (_friction_one), the cases in _CASES order as Python floats: per case its kind, the signs and
        # what it needs. The product B_d[:2] @ f of a case whose motors both move is a constant, computed here
        # with the reference's shapes ((2, 2) @ (2, 1), tests/test_coupled.py); a case with a held motor keeps
        # its matmul at every step (numpy's BLAS fuses a multiply-add there: Python's a*b + c*d differs in the
        # last bit about one time in three, measured), so the chosen voltages are the batched solve's bit for bit.
        one_held = {entry[0]: entry[1:] for entry in self._one_held}
        self._one_trial = []
        for index, case in enumerate(self._CASES):
            if index == self._both_held:
                self._one_trial.append(("both held", case, None))
            elif index in one_held:
                self._one_trial.append(("one held", case, one_held[index]))
            else:
                pushed = (self.B_d[:2] @ self._case_columns[index])[:, 0].tolist()
                self._one_trial.append(("moving", case, (case[0] * self.ks, case[1] * self.ks, *pushed)))
        self.ks_feedforward, self.max_voltage = plant.ks_feedforward, plant.max_voltage

    @staticmethod
    def _checked(x, u):
        """x (3,) or (3, trials) and u (2,) or (2, trials), finite and at most MAX_MAGNITUDE; u
        shaped like x's columns (a (2,) u is shared by every trial)."""
        if type(x) is np.ndarray and type(u) is np.ndarray and x.dtype == np.float64 and u.dtype == np.float64:
            # simulate's cases, every step: float vectors (one trial) or columns already. One test of both
            # (False for NaN); anything it does not pass goes through the full checks below, for their messages.
            bound = _checks.MAX_MAGNITUDE
            if x.shape == (3,) and u.shape == (2,):
                if all(-bound <= v <= bound for v in x.tolist() + u.tolist()):
                    return x, u
            elif x.ndim == 2 and x.shape[0] == 3 and x.shape[1] >= 1 and u.shape == (2, x.shape[1]):
                with np.errstate(invalid="ignore"):
                    if max(np.abs(x).max(), np.abs(u).max()) <= bound:
                        return x, u
        x = _checks.batch(x, "x", 3)
        u = _checks.batch(u, "u", 2, _checks.columns_of(x))
        return x, np.broadcast_to(_checks.column_like(u, x), (2,) + x.shape[1:]).copy()

    def compensated(self, x: ArrayLike, u: ArrayLike) -> np.ndarray:
        """The voltage the motors get: u plus the motor controller's ks_feedforward.

        Parameters
        ----------
        x : array_like
            The state (rad/s, rad/s, rad), shape (3,) or (3, trials).
        u : array_like
            The loop's voltage per motor, V, shape (2,) or (2, trials) (a (2,) u is shared by every trial).

        Returns
        -------
        numpy.ndarray
            The motors' voltages, V, shaped like u's columns.
        """
        return self._compensated(*self._checked(x, u))

    def _compensated(self, x, u) -> np.ndarray:
        if self.ks_feedforward == 0.0:
            return u
        v = x[:2]
        direction = np.where(v != 0.0, np.sign(v), np.sign(u))
        return np.clip(u + self.ks_feedforward * direction, -self.max_voltage, self.max_voltage)

    def friction(self, x: ArrayLike, u: ArrayLike) -> np.ndarray:
        """The friction voltage per motor held over the next sample.

        Parameters
        ----------
        x : array_like
            The state (rad/s, rad/s, rad), shape (3,) or (3, trials).
        u : array_like
            The loop's voltage per motor, V, shape (2,) or (2, trials) (a (2,) u is shared by every trial).

        Returns
        -------
        numpy.ndarray
            The friction voltage, V, each within +-ks, shaped like u's columns.
        """
        return self._friction(*self._checked(x, u))

    def _friction(self, x, u) -> np.ndarray:
        """The nine cases of the class docstring solved for every trial at once, the first that holds
        (in ``_CASES`` order) taken per trial. Each case's friction is computed with the same
        operations, in the same order, as one case at a time would (tests/test_coupled.py keeps that
        form as the reference), so the chosen voltages are the same to the last bit."""
        w = self.A_d[:2] @ x + self.B_d[:2] @ u  # the motor speeds at the end without friction
        if self.ks == 0.0:
            return np.zeros_like(u)
        if w.size == 2:  # one trial: the cases one at a time, stopping at the first that holds
            return np.array(self._friction_one(w)).reshape(w.shape)
        Bv, ks = self.B_d[:2], self.ks
        shape = w.shape
        w = w.reshape(2, -1)  # (2, trials)
        tol = 1e-12 * (1.0 + np.abs(w).max())
        f = np.empty((9,) + w.shape)  # V, each case's friction per motor and trial
        f[...] = self._case_volts
        held = self._one_held_motors  # v_next = 0 for the held motor of each one-held case
        f[self._one_held_cases, held] = self._one_held_inverses * (w[held] - self._one_held_pushes)
        _, _, both = self._solves[self._both_held]
        f[self._both_held] = both @ w  # both held at rest
        v_next = w - Bv @ f  # (9, 2, trials)
        # Held: within the box; moving: still moving the way friction opposes. Both tests on every entry, no
        # np.where (a third of the solve's time, measured): a held motor's sign is 0, so its motion test passes
        # (0 >= -tol), and a moving motor's |f| is ks, so its box test passes.
        ok = (self._signs * v_next >= -tol) & (np.abs(f) <= ks + tol)
        ok = ok[:, 0] & ok[:, 1]  # (9, trials)
        first = ok.argmax(axis=0)  # the first case that holds, per trial
        columns = np.arange(w.shape[1])
        if not ok[first, columns].all():  # cannot happen for a positive definite B_d block
            raise RuntimeError("friction step: no consistent friction voltage (please report)")
        chosen = f[first, :, columns].T
        return np.minimum(np.maximum(chosen, -ks), ks).reshape(shape)  # np.clip's values, without its wrapper

    def _friction_one(self, w) -> tuple[float, float]:
        """``_friction`` for one trial, from the frictionless end speeds w (2 values): the cases tried in
        ``_CASES`` order with the batched solve's operations (Python floats where it multiplies or adds one
        pair of numbers, the same numpy matmuls where it sums products), the first that holds taken. A moving
        module stops at the first or second case: its step is about 5 times faster than with the nine-case
        arrays, one at rest (all nine tried) about 2 times (measured, one trial)."""
        w0, w1 = w.ravel().tolist()
        ks = self.ks
        tol = 1e-12 * (1.0 + max(abs(w0), abs(w1)))
        Bv = self.B_d[:2]
        for kind, case, data in self._one_trial:
            if kind == "moving":  # both moving: v_next = w - B_d f with f = (+-ks, +-ks), B_d f precomputed
                f0, f1, pushed0, pushed1 = data
                if case[0] * (w0 - pushed0) >= -tol and case[1] * (w1 - pushed1) >= -tol:
                    return f0, f1
            elif kind == "one held":  # the held motor's v_next = 0 fixes its friction; the other moves
                held, moving, inverse, coupling = data
                f = [0.0, 0.0]
                f[moving] = case[moving] * ks
                f[held] = inverse * ((w0, w1)[held] - coupling * f[moving])
                if abs(f[held]) <= ks + tol:  # within the box (tested first: the matmul only when it is)
                    v_moving = (w0, w1)[moving] - (Bv @ np.array(f)[:, None])[moving, 0]
                    if case[moving] * v_moving >= -tol:
                        return tuple(min(max(v, -ks), ks) for v in f)  # np.clip's values
            else:  # both held at rest: no motor moves, only the box to test
                f0, f1 = (self._solves[self._both_held][2] @ np.array([[w0], [w1]]))[:, 0].tolist()
                if abs(f0) <= ks + tol and abs(f1) <= ks + tol:
                    return min(max(f0, -ks), ks), min(max(f1, -ks), ks)
        raise RuntimeError("friction step: no consistent friction voltage (please report)")

    def step(self, x: ArrayLike, u: ArrayLike) -> np.ndarray:
        """The state one dt later, from x under u.

        Parameters
        ----------
        x : array_like
            The state (rad/s, rad/s, rad), shape (3,) or (3, trials).
        u : array_like
            The loop's voltage per motor, V, shape (2,) or (2, trials) (a (2,) u is shared by every trial).

        Returns
        -------
        numpy.ndarray
            The next state, shaped like x.
        """
        x, u = self._checked(x, u)
        u = self._compensated(x, u)
        if self.ks == 0.0:
            return self.A_d @ x + self.B_d @ u
        limit = self.ks * (1 - 1e-12)  # strictly inside the box: held at rest
        if x.shape == (3,):  # one trial (simulate's vectors): _friction's products, its floats kept for the test
            f0, f1 = self._friction_one(self.A_d[:2] @ x + self.B_d[:2] @ u)
            x_next = self.A_d @ x + self.B_d @ (u - np.array((f0, f1)))
            if abs(f0) < limit:
                x_next[0] = 0.0
            if abs(f1) < limit:
                x_next[1] = 0.0
            return x_next
        f = self._friction(x, u)
        x_next = self.A_d @ x + self.B_d @ (u - f)
        x_next[:2] = np.where(np.abs(f) < limit, 0.0, x_next[:2])
        return x_next
