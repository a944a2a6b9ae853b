"""The Fig 7 analog draws the requested modes on the geometry (or unrolled) and never fails on 0 modes."""
from continuum import modes
from continuum.shared import params
from continuum.plots import plot_circuit_modes


def test_circuit_plot_on_geometry_and_unrolled():
    m = modes.circuit_modes(params.load_circuit(), 12.0)
    fig = plot_circuit_modes(m, n=3)
    assert len(fig.axes) == 3
    assert "3.705" in fig.axes[0].get_title() and "span 3" in fig.axes[0].get_title()
    assert fig.axes[0].get_aspect() == 1.0  # drawn to scale on the track geometry
    fig = plot_circuit_modes(m, n=20, unrolled=True)
    assert len(fig.axes) == m.n_modes  # n is capped at the available modes


def test_plot_without_modes():
    m = modes.circuit_modes(params.load_circuit(), 1.0)
    assert m.n_modes == 0
    fig = plot_circuit_modes(m)
    assert len(fig.axes) == 1
