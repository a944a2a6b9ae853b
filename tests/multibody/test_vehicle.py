"""Pitch-plane vehicle (multibody/vehicle.py): statics, natural frequencies, roadarm histories.

Reference checks against hand calculations from the spring rates and the geometry
(:func:`hand_hull_matrices`), identities of the output (derivatives consistent with the angles),
and a short run over the first obstacle with physically sized results.
"""
import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

from continuum.shared.errors import TrackvibError
from continuum.shared.params import load_bump_course
from multibody.vehicle import (RoadarmHistories, VehicleParameters, hand_hull_frequencies_hz, hand_static_sag_m,
                               load_vehicle, natural_frequencies_hz, plot_roadarm_histories, roadarm_histories,
                               roadarm_psd, static_state, suspension_rates_n_per_m)


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


@pytest.fixture(scope="module")
def short_run():
    """3 s over the first obstacle: the front wheel meets it at ~1.0 s, the rear one at ~2.0 s."""
    return roadarm_histories(duration_s=3.0, sample_rate_hz=1000.0, progress=False)


# ----------------------------------------------------------------------------- parameters
def test_parameters_are_consistent_with_the_geometry(vehicle):
    from continuum.shared.geometry import load_geometry

    geo = load_geometry()
    assert vehicle.station_count == len(geo.roadwheel_centres_m) == 7
    np.testing.assert_allclose(vehicle.roadwheel_centres_m, geo.roadwheel_centres_m)
    np.testing.assert_allclose(vehicle.roadarm_pivots_m[0], geo.roadarm_pivots_m[0])
    np.testing.assert_allclose(vehicle.roadarm_pivots_m[-1], geo.roadarm_pivots_m[1])
    assert vehicle.roadwheel_radius_m == geo.roadwheel_radius_m
    lengths = np.hypot(*vehicle.arm_vectors_m.T)
    np.testing.assert_allclose(lengths[[0, -1]], geo.roadarm_lengths_m, rtol=1e-12)
    assert np.all(vehicle.arm_signs == -1.0)  # trailing arms: wheel behind its pivot
    # an Abrams-class side: ~25 t of hull on 7 stations, ~1 Hz class suspension
    assert 20e3 < vehicle.hull_mass_kg < 30e3
    assert np.all(suspension_rates_n_per_m(vehicle) > 0)


def test_road_table_matches_the_exact_filter():
    """The per-step lookup table vs the exact envelope.  Heights: within step^2 c''/8 on the arcs
    (c'' <= (1 + m^2)^1.5 / R with m the steepest ramp) and within step x (slope jump)/4 within
    one grid step of the envelope's corners (concave ramp feet); slopes: within step x c'' away
    from the corners, which occupy a tiny fraction of the road."""
    from multibody.terrain import bump_course_profile
    from multibody.vehicle import RoadTable

    course = load_bump_course()
    prof = bump_course_profile(course, length_m=30.0, first_obstacle_m=2.0)
    radius, step = 0.32, 1e-3
    table = RoadTable(prof, radius, -1.0, 30.0, step_m=step)
    x = np.random.default_rng(3).uniform(0.0, 29.0, 20000)
    h_exact, s_exact = prof.filtered_height_and_slope(x, radius)
    h, s = table.lookup(x)
    ramp = max(course.obstacle_heights_m) / course.obstacle_ramp_length_m
    curvature = (1 + ramp ** 2) ** 1.5 / radius
    smooth = np.abs(s - s_exact) < step * curvature
    assert smooth.mean() > 0.995
    assert np.max(np.abs(h - h_exact)[smooth]) < step ** 2 * curvature / 8 + 1e-12
    assert np.max(np.abs(h - h_exact)) < step * ramp / 4 + 1e-12
    hc, sc = table.lookup_complex(x)
    np.testing.assert_array_equal(hc, h)
    np.testing.assert_allclose(sc, s, atol=1e-14)


# ----------------------------------------------------------------------------- statics
def test_static_equilibrium_is_the_geometry(vehicle):
    """The preloads make the geometry the static state: zero motion, equal wheel loads that
    carry the whole weight; a perturbed start returns to it."""
    st = static_state(vehicle)
    assert abs(st["hull_bounce_m"]) < 1e-9 and abs(st["hull_pitch_rad"]) < 1e-9
    assert np.max(np.abs(st["alpha_rad"])) < 1e-9
    np.testing.assert_allclose(st["wheel_loads_n"], vehicle.static_wheel_load_n, rtol=1e-9)
    weight = (vehicle.hull_mass_kg + vehicle.station_count * vehicle.station_mass_kg) * vehicle.gravity_m_s2
    assert np.sum(st["wheel_loads_n"]) == pytest.approx(weight, rel=1e-9)
    moved = static_state(vehicle, hull_start_offset=(0.01, 0.003))
    assert abs(moved["hull_bounce_m"]) < 1e-8 and abs(moved["hull_pitch_rad"]) < 1e-8


def test_static_sag_matches_hand_calculation(vehicle):
    """Hull sinkage under 0.2 % extra weight vs sum of station rates (torsion bar through the
    horizontal lever, load term of the preloaded arm, contact in series).  Tolerance 1 %: the hand
    model is linear (the arm rotates by ~1 mrad here, changing the rates by ~0.1 %) and puts the
    load terms on rigid ground."""
    force = 0.002 * vehicle.hull_mass_kg * vehicle.gravity_m_s2
    st = static_state(vehicle, extra_hull_force_n=force)
    sag_hand, _ = hand_static_sag_m(vehicle, force)
    assert -st["hull_bounce_m"] == pytest.approx(sag_hand, rel=0.01)
    # the torsion bars alone (no load term) would be 40 % stiffer: the check can tell them apart
    k_bars = np.sum(1.0 / (vehicle.arm_vectors_m[:, 0] ** 2 / vehicle.torsion_stiffness_nm_per_rad
                           + 1.0 / vehicle.contact_stiffness_n_per_m))
    assert abs(force / k_bars - sag_hand) / sag_hand > 0.2


def test_natural_frequencies_match_hand_calculation(vehicle):
    """Lowest exudyn eigenfrequencies (linearised at the static state) vs the 2-dof hull model
    (bounce, pitch) and the wheel-hop of one arm on a fixed hull.  Tolerance 0.5 % for the hull
    (neglected: vertical station inertia ~0.01 %, contact compliance inside the load terms, pin
    compliance 1e9 N/m) and 1 % for the hop (hull motion and neighbouring arms neglected)."""
    freqs = natural_frequencies_hz(vehicle, count=3)
    hand = hand_hull_frequencies_hz(vehicle)
    np.testing.assert_allclose(np.sort(freqs[:2]), np.sort([hand["bounce_hz"], hand["pitch_hz"]]), rtol=5e-3)
    assert 0.5 < hand["pitch_hz"] < hand["bounce_hz"] < 1.5  # heavy tracked vehicle: ~1 Hz
    # wheel hop: arm rotation beta, inertia m l^2 + J, stiffness k_theta + N r_y + k_c r_x^2
    r = vehicle.arm_vectors_m[0]
    inertia = vehicle.station_mass_kg * (r @ r) + vehicle.station_inertia_kg_m2
    stiffness = (vehicle.torsion_stiffness_nm_per_rad + vehicle.static_arm_load_n * r[1]
                 + vehicle.contact_stiffness_n_per_m * r[0] ** 2)
    hop_hz = math.sqrt(stiffness / inertia) / (2 * math.pi)
    assert freqs[2] == pytest.approx(hop_hz, rel=0.01)


def test_free_vibration_reproduces_the_linearised_frequencies(vehicle):
    """Time integration vs eigenvalues (two independent exudyn paths): undamped vehicle released
    from a 1 cm hull offset along each hand-calculated mode shape; the frequency from the zero
    crossings of bounce / pitch over 12 s matches the linearised one within 0.5 % (amplitude
    effects of the 1 cm offset, crossing-count resolution, wheel-hop ripple from the rigid start)."""
    import scipy.linalg

    from multibody.vehicle import build_vehicle, hand_hull_matrices, simulate

    undamped = dataclasses.replace(vehicle, damper_rates_nm_s_per_rad=(0.0,) * vehicle.station_count,
                                   contact_damping_n_s_per_m=0.0)
    freqs = np.sort(natural_frequencies_hz(undamped, count=2))
    stiff, mass = hand_hull_matrices(undamped)
    _, vecs = scipy.linalg.eigh(stiff, mass)  # ascending: pitch-dominated, then bounce-dominated
    for j, expected in enumerate(freqs):
        shape = vecs[:, j] / np.max(np.abs(vecs[:, j] * [1.0, 2.5]))  # 1 cm at the hull ends
        hist = simulate(build_vehicle(undamped, None, hull_start_offset=tuple(0.01 * shape)), 12.0, 1000.0)
        y = hist.hull_pitch_rad if j == 0 else hist.hull_bounce_m
        y = y - y.mean()
        i = np.nonzero(np.diff(np.sign(y)))[0]
        crossings = hist.time_s[i] - y[i] * (hist.time_s[i + 1] - hist.time_s[i]) / (y[i + 1] - y[i])
        measured = (crossings.size - 1) / (2.0 * (crossings[-1] - crossings[0]))
        assert measured == pytest.approx(expected, rel=5e-3)


# ----------------------------------------------------------------------------- histories
def test_short_run_over_one_obstacle_is_physical(short_run, vehicle):
    course = load_bump_course()
    h = short_run
    assert isinstance(h, RoadarmHistories)
    assert h.time_s.size == 3001 and h.time_s[0] == 0.0 and h.time_s[-1] == pytest.approx(3.0)
    for name in ("alpha_front_rad", "alpha_rear_rad", "alpha_front_accel_rad_s2", "hull_bounce_m"):
        assert np.all(np.isfinite(getattr(h, name)))
    # at rest until the front wheel reaches the obstacle (the filter lifts it ~0.1 m early)
    t_front = vehicle.first_obstacle_m / course.speed_m_s
    quiet = h.time_s < t_front - 0.1 / course.speed_m_s
    assert np.max(np.abs(h.station_alpha_rad[quiet])) < 1e-9
    # the front wheel goes UP relative to the hull first (sign convention alpha > 0 = wheel up)
    i_first = np.argmax(np.abs(h.alpha_front_rad) > 1e-3)
    assert h.alpha_front_rad[i_first] > 0
    # physically sized: of the order of obstacle height / horizontal arm lever (0.11 m / 0.39 m)
    scale = course.obstacle_heights_m[0] / abs(vehicle.arm_vectors_m[0, 0])
    peak = np.max(np.abs(h.alpha_front_rad))
    assert 0.3 * scale < peak < 2.0 * scale
    assert 0.3 * scale < np.max(np.abs(h.alpha_rear_rad)) < 2.0 * scale
    assert 0.0 < h.max_jounce_m < h.jounce_travel_m
    assert np.max(np.abs(h.hull_bounce_m)) < course.obstacle_heights_m[0]


def test_derivatives_are_consistent_with_the_angles(short_run):
    """alpha_dot and alpha_ddot are the integrator's velocities and accelerations: integrating them
    (trapezoid, sampling = step) must give back alpha and alpha_dot, and central differences of
    alpha must give alpha_dot.  Tolerances: 1e-4 / 1e-3 of the peak for the integrals (the
    generalized-alpha update is trapezoidal up to gamma - 1/2 = O(1 - rho_inf)); 1 % RMS for
    the first difference, 5 % RMS for the second (the filtered road has slope jumps at concave
    corners, where alpha_ddot jumps)."""
    h = short_run
    dt = h.time_s[1] - h.time_s[0]
    for a, v, acc in ((h.alpha_front_rad, h.alpha_front_rate_rad_s, h.alpha_front_accel_rad_s2),
                      (h.alpha_rear_rad, h.alpha_rear_rate_rad_s, h.alpha_rear_accel_rad_s2)):
        assert np.max(np.abs(a - cumulative_trapezoid(v, h.time_s, initial=0.0))) < 1e-4 * np.max(np.abs(a))
        assert np.max(np.abs(v - cumulative_trapezoid(acc, h.time_s, initial=0.0))) < 1e-3 * np.max(np.abs(v))
        rms = lambda x: float(np.sqrt(np.mean(x ** 2)))
        assert rms(np.gradient(a, dt) - v) < 0.01 * rms(v)
        assert rms(np.gradient(v, dt) - acc) < 0.05 * rms(acc)


def test_frame_psd_and_plot(short_run):
    frame = short_run.to_frame()
    assert frame.index.name == "time_s" and len(frame) == short_run.time_s.size
    for col in ("alpha_front_rad", "alpha_rear_rad", "alpha_front_rate_rad_s", "alpha_rear_accel_rad_s2",
                "hull_bounce_m", "hull_pitch_rad", "alpha_station7_rad"):
        assert col in frame.columns
    np.testing.assert_array_equal(frame["alpha_station7_rad"].to_numpy(), short_run.alpha_rear_rad)
    fig = plot_roadarm_histories(short_run)
    assert len(fig.axes) == 2


def test_psd_of_a_known_sinusoid(short_run):
    """Welch PSD of alpha = A sin(2 pi f0 t): peak at f0, integral = A^2 / 2 (Parseval; 2 %)."""
    t = np.arange(0.0, 60.0, 1e-3)
    amp, f0 = 0.05, 1.3
    sine = amp * np.sin(2 * np.pi * f0 * t)
    synthetic = dataclasses.replace(short_run, time_s=t, alpha_front_rad=sine, alpha_rear_rad=0.5 * sine)
    f, pf, pr = roadarm_psd(synthetic, segment_s=10.0)
    assert f[np.argmax(pf)] == pytest.approx(f0, abs=0.1)
    assert np.trapezoid(pf, f) == pytest.approx(amp ** 2 / 2, rel=0.02)
    assert np.trapezoid(pr, f) == pytest.approx((0.5 * amp) ** 2 / 2, rel=0.02)


def test_symbolic_and_python_contact_agree(vehicle):
    """The C++ (symbolic) contact law is the Python one: identical histories over the first impact."""
    from multibody.terrain import bump_course_profile
    from multibody.vehicle import build_vehicle, simulate

    course = load_bump_course()
    prof = bump_course_profile(course, length_m=20.0, first_obstacle_m=vehicle.first_obstacle_m)
    runs = [simulate(build_vehicle(vehicle, prof, speed_m_s=course.speed_m_s, duration_s=1.5, symbolic_contact=s), 1.5)
            for s in (True, False)]
    assert np.max(np.abs(runs[0].alpha_front_rad)) > 0.05  # the front wheel has hit the obstacle
    np.testing.assert_allclose(runs[0].station_alpha_rad, runs[1].station_alpha_rad, rtol=0, atol=1e-12)


def test_progress_bar_goes_to_stderr(capsys):
    roadarm_histories(duration_s=0.05, progress=True)
    out = capsys.readouterr()
    assert out.out == "" and "vehicle bump run" in out.err
    roadarm_histories(duration_s=0.05, progress=False)
    assert capsys.readouterr().err == ""


# ----------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("kwargs, match", [({"duration_s": -1.0}, "duration_s"), ({"duration_s": 0.0}, "duration_s"),
                                           ({"sample_rate_hz": 0.0}, "sample_rate_hz"),
                                           ({"duration_s": 0.001, "sample_rate_hz": 10.0}, "samples")])
def test_bad_run_input_raises(kwargs, match):
    with pytest.raises(TrackvibError, match=match):
        roadarm_histories(progress=False, **kwargs)


@pytest.mark.parametrize("field, value", [("hull_mass_kg", -1.0), ("torsion_stiffness_nm_per_rad", 0.0),
                                          ("contact_stiffness_n_per_m", float("nan")), ("spectral_radius", 1.5),
                                          ("time_step_s", 0.0), ("damper_rates_nm_s_per_rad", (1.0, 2.0)),
                                          ("roadarm_pivots_m", ((0.0, 0.5),))])
def test_bad_vehicle_parameters_raise(vehicle, field, value):
    with pytest.raises(TrackvibError):
        dataclasses.replace(vehicle, **{field: value})


def test_bad_speed_raises():
    course = dataclasses.replace(load_bump_course(), speed_mph=0.0)
    with pytest.raises(TrackvibError, match="speed"):
        roadarm_histories(course, duration_s=1.0, progress=False)


# ----------------------------------------------------------------------------- convergence (slow)
def test_time_step_convergence(vehicle):
    """Halving the integration step (data/vehicle.toml [solver]) changes the peak roadarm angles of
    a 20 s bump run by < 1 % and the histories by < 2 % RMS."""
    runs = [roadarm_histories(duration_s=20.0, progress=False, params=dataclasses.replace(vehicle, time_step_s=h))
            for h in (vehicle.time_step_s, vehicle.time_step_s / 2)]
    rms = lambda x: float(np.sqrt(np.mean(x ** 2)))
    for name in ("alpha_front_rad", "alpha_rear_rad"):
        coarse, fine = getattr(runs[0], name), getattr(runs[1], name)
        assert np.max(np.abs(coarse)) == pytest.approx(np.max(np.abs(fine)), rel=0.01)
        assert rms(coarse - fine) < 0.02 * rms(fine)
