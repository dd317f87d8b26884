"""Sliders for the notebooks (ipywidgets): tune, release, see the figure and numbers redrawn.

Each explorer keeps one matplotlib Figure and only moves its lines when a slider is released
(``continuous_update=False``), then sends the PNG to an Image widget. ``Explorer.update`` is
the whole callback, from slider values to new picture and text; the latency benchmark
(python -m diffswerve_lite.bench widgets) times exactly that.
"""

from __future__ import annotations

import io
import math

import control
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .design import Design
from .lqr import LQR
from .model import plant_model
from .plots import INPUT_LABELS, STATE_LABELS
from .printing import fmt
from .simulation import rmse, simulate

TURN = math.pi / 2  # rad, the 90 degree turn every explorer shows
DT = 0.02  # s


class Explorer:
    """One figure, some sliders, a text panel. ``draw(fig)`` lays out the axes once and
    returns ``redraw(**values) -> str``, which moves the lines and returns the numbers."""

    def __init__(self, draw, sliders: dict, figsize=(8.0, 4.5)):
        self.figure = Figure(figsize=figsize, dpi=80, layout="constrained")
        FigureCanvasAgg(self.figure)
        self.redraw = draw(self.figure)
        self.defaults = {name: spec[1] for name, spec in sliders.items()}
        self.sliders = sliders
        self.png, self.text = b"", ""
        self.update(**self.defaults)
        self.figure.set_layout_engine("none")  # laid out once: later redraws skip the solver

    def update(self, **values) -> None:
        self.text = self.redraw(**values)
        for ax in self.figure.axes:
            ax.relim()
            ax.autoscale_view()
        buffer = io.BytesIO()
        self.figure.savefig(buffer, format="png")
        self.png = buffer.getvalue()

    def widget(self):
        import ipywidgets as widgets
        controls = {name: cls(value=value, min=lo, max=hi, step=step, description=name,
                              continuous_update=False, readout_format=readout,
                              style={"description_width": "initial"})
                    for name, (cls, value, lo, hi, step, readout) in self.sliders.items()}
        image = widgets.Image(value=self.png, format="png")
        text = widgets.HTML(f"<pre>{self.text}</pre>")

        def changed(_):
            self.update(**{name: c.value for name, c in controls.items()})
            image.value, text.value = self.png, f"<pre>{self.text}</pre>"

        for control_ in controls.values():
            control_.observe(changed, names="value")
        return widgets.VBox([widgets.HBox(list(controls.values())), image, text])


def _lqr_figure(fig):
    plant = plant_model()
    ax_theta, ax_u = fig.subplots(2, 1, sharex=True)
    theta_line, = ax_theta.plot([], [])
    ax_theta.axhline(TURN, color="k", ls="--", lw=1)
    u_line, = ax_u.plot([], [], label="V_top = V_bottom")
    ax_theta.set_ylabel(STATE_LABELS[2])
    ax_u.set_ylabel("voltage [V]")
    ax_u.set_xlabel("time [s]")
    ax_u.legend(loc="upper right")

    def redraw(velocity_tolerance, theta_tolerance, dt):
        lqr = LQR(plant, (velocity_tolerance, velocity_tolerance, theta_tolerance), (12.0, 12.0), dt)
        t = np.arange(int(round(3.0 / dt)) + 1) * dt
        r = np.array([[0.0], [0.0], [TURN]])
        closed = control.ss(lqr.A_d - lqr.B_d @ lqr.K, lqr.B_d @ lqr.K, np.eye(3), 0, dt)
        x = control.forced_response(closed, t, np.tile(r, (1, t.size))).states
        u = lqr.K @ (r - x)
        theta_line.set_data(t, x[2])
        u_line.set_data(t, u[0])
        ax_theta.set_title(f"LQR alone, x_max = [{velocity_tolerance:.3g}, {velocity_tolerance:.3g}, "
                           f"{theta_tolerance:.3g}], dt = {dt:g} s")
        return ("K =\n" + fmt(lqr.K, 4) +
                "\nclosed-loop |z|   : " + fmt(np.sort(np.abs(lqr.closed_loop_eigenvalues))[::-1], 4) +
                "\ntime constants [s]: " + fmt(np.sort(lqr.time_constants)[::-1], 4) +
                f"\npeak |u| = {fmt(np.abs(u).max(), 2)} V, theta at 3 s = {fmt(x[2, -1], 3)} rad")
    return redraw


def _kalman_figure(fig):
    plant = plant_model()
    axes = fig.subplots(2, 1, sharex=True)
    lines = []
    for ax, i in zip(axes, (0, 2)):
        lines.append((ax.plot([], [], ".", ms=3, alpha=0.5, label="measurement")[0],
                      ax.plot([], [], label="estimate")[0], ax.plot([], [], "k--", lw=1, label="true")[0]))
        ax.set_ylabel(STATE_LABELS[i])
    axes[0].legend(loc="upper right")
    axes[1].set_xlabel("time [s]")

    def redraw(state_std, meas_std, seed):
        references = np.tile([0.0, 0.0, TURN], (150, 1))
        run = simulate(plant, references, Design(dt=DT, state_std=(state_std,) * 3, meas_std=(meas_std,) * 3),
                       seed=seed)
        for (measured, estimated, true), i in zip(lines, (0, 2)):
            measured.set_data(run.t, run.y[:, i])
            estimated.set_data(run.t, run.xhat[:, i])
            true.set_data(run.t, run.x[:, i])
        return ("RMSE of the measurement: " + fmt(rmse(run.y, run.x), 5) +
                "\nRMSE of the estimate   : " + fmt(rmse(run.xhat, run.x), 5))
    return redraw


def _loop_figure(fig):
    plant = plant_model()
    t = np.arange(300) * DT
    references = np.zeros((t.size, 3))
    references[t >= 0.2, :2] = [300.0, -300.0]
    references[t >= 1.0, 2] = TURN
    ax_w, ax_theta, ax_u = fig.subplots(3, 1, sharex=True)
    ax_w.plot(t + DT, (references[:, 0] - references[:, 1]) / 2, "k--", lw=1)
    ax_theta.plot(t + DT, references[:, 2], "k--", lw=1)
    wheel, = ax_w.plot([], [])
    theta, = ax_theta.plot([], [])
    u_lines = [ax_u.step([], [], where="post", label=label)[0] for label in INPUT_LABELS]
    limits = [ax_u.axhline(0.0, color="r", ls=":", lw=1) for _ in range(2)]
    ax_w.set_ylabel("wheel [rad/s]")
    ax_theta.set_ylabel(STATE_LABELS[2])
    ax_u.set_ylabel("voltage [V]")
    ax_u.set_xlabel("time [s]")
    ax_u.legend(loc="upper right")

    def redraw(meas_std, max_voltage, seed):
        run = simulate(plant, references, Design(dt=DT, meas_std=(meas_std,) * 3, max_voltage=max_voltage),
                       seed=seed)
        wheel.set_data(run.t, (run.x[:, 0] - run.x[:, 1]) / 2)
        theta.set_data(run.t, run.x[:, 2])
        for line, column in zip(u_lines, run.u.T):
            line.set_data(run.t, column)
        for line, level in zip(limits, (max_voltage, -max_voltage)):
            line.set_ydata([level, level])
        saturated = np.isclose(np.abs(run.u).max(axis=1), max_voltage)
        return (f"peak |u| = {fmt(np.abs(run.u).max(), 2)} V, steps at the limit: {int(saturated.sum())}, "
                f"wheel speed at the end: {fmt((run.x[-1, 0] - run.x[-1, 1]) / 2, 2)} rad/s (reference 300)")
    return redraw


def _log(value, lo, hi):
    import ipywidgets as widgets
    return (widgets.FloatLogSlider, value, lo, hi, 0.1, ".3g")


def lqr_explorer() -> Explorer:
    """Notebook 04: Bryson tolerances and dt -> K, poles, time constants and the LQR's turn."""
    import ipywidgets as widgets
    return Explorer(_lqr_figure, {"velocity_tolerance": _log(0.1, -2, 2), "theta_tolerance": _log(0.01, -4, 0),
                                  "dt": (widgets.FloatSlider, 0.02, 0.005, 0.05, 0.005, ".3f")})


def kalman_explorer() -> Explorer:
    """Notebook 05: state and measurement std -> estimate against measurement, both RMSEs."""
    import ipywidgets as widgets
    return Explorer(_kalman_figure, {"state_std": _log(0.1, -3, 1), "meas_std": _log(0.01, -3, 0),
                                     "seed": (widgets.IntSlider, 0, 0, 9, 1, "d")})


def loop_explorer() -> Explorer:
    """Notebook 06: sensor noise and max voltage -> the closed loop's spin-up and turn."""
    import ipywidgets as widgets
    return Explorer(_loop_figure, {"meas_std": _log(0.01, -3, 0),
                                   "max_voltage": (widgets.FloatSlider, 12.0, 2.0, 12.0, 0.5, ".1f"),
                                   "seed": (widgets.IntSlider, 1, 0, 9, 1, "d")}, figsize=(8.0, 5.5))
