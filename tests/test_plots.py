"""Every figure labels its axes with units."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import diffswerve_lite as ds  # noqa: E402


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def units_of(fig):
    return [ax.get_ylabel() for ax in fig.axes if ax.get_ylabel()]


def test_step_and_forced_response_figures():
    plant = ds.plant_model()
    fig = ds.plots.plot_step_response(ds.step_response(plant), voltage=12.0)
    assert len(fig.axes) == 6 and units_of(fig) == ["v_top [rad/s]", "v_bottom [rad/s]", "θ [rad]"]
    assert fig.axes[0].get_title() == "12 V step on V_top"
    fig = ds.plots.plot_forced_response(ds.forced_response(plant, 0.02))
    assert units_of(fig) == ["motor speed [rad/s]", "θ [rad]", "voltage [V]"]
    assert fig.axes[-1].get_xlabel() == "time [s]"


def test_closed_loop_figure_shows_limits_and_trial():
    plant = ds.plant_model()
    result = ds.simulate(plant, np.tile([500.0, -500.0, 0.0], (30, 1)), trials=3, seed=0)
    fig = ds.plots.plot_closed_loop(result, max_voltage=12.0, trial=2)
    assert units_of(fig) == ["v_top [rad/s]", "v_bottom [rad/s]", "θ [rad]", "voltage [V]"]
    reference_line, true_line = fig.axes[0].get_lines()[:2]
    np.testing.assert_array_equal(true_line.get_ydata(), result.x[2, :, 0])
    # r[k] is the reference for sample k + 1, so it is drawn one period later.
    np.testing.assert_allclose(reference_line.get_xdata(), result.t + 0.02)
    limits = sorted(line.get_ydata()[0] for line in fig.axes[3].get_lines()[2:])
    assert limits == [-12.0, 12.0]


@pytest.mark.parametrize("call, error, match", [
    (lambda r: ds.plots.plot_closed_loop("run"), TypeError, "^result must be a SimulationResult"),
    (lambda r: ds.plots.plot_closed_loop(r, trial=3), ValueError, r"^trial must be an integer from 0 to 2"),
    (lambda r: ds.plots.plot_states(r, trial=-1), ValueError, "^trial must be"),
    (lambda r: ds.plots.plot_inputs(r, max_voltage="12"), TypeError, "^max_voltage must be a real number"),
    (lambda r: ds.plots.plot_inputs(r, ax="ax"), TypeError, "^ax must be None or a matplotlib Axes"),
    (lambda r: ds.plots.plot_states(r, axes=[1, 2, 3]), TypeError, "^axes must be None or 3 matplotlib Axes"),
    (lambda r: ds.plots.plot_step_response(r), TypeError, "^response must be the TimeResponseData of step_response"),
    (lambda r: ds.plots.plot_forced_response(None), TypeError, "^response must be the TimeResponseData"),
])
def test_plots_check_what_they_draw_before_making_a_figure(call, error, match):
    result = ds.simulate(ds.plant_model(), np.zeros((5, 3)), trials=3)
    before = plt.get_fignums()
    with pytest.raises(error, match=match):
        call(result)
    assert plt.get_fignums() == before  # no figure left behind
