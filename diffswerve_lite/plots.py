"""The plotting vocabulary every notebook uses: labelled axes with units, one look."""

from __future__ import annotations

from collections.abc import Sequence

import control
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from . import _checks
from .model import INPUT_NAMES, STATE_NAMES
from .simulation import SimulationResult

STATE_LABELS = ("v_top [rad/s]", "v_bottom [rad/s]", "θ [rad]")
INPUT_LABELS = ("V_top [V]", "V_bottom [V]")
# Okabe and Ito's palette (2008), told apart by readers with any common colour-vision deficiency:
# the true state in blue and wide, the estimate in vermillion and thin, so they differ in colour,
# lightness and width (and in grey print).
OKABE_ITO = {"orange": "#E69F00", "sky blue": "#56B4E9", "bluish green": "#009E73", "yellow": "#F0E442",
             "blue": "#0072B2", "vermillion": "#D55E00", "reddish purple": "#CC79A7"}
TRUE_STYLE = {"color": OKABE_ITO["blue"], "lw": 2.0}
ESTIMATE_STYLE = {"color": OKABE_ITO["vermillion"], "lw": 1.0}
STYLE = {"figure.figsize": (8.0, 5.0), "figure.dpi": 80, "axes.grid": True, "grid.alpha": 0.3,
         "axes.spines.top": False, "axes.spines.right": False, "legend.fontsize": "small",
         "figure.constrained_layout.use": True}


def use_style() -> None:
    """Apply the notebooks' plot style (fixed size, so the figure text nbval sees is stable).

    In a notebook with the inline backend, figures are also sent at twice their pixels and shown
    at their size ("retina"), so they stay sharp on HiDPI screens.
    """
    plt.rcParams.update(STYLE)
    if "inline" in plt.get_backend():
        from matplotlib_inline.backend_inline import set_matplotlib_formats
        set_matplotlib_formats("retina")


def _trial(array, trial):
    return array[trial] if array.ndim == 3 else array


def _check_result(result, trial):
    """A SimulationResult and one of its trials (0 for a one-trial run), checked before any figure."""
    if not isinstance(result, SimulationResult):
        raise TypeError(f"result must be a SimulationResult (from simulate), got {type(result).__name__}")
    trials = result.x.shape[0] if result.x.ndim == 3 else 1
    return _checks.count(trial, "trial", 0, f"an integer from 0 to {trials - 1} (the run's trials)", trials - 1)


def _check_response(response, name: str, field: str, ndim: int):
    values = getattr(response, field, None)
    if not isinstance(response, control.TimeResponseData) or np.ndim(values) != ndim:
        raise TypeError(f"{name} must be the TimeResponseData of {'step_response' if ndim == 3 else 'forced_response'}"
                        f", got {type(response).__name__}")


def plot_step_response(response: control.TimeResponseData, voltage: float = 1.0) -> Figure:
    """Fig. 1: each output (rows) for a ``voltage`` step on each input (columns).

    Parameters
    ----------
    response : control.TimeResponseData
        The unit step response of ``step_response``.
    voltage : float
        The step's size, V (the plant is linear: the response is scaled).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    TypeError
        If response is not a step response.
    """
    _check_response(response, "response", "outputs", 3)
    voltage = _checks.finite_scalar(voltage, "voltage")
    fig, axes = plt.subplots(3, 2, sharex=True, figsize=(8.0, 6.0))
    for j, name in enumerate(INPUT_NAMES):
        axes[0, j].set_title(f"{voltage:g} V step on {name}")
        for i, label in enumerate(STATE_LABELS):
            axes[i, j].plot(response.time, voltage * response.outputs[i, j])
            axes[i, 0].set_ylabel(label)
        axes[-1, j].set_xlabel("time [s]")
    return fig


def plot_forced_response(response: control.TimeResponseData) -> Figure:
    """Fig. 2: motor speeds, module angle and the input schedule against time.

    Parameters
    ----------
    response : control.TimeResponseData
        The response of ``forced_response``.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    TypeError
        If response is not a forced response.
    """
    _check_response(response, "response", "states", 2)
    fig, (ax_v, ax_theta, ax_u) = plt.subplots(3, 1, sharex=True, figsize=(8.0, 6.0))
    for i in range(2):
        ax_v.plot(response.time, response.states[i], label=STATE_NAMES[i])
        ax_u.step(response.time, response.inputs[i], where="post", label=INPUT_NAMES[i])
    ax_theta.plot(response.time, response.states[2], color="C2")
    ax_v.set_ylabel("motor speed [rad/s]")
    ax_theta.set_ylabel("θ [rad]")
    ax_u.set_ylabel("voltage [V]")
    ax_u.set_xlabel("time [s]")
    ax_v.legend(loc="upper right")
    ax_u.legend(loc="upper right")
    return fig


def plot_states(result: SimulationResult, trial: int = 0, axes: Sequence[Axes] | None = None) -> Figure:
    """Each state: the true value, the Kalman estimate and the reference, against time.

    Parameters
    ----------
    result : SimulationResult
        A run of ``simulate``.
    trial : int
        Which trial of a batch run to draw (0 for a one-trial run).
    axes : sequence of matplotlib.axes.Axes, optional
        Three axes to draw in; a new figure when None.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    TypeError
        If result is not a SimulationResult or axes is not None or 3 Axes.
    ValueError
        If trial is not one of the run's trials.
    """
    trial = _check_result(result, trial)
    if axes is not None and (not isinstance(axes, (list, tuple, np.ndarray)) or len(axes) != 3
                             or not all(isinstance(ax, Axes) for ax in axes)):
        raise TypeError(f"axes must be None or 3 matplotlib Axes, got {type(axes).__name__}")
    if axes is None:
        _, axes = plt.subplots(3, 1, sharex=True, figsize=(8.0, 6.0))
    x, xhat = _trial(result.x, trial), _trial(result.xhat, trial)
    # r[k] is the reference for the next sample: draw it where the state should meet it.
    dt = result.t[1] - result.t[0] if len(result.t) > 1 else 0.0
    for i, ax in enumerate(axes):
        ax.plot(result.t + dt, result.r[:, i], "k--", lw=1, label="reference")
        ax.plot(result.t, x[:, i], label="true state", **TRUE_STYLE)
        ax.plot(result.t, xhat[:, i], label="estimate", **ESTIMATE_STYLE)
        ax.set_ylabel(STATE_LABELS[i])
    axes[0].legend(loc="best")
    axes[-1].set_xlabel("time [s]")
    return axes[0].figure


def plot_inputs(result: SimulationResult, max_voltage: float = 12.0, trial: int = 0,
                ax: Axes | None = None) -> Figure:
    """Both motor voltages with the ±max_voltage limits.

    Parameters
    ----------
    result : SimulationResult
        A run of ``simulate``.
    max_voltage : float
        The limit drawn, V.
    trial : int
        Which trial of a batch run to draw (0 for a one-trial run).
    ax : matplotlib.axes.Axes, optional
        The axes to draw in; a new figure when None.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    TypeError
        If result is not a SimulationResult or ax is not None or an Axes.
    ValueError
        If max_voltage is not positive or trial is not one of the run's trials.
    """
    trial = _check_result(result, trial)
    max_voltage = _checks.positive_scalar(max_voltage, "max_voltage")
    if ax is not None and not isinstance(ax, Axes):
        raise TypeError(f"ax must be None or a matplotlib Axes, got {type(ax).__name__}")
    if ax is None:
        _, ax = plt.subplots(figsize=(8.0, 3.0))
    u = _trial(result.u, trial)
    for i, label in enumerate(INPUT_LABELS):
        ax.step(result.t, u[:, i], where="post", label=label)
    for limit in (max_voltage, -max_voltage):
        ax.axhline(limit, color="r", ls=":", lw=1)
    ax.set_ylim(-1.15 * max_voltage, 1.15 * max_voltage)
    ax.set_ylabel("voltage [V]")
    ax.set_xlabel("time [s]")
    ax.legend(loc="best")
    return ax.figure


def plot_closed_loop(result: SimulationResult, max_voltage: float = 12.0, trial: int = 0) -> Figure:
    """States (with reference and estimate) above the voltages, sharing the time axis.

    Parameters
    ----------
    result : SimulationResult
        A run of ``simulate``.
    max_voltage : float
        The voltage limit drawn, V.
    trial : int
        Which trial of a batch run to draw (0 for a one-trial run).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    TypeError
        If result is not a SimulationResult.
    ValueError
        If max_voltage is not positive or trial is not one of the run's trials.
    """
    trial = _check_result(result, trial)
    max_voltage = _checks.positive_scalar(max_voltage, "max_voltage")
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(8.0, 8.0),
                             gridspec_kw={"height_ratios": [1, 1, 1, 0.8]})
    plot_states(result, trial, axes=axes[:3])
    axes[2].set_xlabel("")
    plot_inputs(result, max_voltage, trial, ax=axes[3])
    return fig

