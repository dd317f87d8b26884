"""The notebooks' sliders (interactive.py): what an explorer draws, and what keeps a slider move fast."""

import gc
import io
import math
import re
import weakref

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from threadpoolctl import ThreadpoolController  # noqa: E402

from diffswerve_lite import interactive  # noqa: E402

EXPLORER_CASES = [
    (interactive.lqr_explorer, dict(velocity_tolerance=1.0, theta_tolerance=0.005, dt=0.01)),
    (interactive.kalman_explorer, dict(state_std=0.5, meas_std=0.05, seed=3)),
    (interactive.loop_explorer, dict(meas_std=0.05, max_voltage=8.0, seed=2)),
]


def decoded(png):
    from PIL import Image
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGBA"))


@pytest.mark.slow  # makes an explorer: a matplotlib figure drawn and encoded
@pytest.mark.parametrize("make, values", EXPLORER_CASES)
def test_explorers_redraw_on_release(make, values):
    explorer = make()
    box = explorer.widget()
    *sliders, image, text = box.children
    assert [s.description for s in sliders] == [interactive.LABELS[name] for name in values]
    assert all(s.continuous_update is False for s in sliders)
    before_png, before_text = explorer.png, explorer.text
    for slider, name in zip(sliders, values):
        slider.value = values[name]
    assert explorer.png != before_png and explorer.text != before_text
    assert image.value == explorer.png and explorer.text in text.value
    assert explorer.png.startswith(b"\x89PNG")


@pytest.mark.slow  # makes an explorer: a matplotlib figure drawn and encoded
@pytest.mark.parametrize("make, values", EXPLORER_CASES)
def test_explorer_image_is_hidpi_and_shown_at_its_size(make, values):
    explorer = make()
    image = explorer.widget().children[-2]
    height, width, _ = decoded(explorer.png).shape
    assert image.layout.width == f"{width // interactive.PIXEL_RATIO}px"
    assert image.layout.height == f"{height // interactive.PIXEL_RATIO}px"
    assert (width // interactive.PIXEL_RATIO, height // interactive.PIXEL_RATIO) == explorer.shown_size


@pytest.mark.slow  # makes an explorer: a matplotlib figure drawn and encoded
@pytest.mark.parametrize("make, values", EXPLORER_CASES)
def test_explorer_update_draws_what_a_full_draw_draws(make, values):
    # Updates redraw only the animated artists over a cached background: nothing of the
    # earlier picture may stay. Compare with a full draw of the same state.
    explorer = make()
    for settings in (values, explorer.defaults):  # away, then back to the defaults
        explorer.update(**settings)
        blitted = decoded(explorer.png)
        animated = explorer.figure.findobj(lambda a: a.get_animated())
        for artist in animated:
            artist.set_animated(False)
        explorer.canvas.draw()
        full = np.asarray(explorer.canvas.buffer_rgba())
        for artist in animated:
            artist.set_animated(True)
        explorer.update(**settings)  # the cache again, as a slider change would find it
        differing = np.any(blitted != full, axis=-1).mean()
        assert differing < 0.01, f"{differing:.1%} of the pixels differ from a full draw"


def test_png_bytes_round_trip():
    rgba = np.random.default_rng(0).integers(0, 256, size=(7, 5, 4), dtype=np.uint8)
    np.testing.assert_array_equal(decoded(interactive.png_bytes(rgba)), rgba)


@pytest.mark.slow  # makes an explorer: a matplotlib figure drawn and encoded
def test_lqr_explorer_says_when_the_loop_scales_the_input():
    explorer = interactive.lqr_explorer()
    assert "(the battery has 12 V)" in explorer.text
    explorer.update(velocity_tolerance=1.0, theta_tolerance=0.001, dt=0.02)
    asked = float(re.search(r"asks (\d+\.\d) V, the loop scales it to 12 V", explorer.text).group(1))
    assert asked > 12.0
    voltage = explorer.figure.axes[1].get_lines()[0].get_ydata()  # the run's (the last lines: the +-12 V marks)
    assert np.abs(voltage).max() == pytest.approx(12.0)  # the figure shows what the text says


@pytest.mark.slow  # makes an explorer: a matplotlib figure drawn and encoded
def test_lqr_explorer_run_equals_the_checked_loop_rule_bit_for_bit():
    # The explorer writes loop.desaturate's rule out (no checks per step): its figure's theta and voltage equal,
    # to the last bit, a run that calls the checked desaturate, with and without saturation.
    from diffswerve_lite.loop import desaturate
    from diffswerve_lite.lqr import LQR
    from diffswerve_lite.model import plant_model
    explorer = interactive.lqr_explorer()
    for tolerance, dt in ((1.0, 0.02), (0.1, 0.005), (20.0, 0.05)):
        explorer.update(velocity_tolerance=tolerance, theta_tolerance=0.001, dt=dt)
        lqr = LQR(plant_model(), (tolerance, tolerance, 0.001), (12.0, 12.0), dt)
        steps = math.floor(3.0 / dt + 1e-9)
        x, u = np.zeros((steps + 1, 3)), np.zeros((steps + 1, 2))
        for k in range(steps + 1):
            u[k] = desaturate(lqr.K @ (np.array([0.0, 0.0, interactive.TURN]) - x[k]), 12.0)
            if k < steps:
                x[k + 1] = lqr.A_d @ x[k] + lqr.B_d @ u[k]
        theta, voltage = (ax.get_lines()[0].get_ydata() for ax in explorer.figure.axes)  # the first: the run's
        assert np.array_equal(theta, x[:, 2]) and np.array_equal(voltage, u[:, 0])
    assert "the loop scales it to 12 V" in explorer.text  # the last setting saturates


@pytest.mark.slow  # makes an explorer: a matplotlib figure drawn and encoded
def test_loop_explorer_text_and_legend_follow_the_sliders():
    explorer = interactive.loop_explorer()
    texts = {explorer.text}
    for meas_std in (0.05, 0.2):
        explorer.update(meas_std=meas_std, max_voltage=12.0, seed=1)
        texts.add(explorer.text)
        assert f"meas_std = {meas_std:g}" in explorer.figure.axes[0].get_title()
    assert len(texts) == 3
    explorer.update(meas_std=0.01, max_voltage=8.0, seed=1)
    assert "max_voltage = 8 V" in explorer.figure.axes[0].get_title()
    assert sorted(line.get_ydata()[0] for line in explorer.figure.axes[2].get_lines()[2:]) == [-8.0, 8.0]
    assert "±max_voltage" in [t.get_text() for t in explorer.figure.axes[2].get_legend().get_texts()]


@pytest.mark.slow  # makes an explorer: a matplotlib figure drawn and encoded
def test_explorer_legends_are_off_the_data():
    for make, _ in EXPLORER_CASES:
        explorer = make()
        renderer = explorer.canvas.get_renderer()
        for ax in explorer.figure.axes:
            legend = ax.get_legend()
            if legend is not None:
                assert legend.get_window_extent(renderer).x0 >= ax.get_window_extent(renderer).x1


@pytest.mark.parametrize("value, expected", [(0.001, 0.001), (0.04, 0.05), (0.05, 0.05), (0.0501, 0.1),
                                             (1.0, 1.0), (1.0000000000001, 2.0), (3.0, 5.0), (7.0, 10.0),
                                             (312.5, 500.0), (5e-6, 5e-6), (6.7e-15, 1e-14), (5e-324, 5e-324),
                                             (1e308, 1e308)])
def test_nice_ceil_is_the_next_1_2_5(value, expected):
    assert interactive.nice_ceil(value) == expected  # exactly the float of "1e-14", "5e-6", ...


def test_nice_ceil_is_a_tight_round_ceiling_over_every_decade():
    for value in np.exp(np.random.default_rng(0).uniform(np.log(1e-300), np.log(1e300), 20_000)):
        ceiling = interactive.nice_ceil(float(value))
        mantissa, exponent = f"{ceiling:e}".split("e")
        assert ceiling >= value and float(mantissa) in (1.0, 2.0, 5.0), (value, ceiling)
        below = {1.0: 0.5, 2.0: 1.0, 5.0: 2.0}[float(mantissa)] * 10.0 ** int(exponent)
        assert below < value * (1 + 1e-12), (value, ceiling)  # the next round number down is too small


@pytest.mark.parametrize("data, limits", [
    ([0.0, 1.9], (-1.0, 2.0)),  # inside: home
    ([0.0, 3.3], (-1.0, 5.0)),  # over the top: the top widens to a round number
    ([-1.5, 1.0], (-2.0, 2.0)),  # under the bottom
    ([-30.0, 120.0], (-50.0, 200.0)),
])
def test_fit_ylim_keeps_home_while_the_data_fit(data, limits):
    from matplotlib.figure import Figure
    ax = Figure().subplots()
    interactive.fit_ylim(ax, (-1.0, 2.0), np.array(data[:1]), np.array(data[1:]))
    assert ax.get_ylim() == pytest.approx(limits)


@pytest.mark.slow  # makes an explorer: a matplotlib figure drawn and encoded
def test_every_update_shows_what_a_full_redraw_shows():
    # A blit over a cached background would keep the old tick labels if it were the wrong background: after
    # every update the picture is pixel for pixel what a full redraw gives. The whole figure is drawn when an
    # axis limit moves to limits not drawn recently, and only then: a slider moved back and forth blits.
    for make, _ in EXPLORER_CASES:
        explorer = make()
        settings = [{**explorer.defaults, name: value}
                    for name, (_, default, low, high, step, _) in explorer.sliders.items()
                    for value in ((10.0 ** low, 10.0 ** high, default) if isinstance(default, float) and low < 0
                                  else (low, high, default))]
        for values in settings:
            limits = [ax.get_ylim() for ax in explorer.figure.axes]
            before = explorer.full_draws
            explorer.update(**values)
            moved = limits != [ax.get_ylim() for ax in explorer.figure.axes]
            assert explorer.full_draws - before <= int(moved), (make.__name__, values)
            shown = np.asarray(explorer.canvas.buffer_rgba()).copy()
            explorer.canvas.draw()  # the whole figure, then its animated artists, as the first draw did
            for artist in explorer.animated:
                if artist.get_visible():
                    explorer.figure.draw_artist(artist)
            assert np.array_equal(shown, np.asarray(explorer.canvas.buffer_rgba())), (make.__name__, values)
        low_high = settings[-3:-1]  # the last slider at its two ends
        for values in low_high:  # both drawn just now
            explorer.update(**values)
        before = explorer.full_draws
        for values in low_high * 3:  # back and forth
            explorer.update(**values)
        assert explorer.full_draws == before, make.__name__
    assert explorer.full_draws >= 1


@pytest.mark.slow  # makes an explorer: a matplotlib figure drawn and encoded
def test_kalman_labels_stay_inside_the_figure_at_every_meas_std():
    explorer = interactive.kalman_explorer()
    renderer = explorer.canvas.get_renderer()
    for meas_std in 10.0 ** np.arange(-3.0, 0.01, 0.25):
        explorer.update(state_std=0.1, meas_std=float(meas_std), seed=0)
        explorer.canvas.draw()
        assert min(ax.get_tightbbox(renderer).x0 for ax in explorer.figure.axes) >= 0, meas_std


@pytest.mark.slow  # makes an explorer: a matplotlib figure drawn and encoded
def test_lqr_explorer_runs_to_its_time_axis_and_says_when_it_ends():
    explorer = interactive.lqr_explorer()
    for dt in (0.005, 0.035, 0.045, 0.05):
        explorer.update(velocity_tolerance=0.1, theta_tolerance=0.01, dt=dt)
        end = explorer.figure.axes[0].get_lines()[0].get_xdata()[-1]
        assert 3.0 - dt < end <= 3.0 + 1e-12
        assert f"theta at {end:.3g} s" in explorer.text


@pytest.mark.parametrize("dt", [1e-6, 5e-324])
def test_lqr_explorer_refuses_a_run_too_long_before_it_starts(dt):
    import time
    explorer = interactive.lqr_explorer()
    text, png = explorer.text, explorer.png
    start = time.process_time()
    with pytest.raises(ValueError, match=r"LQR explorer with dt = .* would take (about|more than) .* than the bound"):
        explorer.update(velocity_tolerance=0.1, theta_tolerance=0.01, dt=dt)
    assert time.process_time() - start < 0.5
    assert (explorer.text, explorer.png) == (text, png)


def test_fit_ylim_widens_a_positive_home_down_to_zero():
    from matplotlib.figure import Figure
    ax = Figure().subplots()
    interactive.fit_ylim(ax, (1.0, 2.0), np.array([0.5, 1.5]))
    assert ax.get_ylim() == pytest.approx((0.0, 2.0))


def count_full_draws(explorer, settings):
    """How many of these updates redrew the whole figure (an axis limit moved) instead of blitting."""
    before = explorer.full_draws
    for values in settings:
        explorer.update(**values)
    return explorer.full_draws - before


@pytest.mark.slow  # makes an explorer: a matplotlib figure drawn and encoded
@pytest.mark.parametrize("make, slider", [(interactive.kalman_explorer, "seed"), (interactive.loop_explorer, "seed"),
                                          (interactive.loop_explorer, "max_voltage")])
def test_a_new_seed_or_voltage_redraws_the_lines_only(make, slider):
    explorer = make()
    _, value, low, high, step, _ = explorer.sliders[slider]
    values = np.arange(low, high + step / 2, step)
    settings = [{**explorer.defaults, slider: type(value)(v)} for v in values]
    assert count_full_draws(explorer, settings) == 0


@pytest.mark.slow  # makes an explorer: a matplotlib figure drawn and encoded
def test_kalman_axes_follow_meas_std_not_the_noise():
    explorer = interactive.kalman_explorer()
    kept = 0
    for seed in range(100):
        explorer.update(state_std=0.1, meas_std=0.0125, seed=seed)  # 4 sigma = 0.05: the axis at its tightest
        kept += all(ax.get_ylim() == pytest.approx((-0.05, 0.05)) for ax in explorer.figure.axes)
        for ax in explorer.figure.axes:  # every sample inside its axes
            low, high = ax.get_ylim()
            for drawn in ax.get_lines():
                assert low <= np.min(drawn.get_ydata()) and np.max(drawn.get_ydata()) <= high
    assert kept >= 95, f"the axes moved for {100 - kept} of 100 seeds"
    explorer.update(state_std=0.1, meas_std=0.2, seed=0)
    assert all(ax.get_ylim() == pytest.approx((-1.0, 1.0)) for ax in explorer.figure.axes)


def blas_threads():
    return [lib.num_threads for lib in ThreadpoolController().select(user_api="blas").lib_controllers]


@pytest.mark.slow  # makes an explorer: a matplotlib figure drawn and encoded
def test_an_update_runs_on_one_blas_thread_and_restores_the_count():
    explorer = interactive.loop_explorer()
    if not blas_threads():
        pytest.skip("threadpoolctl finds no BLAS library it can control in this numpy/scipy")
    seen = []
    redraw = explorer.redraw

    def spying(**values):
        seen.extend(blas_threads())
        return redraw(**values)
    explorer.redraw = spying
    with ThreadpoolController().limit(limits=2, user_api="blas"):  # two threads, even on a 1-core machine
        assert set(blas_threads()) == {2}
        explorer.update(meas_std=0.05, max_voltage=8.0, seed=2)
        assert set(blas_threads()) == {2}
    assert seen and set(seen) == {1}


@pytest.mark.slow  # makes an explorer: a matplotlib figure drawn and encoded
def test_the_first_explorer_freezes_the_heap_and_later_ones_are_not_frozen_in():
    gc.unfreeze()
    interactive.freeze_the_heap.cache_clear()
    try:
        interactive.lqr_explorer()
        frozen = gc.get_freeze_count()
        assert frozen > 10_000  # the libraries, at least
        second = weakref.ref(interactive.lqr_explorer().figure)  # a figure is a reference cycle
        assert gc.get_freeze_count() <= frozen  # nothing new frozen (frozen objects may still be freed)
        gc.collect()
        assert second() is None  # the second explorer, dropped, is collected
    finally:
        gc.unfreeze()  # the rest of the test session collects as usual


@pytest.mark.slow  # makes an explorer: a matplotlib figure drawn and encoded
def test_the_picture_is_sent_after_the_numbers():
    explorer = interactive.kalman_explorer()
    *sliders, image, text = explorer.widget().children
    order = []
    image.observe(lambda change: order.append("image"), names="value")
    text.observe(lambda change: order.append("text"), names="value")
    sliders[-1].value = 4
    assert order == ["text", "image"]


@pytest.mark.parametrize("value, error", [(0.0, ValueError), (-1.0, ValueError), (float("nan"), ValueError),
                                          (float("inf"), ValueError), ("1", TypeError), (True, TypeError)])
def test_nice_ceil_refuses_what_has_no_round_ceiling(value, error):
    with pytest.raises(error, match="value must be"):
        interactive.nice_ceil(value)


@pytest.mark.parametrize("home, series, error, message", [
    ((2.0, 1.0), ([0.0],), ValueError, "low < high"),
    ([0.0, 1.0], ([0.0],), TypeError, "home must be a"),
    ((0.0, float("nan")), ([0.0],), ValueError, "home must be finite"),
    ((0.0, 1.0), (), ValueError, "series must be one or more"),
    ((0.0, 1.0), ([],), ValueError, "series must be one or more"),
    ((0.0, 1.0), ([0.0, float("inf")],), ValueError, "series"),
    ((0.0, 1.0), (["a"],), TypeError, "series"),
    ((0.0, 1e-300), ([0.0],), ValueError, "too close together"),
])
def test_fit_ylim_refuses_bad_limits_and_data_and_leaves_the_axes_alone(home, series, error, message):
    from matplotlib.figure import Figure
    ax = Figure().subplots()
    ax.set_ylim(-3.0, 3.0)
    with pytest.raises(error, match=message):
        interactive.fit_ylim(ax, home, *series)
    assert ax.get_ylim() == (-3.0, 3.0) and not ax.get_autoscaley_on()


def test_fit_ylim_refuses_what_is_not_an_axes():
    with pytest.raises(TypeError, match="ax must be a matplotlib Axes"):
        interactive.fit_ylim(None, (0.0, 1.0), np.array([0.5]))


@pytest.mark.parametrize("value", [1.5e308, 1.7e308])
def test_nice_ceil_refuses_what_has_no_finite_round_ceiling(value):
    with pytest.raises(ValueError, match="value must be at most 1e308"):
        interactive.nice_ceil(value)


def test_slider_labels_name_the_quantity_and_its_unit():
    for make, _ in EXPLORER_CASES:
        for slider in make().widget().children[:-2]:
            assert "_" not in slider.description, slider.description  # not a Python name
            assert re.search(r"\[[^\]]+\]|\(run number\)", slider.description), slider.description


def test_a_log_slider_uses_the_value_its_readout_shows():
    explorer = interactive.lqr_explorer()
    velocity = explorer.widget().children[0]
    velocity.value = 10 ** 0.35  # a step of 0.05 decade: 2.2387..., shown as "2.24"
    assert format(velocity.value, velocity.readout_format) == "2.24"
    assert "x_max = [2.24, 2.24, 0.01]" in explorer.figure.axes[0].get_title()
    reference = interactive.lqr_explorer()
    reference.update(velocity_tolerance=2.24, theta_tolerance=0.01, dt=0.02)
    assert explorer.text == reference.text  # the numbers of 2.24, not of 2.2387
    assert interactive.as_shown(7, "d") == 7 and isinstance(interactive.as_shown(7, "d"), int)


def test_lqr_explorer_voltage_axis_fits_the_signal():
    explorer = interactive.lqr_explorer()  # the paper's design: 0.2-0.7 V
    ax_u = explorer.figure.axes[1]
    u = ax_u.get_lines()[0].get_ydata()
    low, high = ax_u.get_ylim()
    assert low <= u.min() and u.max() <= high
    assert high - low <= 3 * (u.max() - u.min()), (low, high)  # the signal spans a third of the axis at least
    explorer.update(velocity_tolerance=1.0, theta_tolerance=0.001, dt=0.02)  # asks more than 12 V
    u = ax_u.get_lines()[0].get_ydata()
    assert u.max() == pytest.approx(12.0) and ax_u.get_ylim()[1] == pytest.approx(13.8)  # not 20
    assert ax_u.get_ylim()[0] <= u.min()


def test_estimate_and_truth_differ_in_colour_lightness_and_width():
    from matplotlib.colors import to_rgb

    from diffswerve_lite import plots

    def lightness(colour):  # relative luminance (sRGB, linearized): the same for every colour vision
        linear = [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in to_rgb(colour)]
        return 0.2126 * linear[0] + 0.7152 * linear[1] + 0.0722 * linear[2]
    explorer = interactive.loop_explorer()
    lines = {line.get_label(): line for line in explorer.figure.axes[1].get_lines()}
    true, estimate = lines["true"], lines["estimate"]
    assert {true.get_color(), estimate.get_color()} <= set(plots.OKABE_ITO.values())
    assert true.get_color() != estimate.get_color() and true.get_linewidth() > estimate.get_linewidth()
    assert abs(lightness(true.get_color()) - lightness(estimate.get_color())) > 0.05
