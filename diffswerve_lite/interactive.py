"""Sliders for the notebooks (ipywidgets): tune, release, see the figure and numbers redrawn.

Each explorer keeps one matplotlib Figure. On a slider change (released, or one key press:
``continuous_update=False``) ``Explorer.update`` moves the lines and redraws only what changed
(matplotlib's blitting: the artists marked animated over a cached background, unless an axis
limit moved), then sends the numbers and a PNG to the page. The PNG has twice the pixels of the
size it is shown at (HiDPI screens stay sharp) and is written with fast zlib compression.

Where the time from slider to picture went, measured in the browser (``benchmarks/browser.py``), and what
each explorer does about it:
- a full redraw of the figure (tick labels, legends) costs 40-60 ms, a blit 10-20 ms. So every
  axis keeps fixed limits while the data fit (``fit_ylim``): moving a slider redraws the lines
  only, and a new noise seed does not move an axis. The figure drawn without its lines is kept
  for the last few sets of axis limits (``BACKGROUNDS``), so a slider moved back and forth
  blits; the designs of values met before are reused (04's LQR here, 05's and 06's loops in
  ``simulate``);
- OpenBLAS's second thread, once woken by one of scipy's solves (the DARE, expm), busy-waits
  through the rest of the callback and takes the core the browser needs (twice the CPU time for
  the same wall time). On 3 x 3 matrices it never helps: ``update`` runs with one BLAS thread
  (threadpoolctl) and restores the count after;
- a full garbage collection of a notebook's kernel (some 170 000 objects, mostly the libraries)
  took 70-150 ms, and one came due every few dozen slider moves. The first explorer made in a
  process collects once and then freezes what is there (``freeze_the_heap``), so later
  collections skip those objects. The price: an object that was alive then, sits in a reference
  cycle (a matplotlib figure, say) and is dropped later is never freed. Explorers made after the
  first are not frozen in;
- the numbers are sent before the picture, so the picture is the last thing the page waits for.
The benchmarks, in the clone, are ``python benchmarks/widgets.py`` (this callback) and
``python benchmarks/browser.py`` (end to end).
"""

from __future__ import annotations

import functools
import gc
import math
import struct
import zlib
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from numpy.typing import ArrayLike
from threadpoolctl import ThreadpoolController

from . import _checks
from .design import Design
from .lqr import LQR
from .model import plant_model
from .plots import ESTIMATE_STYLE, INPUT_LABELS, STATE_LABELS, TRUE_STYLE
from .printing import fmt
from .simulation import rmse, simulate

if TYPE_CHECKING:  # for the annotations only: ipywidgets loads when a widget is made
    import ipywidgets

TURN = math.pi / 2  # rad, the 90 degree turn every explorer shows
THETA_HOME = (-0.25, 2.0)  # rad, theta's axis while the turn stays inside it
WHEEL_HOME = (-50.0, 350.0)  # motor rad/s, 06's wheel axis: the spin-up to 300 rad/s
U_HOME = (-0.2, 1.0)  # V, 04's voltage axis: the paper's design asks 0.2-0.7 V for the turn
DT = 0.02  # s
MAX_VOLTAGE = 12.0  # V, the battery
CSS_DPI = 80  # px per inch the figure is shown at (the notebooks' figure.dpi)
PIXEL_RATIO = 2  # device pixels per shown pixel in the PNG
BACKGROUNDS = 4  # figures kept drawn without their lines, by axis limits: 4-5 MB each
PNG_COMPRESSION = 1  # zlib level: fastest, and a plot is mostly flat colour anyway
SLIDER_LAYOUT = {"width": "560px"}  # one slider a row: a decade spans more than 100 px
LABEL_WIDTH = "220px"  # the longest label below, at JupyterLab's 13 px font
# What each slider is called on the page: the quantity and its unit (the Python name is the
# callback's argument). Several states share one standard deviation: rad/s for the speeds, rad for θ.
LABELS = {"velocity_tolerance": "speed tolerance [rad/s]", "theta_tolerance": "angle tolerance θ [rad]",
          "dt": "loop period dt [s]", "state_std": "model noise σ [rad/s, rad]",
          "meas_std": "sensor noise σ [rad/s, rad]", "max_voltage": "battery limit [V]",
          "seed": "noise seed (run number)"}
LQR_STEP_SECONDS = 4e-5  # measured: one sample of the 04 explorer's run (LQR, desaturate, model step)


class Explorer:
    """One figure, some sliders, a text panel.

    ``draw(fig)`` lays out the axes once and returns ``redraw(**values) -> str``, which moves the
    lines, sets the y limits of every axis whose data move (``fit_ylim``) and returns the numbers.
    Artists that ``redraw`` changes are marked ``set_animated(True)`` by ``draw``.

    Parameters
    ----------
    draw : callable
        ``draw(fig)`` -> ``redraw``, as above.
    sliders : dict
        {name: (ipywidgets slider class, default, min, max, step, readout format)}; each name
        is one of ``redraw``'s keywords.
    figsize : tuple of float
        The figure's (width, height), inches.
    layout_at : dict, optional
        Slider values with the widest tick labels, to lay the figure out at once (else the
        defaults).
    """

    def __init__(self, draw: Callable[[Figure], Callable[..., str]], sliders: dict[str, tuple],
                 figsize: tuple[float, float] = (9.0, 4.5), layout_at: dict[str, float] | None = None) -> None:
        self.figure = Figure(figsize=figsize, dpi=CSS_DPI * PIXEL_RATIO, layout="constrained")
        self.canvas = FigureCanvasAgg(self.figure)
        self.blas = ThreadpoolController()
        self.redraw = draw(self.figure)
        self.animated = self.figure.findobj(lambda artist: artist.get_animated())
        self.defaults = {name: spec[1] for name, spec in sliders.items()}
        self.sliders = sliders
        self.png, self.text = b"", ""
        self.full_draws = 0  # updates that redrew the whole figure, not only the lines
        # Everything but the animated artists depends on the axis limits only: the figure drawn
        # without them, by limits (a slider moved back and forth redraws the lines only).
        self._backgrounds: dict[tuple, object] = {}
        # Laid out once, at the slider values with the widest tick labels (``layout_at``, else the
        # defaults), so that no later label grows past the figure's edge; later redraws skip the solver.
        self.update(**{**self.defaults, **(layout_at or {})})
        self.figure.set_layout_engine("none")
        if layout_at:
            self.update(**self.defaults)
        freeze_the_heap()

    @property
    def shown_size(self) -> tuple[int, int]:
        """(width, height) in CSS px the figure is shown at: half its PNG's pixels."""
        width, height = self.figure.get_size_inches() * CSS_DPI
        return int(round(width)), int(round(height))

    def update(self, **values: float) -> None:
        """Redraw for new slider values: the lines (blitted while no axis limit moves), text and PNG.

        Parameters
        ----------
        **values : float
            One value per slider, by name (``redraw``'s keywords).
        """
        with self.blas.limit(limits=1, user_api="blas"):  # see the module docstring
            self.text = self.redraw(**values)  # sets every axis' limits (fit_ylim)
            limits = tuple((ax.get_xlim(), ax.get_ylim()) for ax in self.figure.axes)
            background = self._backgrounds.pop(limits, None)
            if background is None:  # ticks move to limits not drawn yet: a full draw, then cache what stays
                self.canvas.draw()  # draws everything but the animated artists
                background = self.canvas.copy_from_bbox(self.figure.bbox)
                self.full_draws += 1
                while len(self._backgrounds) >= BACKGROUNDS - 1:
                    self._backgrounds.pop(next(iter(self._backgrounds)))  # the least recently used
            else:
                self.canvas.restore_region(background)
            self._backgrounds[limits] = background  # the most recently used last
            for artist in self.animated:
                if artist.get_visible():
                    self.figure.draw_artist(artist)
            self.png = png_bytes(np.asarray(self.canvas.buffer_rgba()))

    def widget(self) -> ipywidgets.VBox:
        """The sliders, the figure's PNG and the numbers, as an ipywidgets box for a notebook cell.

        Returns
        -------
        ipywidgets.VBox
            The sliders, then the image, then the text; a released slider calls ``update``.
        """
        import ipywidgets as widgets
        controls = {name: cls(value=value, min=lo, max=hi, step=step, description=LABELS.get(name, name),
                              continuous_update=False, readout_format=readout,
                              style={"description_width": LABEL_WIDTH}, layout=SLIDER_LAYOUT)
                    for name, (cls, value, lo, hi, step, readout) in self.sliders.items()}
        width, height = self.shown_size
        image = widgets.Image(value=self.png, format="png",
                              layout={"width": f"{width}px", "height": f"{height}px"})
        text = widgets.HTML(f"<pre>{self.text}</pre>")

        def changed(_):
            self.update(**{name: as_shown(c.value, self.sliders[name][5]) for name, c in controls.items()})
            text.value = f"<pre>{self.text}</pre>"
            image.value = self.png  # last: the page waits for the picture

        for control_ in controls.values():
            control_.observe(changed, names="value")
        return widgets.VBox([*controls.values(), image, text])


def as_shown(value: float, readout_format: str) -> float:
    """The slider's value as its readout shows it: the value the figure uses.

    So a log slider's 2.24 is 2.24 and not 10**0.35 = 2.2387.

    Parameters
    ----------
    value : float or int
        The slider's value.
    readout_format : str
        Its readout's format, e.g. ".3g".

    Returns
    -------
    float or int
        The value rounded as shown, of value's type.
    """
    return type(value)(float(format(value, readout_format)))


def png_bytes(rgba: np.ndarray) -> bytes:
    """A PNG of an RGBA image, rows unfiltered, zlib level 1.

    Written here because Pillow (what matplotlib's savefig uses) always chooses a filter for
    every row, which makes encoding a 1440 x 720 figure about 3x slower than the zlib pass
    itself; on a plot, unfiltered rows compress about as well.

    Parameters
    ----------
    rgba : numpy.ndarray
        The image, uint8, shape (height, width, 4).

    Returns
    -------
    bytes
        The PNG file's bytes.
    """
    height, width, _ = rgba.shape
    rows = np.zeros((height, 1 + 4 * width), np.uint8)  # each row: filter type 0 (None), pixels
    rows[:, 1:] = rgba.reshape(height, -1)

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    header = struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)  # 8 bits, RGBA, deflate, no interlace
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
            + chunk(b"IDAT", zlib.compress(rows, PNG_COMPRESSION)) + chunk(b"IEND", b""))


@functools.cache  # once per process: see the module docstring
def freeze_the_heap() -> None:
    """Collect garbage once, then move every object alive into the collector's permanent generation.

    With ``gc.freeze``, no later full collection scans the libraries during a slider move.
    """
    gc.collect()
    gc.freeze()


def nice_ceil(value: float) -> float:
    """The smallest 1, 2 or 5 x 10^k at or above ``value``: round axis limits.

    Read from the decimal string ("2e-5"), so the result is the float nearest that number.

    Parameters
    ----------
    value : float
        Positive, at most 1e308.

    Returns
    -------
    float
        The round ceiling.

    Raises
    ------
    ValueError
        If value is not positive or above 1e308.
    """
    value = _checks.positive_scalar(value, "value")
    if value > 1e308:
        raise ValueError(f"value must be at most 1e308 (its round ceiling must be a float), got {value}")
    exponent = math.floor(math.log10(value))  # log10 may round across a power of ten: try its neighbours
    return min(c for c in (float(f"{m}e{k}") for k in range(exponent - 1, exponent + 2) for m in (1, 2, 5))
               if c >= value)


def fit_ylim(ax: Axes, home: tuple[float, float], *series: ArrayLike) -> None:
    """Keep ``ax``'s y limits at ``home`` while the data fit inside; beyond, widen to a round number.

    The side that overflows moves to a round number (``nice_ceil``) holding the data. Limits
    that stay put let ``Explorer.update`` blit (redraw the lines only) instead of redrawing the
    whole figure.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes.
    home : tuple of float
        The (low, high) limits kept while the data fit.
    *series : array_like
        One or more non-empty arrays of the data drawn.

    Raises
    ------
    TypeError
        If ax is not an Axes or home is not a (low, high) tuple.
    ValueError
        If home is not low < high, no series is given, or the limits are too close for matplotlib.
    """
    if not isinstance(ax, Axes):
        raise TypeError(f"ax must be a matplotlib Axes, got {type(ax).__name__}")
    if not isinstance(home, tuple) or len(home) != 2:
        raise TypeError(f"home must be a (low, high) tuple, got {home!r}")
    low, high = (_checks.finite_scalar(v, "home") for v in home)
    if not low < high:
        raise ValueError(f"home must have low < high, got {home}")
    arrays = [_checks.moderate_array(s, "series") for s in series]
    if not arrays or any(a.size == 0 for a in arrays):
        raise ValueError("series must be one or more non-empty arrays")
    data_low, data_high = min(float(a.min()) for a in arrays), max(float(a.max()) for a in arrays)
    if data_low < low:
        low = -nice_ceil(-data_low) if data_low < 0 else 0.0
    if data_high > high:
        high = nice_ceil(data_high) if data_high > 0 else 0.0
    before, auto = ax.get_ylim(), ax.get_autoscaley_on()
    ax.set_ylim(low, high)
    if ax.get_ylim() != (low, high):  # matplotlib widened limits it found too close together
        ax.set_ylim(before)
        ax.set_autoscaley_on(auto)
        raise ValueError(f"the limits ({low}, {high}) are too close together for matplotlib: widen home")


def _animated(*artists):
    for artist in artists:
        artist.set_animated(True)
    return list(artists)


LEGEND = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "fontsize": "small"}  # right of the axes, off the data


def _voltage_axes(ax, limit_label=True):
    """Voltage axes fixed at 1.15 x the battery's 12 V, with the limit lines (animated: they move)."""
    limits = _animated(*(ax.axhline(level, color="r", ls=":", lw=1) for level in (MAX_VOLTAGE, -MAX_VOLTAGE)))
    if limit_label:
        limits[0].set_label(f"±{MAX_VOLTAGE:g} V limit")
    ax.set_ylim(-1.15 * MAX_VOLTAGE, 1.15 * MAX_VOLTAGE)
    ax.set_ylabel("voltage [V]")
    ax.set_xlabel("time [s]")
    return limits


def _lqr_figure(fig):
    plant = plant_model()
    ax_theta, ax_u = fig.subplots(2, 1, sharex=True)
    theta_line, = _animated(*ax_theta.plot([], [], label="θ"))
    ax_theta.axhline(TURN, color="k", ls="--", lw=1, label="reference")
    u_line, = _animated(*ax_u.step([], [], where="post", label="V_top = V_bottom"))
    _voltage_axes(ax_u, limit_label=False)  # the y axis follows the signal (redraw): the limit lines may be off it
    ax_theta.set_ylabel(STATE_LABELS[2])
    ax_theta.set_xlim(0.0, 3.0)
    ax_theta.legend(**LEGEND)
    ax_u.legend(**LEGEND)
    title, = _animated(ax_theta.set_title(" "))

    @functools.lru_cache(maxsize=64)  # a slider moved back (or another one moved) reuses the DARE's solution
    def designed(velocity_tolerance, theta_tolerance, dt):
        return LQR(plant, (velocity_tolerance, velocity_tolerance, theta_tolerance), (12.0, 12.0), dt)

    def redraw(velocity_tolerance, theta_tolerance, dt):
        dt = _checks.positive_scalar(dt, "dt")
        samples = 3.0 / dt  # the run ends at or before the axis' 3 s; refused before anything runs if too long
        _checks.affordable(samples * LQR_STEP_SECONDS, 8.0 * 5 * samples, f"the LQR explorer with dt = {dt} s "
                           f"({samples:.3g} samples over 3 s)", "use a larger dt (the slider's is at least 0.005 s)")
        lqr = designed(velocity_tolerance, theta_tolerance, dt)
        steps = math.floor(samples + 1e-9)
        t = np.arange(steps + 1) * dt
        r = np.array([0.0, 0.0, TURN])
        # The loop's rule (WPILib's desaturateInputVector): an input above the battery's 12 V is
        # scaled down with the other one, so the plot shows what the motors can do.
        # The rule is loop.desaturate's, written out: its checks of every step's input cost a third of
        # the run, and every input here is finite (K, A_d and B_d are the LQR's, checked once per design).
        x, u, asked = np.zeros((steps + 1, 3)), np.zeros((steps + 1, 2)), 0.0
        K, A_d, B_d = lqr.K, lqr.A_d, lqr.B_d
        for k in range(steps + 1):
            wanted = K @ (r - x[k])
            peak = max(map(abs, wanted.tolist()))
            asked = max(asked, peak)
            u[k] = wanted * (MAX_VOLTAGE / peak) if peak > MAX_VOLTAGE else wanted
            if k < steps:
                x[k + 1] = A_d @ x[k] + B_d @ u[k]
        theta_line.set_data(t, x[:, 2])
        u_line.set_data(t, u[:, 0])
        fit_ylim(ax_theta, THETA_HOME, x[:, 2])
        # The paper's design asks 0.2-0.7 V: a +-12 V axis would flatten it. The axis holds the signal
        # (round limits, fixed while it fits), never beyond the battery's.
        fit_ylim(ax_u, U_HOME, u[:, 0])
        low, high = ax_u.get_ylim()
        ax_u.set_ylim(max(low, -1.15 * MAX_VOLTAGE), min(high, 1.15 * MAX_VOLTAGE))
        title.set_text(f"LQR alone, x_max = [{velocity_tolerance:.3g}, {velocity_tolerance:.3g}, "
                       f"{theta_tolerance:.3g}], dt = {dt:g} s")
        if asked > MAX_VOLTAGE:
            peak = f"peak |u|: asks {fmt(asked, 1)} V, the loop scales it to {fmt(MAX_VOLTAGE, 0)} V"
        else:
            peak = f"peak |u| = {fmt(asked, 2)} V (the battery has {fmt(MAX_VOLTAGE, 0)} V)"
        return ("K =\n" + fmt(lqr.K, 4) +
                "\nclosed-loop |z|   : " + fmt(np.sort(np.abs(lqr.closed_loop_eigenvalues))[::-1], 4) +
                "\ntime constants [s]: " + fmt(np.sort(lqr.time_constants)[::-1], 4) +
                f"\n{peak}, theta at {t[-1]:.3g} s = {fmt(x[-1, 2], 3)} rad")
    return redraw


def _kalman_figure(fig):
    plant = plant_model()
    axes = fig.subplots(2, 1, sharex=True)
    lines = []
    # Errors, not values: 0.01 rad/s of noise is invisible on a 0-11 rad/s axis (notebook 05).
    for ax, i in zip(axes, (0, 2)):
        ax.axhline(0.0, color="k", lw=1)
        lines.append(_animated(ax.plot([], [], ".", ms=3, alpha=0.5, color="0.45", label="measurement - true")[0],
                               ax.plot([], [], label="estimate - true", **ESTIMATE_STYLE)[0]))
        ax.set_ylabel(f"{STATE_LABELS[i].split(' ')[0]} error {STATE_LABELS[i].split(' ')[1]}")
    axes[0].legend(**LEGEND)
    axes[1].set_xlabel("time [s]")
    axes[1].set_xlim(0.0, 150 * DT)
    title, = _animated(axes[0].set_title(" "))

    def redraw(state_std, meas_std, seed):
        references = np.tile([0.0, 0.0, TURN], (150, 1))
        run = simulate(plant, references, Design(dt=DT, state_std=(state_std,) * 3, meas_std=(meas_std,) * 3),
                       seed=seed)
        # The error axes follow meas_std only, so a new seed redraws the lines, not the axes:
        # 4 sigma holds all 150 samples in about 99 % of runs, and fit_ylim widens for the rest.
        home = nice_ceil(4 * meas_std)
        for ax, (measured, estimated), i in zip(axes, lines, (0, 2)):
            errors = run.y[:, i] - run.x[:, i], run.xhat[:, i] - run.x[:, i]
            measured.set_data(run.t, errors[0])
            estimated.set_data(run.t, errors[1])
            fit_ylim(ax, (-home, home), *errors)
        title.set_text(f"Kalman filter, state_std = {state_std:.3g}, meas_std = {meas_std:.3g}, seed = {seed}")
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
    ax_w.plot(t + DT, (references[:, 0] - references[:, 1]) / 2, "k--", lw=1, label="reference")
    ax_theta.plot(t + DT, references[:, 2], "k--", lw=1, label="reference")
    wheel, = _animated(*ax_w.plot([], [], label="true", **TRUE_STYLE))
    # Estimate and truth: two Okabe-Ito colours (told apart with any colour vision) and two widths.
    theta, = _animated(*ax_theta.plot([], [], label="true", **TRUE_STYLE))
    estimate, = _animated(*ax_theta.plot([], [], label="estimate", **ESTIMATE_STYLE))
    u_lines = [_animated(ax_u.step([], [], where="post", label=label)[0])[0] for label in INPUT_LABELS]
    limits = _voltage_axes(ax_u)
    limits[0].set_label("±max_voltage")  # its value is in the title: an animated legend costs ~20 ms
    ax_w.set_ylabel("wheel [rad/s]")
    ax_theta.set_ylabel(STATE_LABELS[2])
    ax_w.set_xlim(0.0, t[-1] + DT)
    ax_w.legend(**LEGEND)
    ax_theta.legend(**LEGEND)
    ax_u.legend(**LEGEND)
    title, = _animated(ax_w.set_title(" "))

    def redraw(meas_std, max_voltage, seed):
        run = simulate(plant, references, Design(dt=DT, meas_std=(meas_std,) * 3, max_voltage=max_voltage),
                       seed=seed)
        wheel.set_data(run.t, (run.x[:, 0] - run.x[:, 1]) / 2)
        theta.set_data(run.t, run.x[:, 2])
        estimate.set_data(run.t, run.xhat[:, 2])
        fit_ylim(ax_w, WHEEL_HOME, wheel.get_ydata())
        fit_ylim(ax_theta, THETA_HOME, run.x[:, 2], run.xhat[:, 2])
        for line, column in zip(u_lines, run.u.T):
            line.set_data(run.t, column)
        for line, level in zip(limits, (max_voltage, -max_voltage)):
            line.set_ydata([level, level])
        title.set_text(f"closed loop, meas_std = {meas_std:.3g}, max_voltage = {max_voltage:g} V, seed = {seed}")
        saturated = np.isclose(np.abs(run.u).max(axis=1), max_voltage)
        return (f"peak |u| = {fmt(np.abs(run.u).max(), 2)} V, steps at the limit: {int(saturated.sum())}, "
                f"wheel speed at the end: {fmt((run.x[-1, 0] - run.x[-1, 1]) / 2, 2)} rad/s (reference 300)"
                f"\nRMSE of the estimate: " + fmt(rmse(run.xhat, run.x), 4))
    return redraw


def _log(value, lo, hi):
    """A slider over the decades 10**lo .. 10**hi, in steps of 0.05 decade."""
    import ipywidgets as widgets
    return (widgets.FloatLogSlider, value, lo, hi, 0.05, ".3g")


def lqr_explorer() -> Explorer:
    """Notebook 04: Bryson tolerances and dt -> K, poles, time constants and the LQR's turn.

    Returns
    -------
    Explorer
        Its ``widget()`` is the cell's output.
    """
    import ipywidgets as widgets
    return Explorer(_lqr_figure, {"velocity_tolerance": _log(0.1, -2, 2), "theta_tolerance": _log(0.01, -3, 0),
                                  "dt": (widgets.FloatSlider, 0.02, 0.005, 0.05, 0.005, ".3f")})


def kalman_explorer() -> Explorer:
    """Notebook 05: state and measurement std -> estimate against measurement, both RMSEs.

    Returns
    -------
    Explorer
        Its ``widget()`` is the cell's output.
    """
    import ipywidgets as widgets
    return Explorer(_kalman_figure, {"state_std": _log(0.1, -3, 1), "meas_std": _log(0.01, -3, 0),
                                     "seed": (widgets.IntSlider, 0, 0, 9, 1, "d")},
                    layout_at={"meas_std": 0.001})  # the smallest errors have the widest tick labels


def loop_explorer() -> Explorer:
    """Notebook 06: sensor noise and max voltage -> the closed loop's spin-up and turn.

    Returns
    -------
    Explorer
        Its ``widget()`` is the cell's output.
    """
    import ipywidgets as widgets
    return Explorer(_loop_figure, {"meas_std": _log(0.01, -3, 0),
                                   "max_voltage": (widgets.FloatSlider, 12.0, 2.0, 12.0, 0.5, ".1f"),
                                   "seed": (widgets.IntSlider, 1, 0, 9, 1, "d")}, figsize=(9.0, 5.5))
