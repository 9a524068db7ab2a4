"""rotorjax.plot.uq: bands, histogram and Sobol' bars from arrays (what they draw is checked)."""
import numpy as np
import pytest

from rotorjax.plot import plot_bode_bands, plot_campbell_bands, plot_histogram, plot_sobol


def test_uq_plots_draw_the_data():
    import matplotlib.pyplot as plt
    rng = np.random.default_rng(0)
    speeds = np.linspace(0, 100, 11)
    wd = (np.array([50.0, 120.0])[None, None, :] * (1 + 0.1 * rng.normal(size=(200, 1, 1)))
          + 0.1 * speeds[None, :, None])
    result = np.zeros(200, int)
    result[0] = 7
    wd[0] = np.nan                                     # a failed sample: left out, no NaN drawn
    ax = plot_campbell_bands(speeds, wd, result)
    med = ax.lines[0].get_ydata()
    np.testing.assert_allclose(med, np.median(wd[1:, :, 0], axis=0))
    assert len(ax.collections) == 2 and np.all(np.isfinite(ax.collections[0].get_paths()[0].vertices))
    ax = plot_bode_bands(speeds, np.abs(wd[:, :, 0]) * 1e-6, result)
    assert ax.get_yscale() == "log"
    ax = plot_histogram(wd[:, 0, 0], result, threshold=45.0)
    assert "P(below) = %.3g" % np.mean(wd[1:, 0, 0] < 45.0) in ax.get_legend().get_texts()[0].get_text()
    ax = plot_sobol([0.7, 0.2], [0.75, 0.25], ["k", "m"])
    assert [p.get_height() for p in ax.patches] == [0.7, 0.2, 0.75, 0.25]
    with pytest.raises(ValueError, match="names"):
        plot_sobol([0.7, 0.2], [0.75, 0.25], ["k"])
    plt.close("all")
