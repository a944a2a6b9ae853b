"""The multibody pieces built once: the bushing join, the tensioner iteration, the wheel builder.

Tolerances: the join identity is exact (the same connectors in the same order: equal stiffness
matrices to round-off, 1e-9 relative); the tensioner tests use closed-form tension laws.
"""
import numpy as np
import pytest

import exudyn as exu

from continuum.shared.errors import TrackvibError
from continuum.shared.params import load_track
from continuum.shared.tables import Table
from multibody import chain as ch
from multibody import linear as li
from multibody import tensioner as tn
from multibody import wheels as wh


def _straight_chain(split: int | None, kt: float, n: int = 6, pitch: float = 0.2):
    """n pitches along x between two ground pins: one chain, or two chains joined at pin ``split``."""
    track = load_track()
    pins = np.column_stack([pitch * np.arange(n + 1), np.zeros(n + 1)])
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    bushing = ch.bushing_from_track(track, pitch, kt)
    if split is None:
        chains = [ch.add_chain(mbs, pins, track, bushing, gravity_m_s2=0.0)]
    else:
        chains = [ch.add_chain(mbs, pins[:split + 1], track, bushing, gravity_m_s2=0.0),
                  ch.add_chain(mbs, pins[split:], track, bushing, gravity_m_s2=0.0)]
        ch.join_chains(mbs, chains[0], chains[1], ch.joint_bushing(track, pitch, pitch, kt))
    ch.attach_pin_to_ground(mbs, chains[0], 0)
    ch.attach_pin_to_ground(mbs, chains[-1], chains[-1].n_pins - 1)
    mbs.Assemble()
    return sc, li.linearized_system(mbs)


@pytest.mark.parametrize("kt", [0.0, 800.0])
def test_joined_chains_are_the_single_chain(kt):
    # the circuit's segment joint is the chain's own bushing: two chains joined at a pin have
    # the stiffness matrix of one chain through that pin
    _, one = _straight_chain(None, kt)
    _, two = _straight_chain(3, kt)
    np.testing.assert_allclose(two.stiffness, one.stiffness, rtol=1e-9, atol=1e-9 * np.abs(one.stiffness).max())
    np.testing.assert_allclose(two.mass, one.mass, rtol=1e-12)


def test_joint_bushing_is_the_bushing_of_the_mean_pitch():
    track = load_track()
    b = ch.joint_bushing(track, 0.19, 0.21)
    assert b.radial_stiffness_n_per_m == 2.0 * track.ea_n / (0.19 + 0.21)
    assert b == ch.bushing_from_track(track, 0.2)


def _tensioner(**kw):
    base = dict(direction=(2.0, 0.0), travel_m=0.1, relative_tolerance=1e-6, max_iterations=8,
                span_tension_spread=0.1)
    return tn.Tensioner(**{**base, **kw})


def test_tensioner_secant_reaches_p0_and_reports_the_slope():
    t = _tensioner()
    assert t.direction == (1.0, 0.0)  # normalised
    calls = []

    def tension_at(d):  # a stiffening loop: T = 5e4 + 1e6 d + 2e7 d^2
        calls.append(d)
        return 5e4 + 1e6 * d + 2e7 * d * d

    r = tn.tension_to_target(tension_at, 6e4, 8e5, t)
    assert calls[0] == 0.0 and r.iterations == len(calls) - 1
    assert r.tension_n == pytest.approx(6e4, rel=1e-6)
    assert tension_at(r.offset_m) == pytest.approx(6e4, rel=1e-6)
    assert 1e6 < r.slope_n_per_m < 1e6 + 4e7 * r.offset_m  # a secant of the last two states
    # exact slope of a linear law: one move
    assert tn.tension_to_target(lambda d: 5e4 + 1e6 * d, 6e4, 1e6, t).iterations == 1


def test_tensioner_refuses_travel_and_non_convergence():
    with pytest.raises(TrackvibError, match="tensioner cannot reach P0"):
        tn.tension_to_target(lambda d: 5e4 + 1e6 * d, 6e4, 1e6, _tensioner(travel_m=1e-3))
    with pytest.raises(TrackvibError, match="cannot reach"):  # the start offset counts in the travel
        tn.tension_to_target(lambda d: 5e4 + 1e6 * d, 6e4, 1e6, _tensioner(), base_offset_m=0.095)
    with pytest.raises(TrackvibError, match="did not converge"):
        # a loop that saturates below P0
        tn.tension_to_target(lambda d: 5e4 + 9e3 * np.tanh(1e3 * d), 6e4, 1e6, _tensioner(max_iterations=3, travel_m=1e9))
    with pytest.raises(TrackvibError, match="spurious"):
        tn.check_span_tensions([6e4, 6e4, 4e4], 6e4, _tensioner())
    tn.check_span_tensions([6.1e4, 5.9e4], 6e4, _tensioner())


def test_tensioner_settings_come_from_data():
    from multibody import circuit as cc
    from multibody import running as rn
    for t in (tn.Tensioner.from_table(cc.load_circuit_multibody_defaults()), rn.load_running_parameters().tensioner):
        assert t.max_iterations >= 1 and t.travel_m > 0 and 0 < t.span_tension_spread < 1
    with pytest.raises(TrackvibError, match="tensioner_max_iterations"):
        tn.Tensioner.from_table(Table({"tensioner_direction": [1, 0]}, "x.toml", "x"))


def test_wheel_rotation_free_held_lockable():
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    gm = wh.ground_coordinate_markers(mbs)
    free = wh.add_wheel(mbs, (0.0, 0.0), 0.4, 1.0)
    held = wh.add_wheel(mbs, (1.0, 0.0), 0.4, 1.0, rotation="held", ground_markers=gm)
    lock = wh.add_wheel(mbs, (2.0, 0.0), 0.4, 1.0, rotation="lockable", ground_markers=gm)
    assert free.rotation is None and len(free.axle) == 2
    assert mbs.GetObject(held.rotation)["activeConnector"] and not mbs.GetObject(lock.rotation)["activeConnector"]
    np.testing.assert_array_equal(lock.centre, [2.0, 0.0])
    with pytest.raises(TrackvibError, match="rotation"):
        wh.add_wheel(mbs, (0.0, 0.0), 0.4, 1.0, rotation="spinning")
