"""Figures: one style everywhere, readable log-H ticks, curves that coincide stay visible,
and the Bode plot (magnitude and phase)."""

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from airsusp.plotting import (
    STYLE,
    curve_style,
    plot_study,
    plot_transfer_functions,
)

FREQUENCY = np.geomspace(0.5, 30.0, 60)


def resonance(peak=2.8, f_n=1.3):
    """A base-excited oscillator's H with a peak near ``peak`` (closed form)."""
    zeta = 1.0 / (2.0 * peak)
    r = FREQUENCY / f_n
    return np.abs((1 + 2j * zeta * r) / (1 - r**2 + 2j * zeta * r))


def response(h):
    return xr.DataArray(h, dims=("frequency",),
                        coords={"frequency": FREQUENCY,
                                "period_multiple": ("frequency", np.ones(h.size, dtype=int))})


def study(curves):
    return xr.Dataset(
        {"H": (("damping", "frequency"), np.array(curves)),
         "period_multiple": (("damping", "frequency"), np.ones((len(curves), FREQUENCY.size),
                                                                dtype=int))},
        coords={"damping": ("damping", 2500.0 * np.arange(1, len(curves) + 1),
                            {"units": "N s/m", "legend_unit": "kN s/m"}),
                "frequency": FREQUENCY, "controller": "fixed"})


def labels(axis):
    axis.figure.canvas.draw()
    low, high = axis.get_view_interval()
    ticks = [t for t in axis.get_major_ticks() + axis.get_minor_ticks()
             if low <= t.get_loc() <= high and t.label1.get_visible()]
    return {t.label1.get_text() for t in ticks} - {""}


def test_log_h_axes_label_1_2_3_5_so_a_peak_of_2_8_can_be_read():
    fig, ax = plot_study(study([resonance()]))
    assert {"1", "2", "3"} <= labels(ax.yaxis)
    assert {"0.5", "1", "2", "5", "10", "20", "30"} <= labels(ax.xaxis)
    plt.close(fig)
    fig, ax = plot_transfer_functions([response(resonance())])
    assert {"0.1", "0.2", "0.3", "0.5", "1", "2", "3"} <= labels(ax.yaxis)
    plt.close(fig)


def test_coinciding_curves_differ_in_line_style_and_marker():
    same = resonance()
    fig, ax = plot_study(study([same, same, same]))
    lines = [line for line in ax.get_lines() if line.get_label().startswith("c = ")]
    assert len(lines) == 3
    assert len({(line.get_linestyle(), line.get_marker()) for line in lines}) == 3
    assert len({str(line.get_markevery()) for line in lines}) == 3     # staggered markers
    plt.close(fig)
    assert curve_style(0)["marker"] != "D"       # diamonds are the multisine's


def test_every_figure_has_the_same_style():
    figures = [plot_study(study([resonance()]))[0],
               plot_transfer_functions([response(resonance())])[0]]
    sizes = {(fig.axes[0].xaxis.get_ticklabels()[0].get_fontsize(),
              fig.axes[0].yaxis.label.get_fontsize()) for fig in figures}
    assert sizes == {(STYLE["xtick.labelsize"], STYLE["axes.labelsize"])}
    for fig in figures:
        assert fig.axes[0].xaxis.get_gridlines()[0].get_alpha() == STYLE["grid.alpha"]
        plt.close(fig)


def test_the_bode_plot_shows_magnitude_and_phase():
    h = resonance()
    phase = -np.degrees(np.arctan2(FREQUENCY, 1.3))
    fig, axes = plot_transfer_functions([response(h)], labels=["fixed"], phases=[phase],
                                        title="tf")
    assert len(axes) == 2
    magnitude, phase_ax = axes
    assert magnitude.get_yscale() == "log" and "phase" in phase_ax.get_ylabel()
    drawn = phase_ax.get_lines()[0].get_ydata()
    np.testing.assert_allclose(drawn, phase)
    plt.close(fig)
    fig, ax = plot_transfer_functions([response(h)], phases=[None])
    assert len(fig.axes) == 1         # no phase known: magnitude only
    plt.close(fig)


def test_a_phase_coordinate_gives_the_phase_panel_in_degrees():
    h = resonance()
    with_phase = response(h).assign_coords(
        phase=("frequency", -np.arctan2(FREQUENCY, 1.3), {"units": "rad"}))
    fig, axes = plot_transfer_functions([with_phase, response(h)])
    assert len(axes) == 2
    np.testing.assert_allclose(axes[1].get_lines()[0].get_ydata(),
                               -np.degrees(np.arctan2(FREQUENCY, 1.3)))
    plt.close(fig)
