"""The canonical excitations of comparisons/cases.py: read once from data/, used by the CLI and the studies."""
import numpy as np
import pytest

from comparisons import cases
from comparisons.cli import build_parser
from comparisons.studies import forced
from continuum.shared import metrics
from continuum.shared.tables import table


def test_fig8_grid_and_peak_rule():
    f = cases.fig8_frequencies_hz()
    assert f[0] == 0.0 and f[-1] == 14.0 and f.size == 1401
    assert cases.fig8_frequencies_hz(quick=True).size == 281
    assert cases.fig8_peak is metrics.refined_peak
    np.testing.assert_array_equal(forced.fig8_frequencies(True), cases.fig8_frequencies_hz(quick=True))


def test_fig9_speeds():
    v = cases.fig9_speeds_mph()
    assert (v[0], v[-1], v.size) == (0.2, 7.0, 281)
    assert cases.fig9_speeds_mph("multibody").size == 14
    assert forced.FIG9_MULTIBODY_SWEEP_MPH == tuple(float(x) for x in np.linspace(0.5, 7.0, 8))


def test_bump_course_and_tension_sweep():
    assert cases.bump_duration_s() == 90.0 and cases.bump_sample_rate_hz() == 200.0
    ts = table("test_span.toml", "test_span")
    t = cases.tension_sweep_n()
    assert t[0] == ts["tension_min_n"] and t[-1] == ts["tension_max_n"] and t.size == 5


@pytest.mark.parametrize("command, key, value", [
    (["frf", "--model", "continuum"], "amplitude", 0.0305),
    (["frf", "--model", "continuum"], "damping", 0.05),
    (["frf", "--model", "continuum"], "points", 1401),
    (["frf", "--model", "continuum"], "modes", 8),
    (["polygonal", "--model", "continuum"], "vmin_mph", 0.2),
    (["polygonal", "--model", "continuum"], "vmax_mph", 7.0),
    (["bump", "--model", "continuum"], "duration", 90.0),
    (["bump", "--model", "continuum"], "sample_rate", 200.0),
])
def test_cli_defaults_are_the_canonical_cases(command, key, value):
    # the contract's defaults (shared/notes/cli.md), now read from data/
    assert getattr(build_parser().parse_args(command), key) == value
