"""The running track's speed-dependent integration step (multibody.running.production_time_step_s).

The rule comes from the 11 mph convergence study (data/running.toml ``max_advance_per_step_m``,
benchmarks/README.md): the seat engagement is decided once per step, so the step is chosen such
that the track advances at most ``max_advance_per_step_m`` per step.  Exact checks (integer
arithmetic of the rule), no simulation.
"""
import math

import pytest

from continuum.shared.errors import TrackvibError
from continuum.shared.params import MPH
from multibody import running as rn


@pytest.fixture(scope="module")
def p():
    """The seat engagement's parameters: the rule applies to it only (the contact engagement runs
    at ``time_step_s`` at every speed, test_contact_engagement_keeps_the_data_step)."""
    return rn.load_running_parameters().replace(engagement="seats")


def test_step_is_the_data_step_up_to_the_advance_limit(p):
    v_limit = p.max_advance_per_step_m / p.time_step_s
    for v in (0.5 * MPH, 1.43 * MPH, 5.0 * MPH, v_limit):
        assert rn.production_time_step_s(p, v) == p.time_step_s


def test_step_halves_above_and_bounds_the_advance(p):
    # at 11 mph (the bump course) the 5e-4 s step advances 2.46 mm: the rule halves it
    assert rn.production_time_step_s(p, 11.0 * MPH) == pytest.approx(p.time_step_s / 2, rel=0, abs=0)
    for v_mph in (5.6, 7.0, 11.0, 11.2, 15.0, 25.0):
        v = v_mph * MPH
        h = rn.production_time_step_s(p, v)
        n = round(p.time_step_s / h)
        assert math.isclose(p.time_step_s / n, h, rel_tol=1e-15)
        assert v * h <= p.max_advance_per_step_m * (1 + 1e-9)          # the bound holds ...
        assert v * p.time_step_s / (n - 1) > p.max_advance_per_step_m  # ... with the fewest steps


def test_contact_engagement_keeps_the_data_step_at_every_speed():
    p = rn.load_running_parameters().replace(engagement="contact")
    for v_mph in (1.43, 5.6, 11.0, 25.0):
        assert rn.production_time_step_s(p, v_mph * MPH) == p.time_step_s


def test_bad_speed_is_refused(p):
    with pytest.raises(TrackvibError, match="speed"):
        rn.production_time_step_s(p, 0.0)


def test_contact_engagement_keeps_the_data_step(p):
    # the rule is the seat engagement's (decided once per step); the contact engagement was
    # converged at time_step_s at 11 mph (benchmarks/README.md)
    c = p.replace(engagement="contact")
    assert rn.production_time_step_s(c, 11.0 * MPH) == c.time_step_s


def test_newton_tolerance_per_engagement(p):
    # the contact runs at data/running.toml newton_relative_tolerance (1e-4: the steady amplitudes
    # moved <= 0.01 % against 1e-6); the seats keep seat_newton_relative_tolerance (1e-6: 1e-4 moved
    # their 11 mph amplitudes by 8 %)
    c = p.replace(engagement="contact")
    assert rn.newton_relative_tolerance(c) == c.newton_relative_tolerance == 1e-4
    assert rn.newton_relative_tolerance(p) == p.seat_newton_relative_tolerance == 1e-6
    with pytest.raises(TrackvibError, match="newton_relative_tolerance"):
        c.replace(newton_relative_tolerance=0.0)
