"""Chain builder checks: hand-checkable identities of the pin-jointed bushing chain.

Tolerances: exact identities of the assembled model (rigid-body modes, connector forces of a
prescribed geometry) are checked to 1e-9 relative (round-off of exudyn's residual evaluation).
"""
import math

import numpy as np
import pytest

import exudyn as exu

from continuum.shared.errors import TrackvibError
from continuum.shared.params import load_track
from multibody import chain as ch
from multibody import linear as li


def _ring(n=12, radius=0.5, kt=1000.0, rest=None):
    track = load_track()
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    pins = np.column_stack([radius * np.cos(a), radius * np.sin(a)])
    ell = 2 * radius * math.sin(math.pi / n)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    bushing = ch.bushing_from_track(track, ell, bending_stiffness_nm_per_rad=kt)
    chain = ch.add_chain(mbs, pins, track, bushing, closed=True, gravity_m_s2=0.0, bending_rest_angle_rad=rest)
    mbs.Assemble()
    return SC, mbs, chain


def test_bushing_from_track_gives_ea_over_pitch():
    track = load_track()
    b = ch.bushing_from_track(track, 0.2)
    assert b.radial_stiffness_n_per_m == pytest.approx(track.ea_n / 0.2, rel=1e-15)
    assert b.bending_stiffness_nm_per_rad == ch.load_bushing_defaults()["bending_stiffness_nm_per_rad"]
    assert ch.bushing_from_track(track, 0.2, stiffness_factor=1e4).radial_stiffness_n_per_m == pytest.approx(
        1e4 * track.ea_n / 0.2)


def test_free_ring_has_three_rigid_body_modes_and_no_stress_when_rest_angle_matches():
    n = 12
    SC, mbs, chain = _ring(n=n, rest=2 * np.pi / n)
    modes = li.linear_modes(li.linearized_system(mbs))
    w = modes.frequencies_hz
    # x, y translation + rotation of the whole ring; round-off floor: omega^2 ~ eps * max(omega^2)
    assert np.all(w[:3] < 1e-4 * w[3])
    assert w[3] > 1.0
    for obj in list(chain.bending_springs.values()) + list(chain.bushings.values()):
        assert np.all(np.abs(mbs.GetObjectOutput(obj, exu.OutputVariableType.Force)) < 1e-6)
    assert len(chain.bushings) == n and len(chain.bending_springs) == n


def test_bending_spring_moment_is_kt_times_relative_angle():
    # ring with straight rest angle: each spring carries k_t * 2 pi / N (incl. the closing pin 0)
    n, kt = 10, 750.0
    SC, mbs, chain = _ring(n=n, kt=kt, rest=0.0)
    for obj in chain.bending_springs.values():
        assert mbs.GetObjectOutput(obj, exu.OutputVariableType.Force) == pytest.approx(kt * 2 * np.pi / n, rel=1e-9)


def test_pin_positions_round_trip_and_pin_markers():
    track = load_track()
    x = np.linspace(0.0, 1.0, 6)
    pins = np.column_stack([x, 0.1 * x ** 2])
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    chain = ch.add_chain(mbs, pins, track, ch.bushing_from_track(track, 0.2))
    mbs.Assemble()
    # reference chords are not all equal to the mean pitch, so inner pins sit between pitch ends
    assert chain.n_pitches == 5 and chain.n_pins == 6
    np.testing.assert_allclose(chain.pin_positions(mbs)[[0, -1]].sum(axis=0),
                               chain.pin_positions_reference()[[0, -1]].sum(axis=0), atol=1e-12)
    assert chain.pin_marker(5) == chain.right_markers[4]
    assert chain.pin_marker(0) == chain.left_markers[0]
    assert chain.pin_marker(3, "right") == chain.right_markers[2]
    with pytest.raises(TrackvibError):
        chain.pin_marker(6)
    assert not chain.bending_springs  # k_t = 0 default: no bending springs


def test_bad_input_names_the_parameter():
    track = load_track()
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    with pytest.raises(TrackvibError, match="pitches"):
        ch.add_chain(mbs, [[0, 0], [1, 0]], track, ch.bushing_from_track(track, 1.0))
    with pytest.raises(TrackvibError, match="bending stiffness"):
        ch.bushing_from_track(track, 0.2, bending_stiffness_nm_per_rad=-1.0)
    with pytest.raises(TrackvibError, match="pitch_length_m"):
        ch.bushing_from_track(track, 0.0)
    with pytest.raises(TrackvibError, match="static solve"):
        SC2, mbs2, _ = _ring()      # a free ring has no static solution (singular stiffness)
        li.solve_statics(mbs2)


@pytest.mark.parametrize("closed", [False, True])
def test_pin_jacobian_is_the_derivative_of_pin_positions(closed):
    # central differences of the exact (nonlinear) pin positions; step 1e-6 rad/m -> O(h^2) = 1e-12
    if closed:
        SC, mbs, chain = _ring(n=9, rest=2 * np.pi / 9)
    else:
        track = load_track()
        x = np.linspace(0.0, 1.0, 6)
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        chain = ch.add_chain(mbs, np.column_stack([x, 0.2 * np.sin(3 * x)]), track, ch.bushing_from_track(track, 0.2))
        mbs.Assemble()
    rng = np.random.default_rng(4)
    q0 = rng.normal(scale=1e-2, size=mbs.systemData.ODE2Size())
    dq = rng.normal(size=len(q0))
    h = 1e-6
    numeric = (chain.pin_positions(mbs, coordinates=q0 + h * dq) - chain.pin_positions(mbs, coordinates=q0 - h * dq)) / (2 * h)
    mbs.systemData.SetODE2Coordinates(q0, exu.ConfigurationType.Current)
    for pin in range(chain.n_pins):
        np.testing.assert_allclose(chain.pin_jacobian(mbs, pin) @ dq, numeric[pin], atol=1e-8)


def test_moving_point_follows_its_prescribed_history():
    # the CoordinateConstraint holds the point on u(t) exactly (index-3 constraint): 1e-12 m
    import exudyn.itemInterface as ei
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    point = ch.add_moving_point(mbs, [1.0, 2.0])
    sensor = mbs.AddSensor(ei.SensorNode(nodeNumber=point.node, storeInternal=True, writeToFile=False,
                                         outputVariableType=exu.OutputVariableType.Coordinates))
    mbs.Assemble()
    point.prescribe(mbs, displacement_x=lambda t: 0.01 * math.sin(10 * t))
    point.set_offset(mbs, [0.0, -0.003])
    mbs.Assemble()
    s = li.quiet_settings(exu.SimulationSettings())
    s.timeIntegration.endTime = 0.5
    s.timeIntegration.numberOfSteps = 100
    with li.quiet_exudyn():
        assert mbs.SolveDynamic(s)
    data = np.asarray(mbs.GetSensorStoredData(sensor))
    np.testing.assert_allclose(data[:, 1], 0.01 * np.sin(10 * data[:, 0]), atol=1e-12)
    np.testing.assert_allclose(data[1:, 2], -0.003, atol=1e-12)
