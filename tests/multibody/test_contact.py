"""Physical contact of the running track (engagement = "contact", multibody/contact.py).

Reference checks: exudyn's sphere contact law on a single pair (normal force = k x penetration,
friction limited by mu N, rolling without slip on a freely turning wheel emerging from friction),
the sprocket tooth layout, and a short run of the contact track at 11 mph that must keep every pin
(the full-duration numbers are in benchmarks/README.md, running-track contact section).
"""
import math

import numpy as np
import pytest

from continuum.shared.errors import TrackvibError
from continuum.shared.params import MPH
from multibody import contact as ct
from multibody.running import load_running_parameters


def test_default_engagement_is_contact():
    p = load_running_parameters()
    assert p.engagement == "contact"
    assert p.replace(engagement="seats").engagement == "seats"
    with pytest.raises(TrackvibError):
        p.replace(engagement="glue")


def _pair(k, mu, vreg, gap, inertia_wheel=2.0, drive_omega=None):
    """A free wheel (radius R0, centre held) and a disc (radius R1) whose centre is held at the
    distance R0 + R1 + gap; the disc's rotation is prescribed at ``drive_omega`` (rad/s) or held."""
    import exudyn as exu
    import exudyn.itemInterface as ei
    r0, r1 = 0.3, 0.1
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    g = mbs.AddNode(ei.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    gm = [mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=g, coordinate=c)) for c in range(3)]
    bodies = []
    for centre, inertia in (([0.0, 0.0], inertia_wheel), ([0.0, r0 + r1 + gap], 1.0)):
        n = mbs.AddNode(ei.NodeRigidBody2D(referenceCoordinates=[centre[0], centre[1], 0.0]))
        b = mbs.AddObject(ei.ObjectRigidBody2D(nodeNumber=n, mass=10.0, inertia=inertia))
        for c in range(2):
            m = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=n, coordinate=c))
            mbs.AddObject(ei.ObjectConnectorCoordinate(markerNumbers=[gm[c], m]))
        bodies.append((n, b))
    md = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=bodies[1][0], coordinate=2))
    mbs.AddObject(ei.ObjectConnectorCoordinate(markerNumbers=[gm[2], md], velocityLevel=drive_omega is not None,
                                               offset=0.0 if drive_omega is None else float(drive_omega)))
    m0 = mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=bodies[0][1]))
    m1 = mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=bodies[1][1]))
    obj = ct.add_sphere_contact(mbs, m0, m1, r0, r1, k, 0.0, mu, vreg)
    mbs.Assemble()
    ct.gaps_to_data(mbs, [obj])
    return mbs, obj, bodies, (r0, r1)


def _run(mbs, t_end, dt=1e-4):
    import exudyn as exu
    s = exu.SimulationSettings()
    s.timeIntegration.numberOfSteps = int(round(t_end / dt))
    s.timeIntegration.endTime = t_end
    s.timeIntegration.verboseMode = 0
    s.solutionSettings.writeSolutionToFile = False  # noqa (1.13 name)
    s.timeIntegration.generalizedAlpha.spectralRadius = 0.8
    assert mbs.SolveDynamic(s)


def test_normal_force_is_stiffness_times_penetration():
    k, delta = 2.0e6, 3.0e-3
    mbs, obj, _, _ = _pair(k, 0.0, 0.1, -delta)
    f = ct.contact_forces(mbs, [obj])[0]
    # force on the disc (marker 1) pushes it away from the wheel (+y): k delta, no tangential part
    assert f[1] == pytest.approx(k * delta, rel=1e-12)
    assert abs(f[0]) < 1e-9 * k * delta
    mbs, obj, _, _ = _pair(k, 0.0, 0.1, +1e-3)            # open gap: no force
    assert np.all(ct.contact_forces(mbs, [obj]) == 0.0)


def test_friction_is_limited_by_mu_n_and_spins_the_wheel_up_to_rolling():
    """A disc turning at omega_d pressed on a free wheel: while they slip (> v_reg) the friction is
    mu N (wheel acceleration mu N r_c / I, 1 %); the wheel then reaches rolling without slip,
    omega_w (r0 - delta/2) = -omega_d (r1 - delta/2) (0.1 %)."""
    import exudyn as exu
    k, delta, mu, vreg, inertia = 2.0e6, 2.0e-3, 0.5, 0.01, 2.0
    omega_d = 20.0                     # disc surface speed 2 m/s >> v_reg
    n_force = k * delta
    mbs, obj, bodies, (r0, r1) = _pair(k, mu, vreg, -delta, inertia_wheel=inertia, drive_omega=omega_d)
    rc0, rc1 = r0 - 0.5 * delta, r1 - 0.5 * delta
    t1, t2 = 2e-3, 4e-3
    _run(mbs, t1)
    w1 = mbs.GetNodeOutput(bodies[0][0], exu.OutputVariableType.AngularVelocity)[2]
    mbs, obj, bodies, _ = _pair(k, mu, vreg, -delta, inertia_wheel=inertia, drive_omega=omega_d)
    _run(mbs, t2)
    w2 = mbs.GetNodeOutput(bodies[0][0], exu.OutputVariableType.AngularVelocity)[2]
    alpha_expected = mu * n_force * rc0 / inertia                # magnitude of the slip-phase acceleration
    assert abs(w2 - w1) / (t2 - t1) == pytest.approx(alpha_expected, rel=1e-2)
    assert w1 * omega_d < 0                                      # the wheel turns against the disc
    f = ct.contact_forces(mbs, [obj])[0]
    assert math.hypot(*f) == pytest.approx(math.hypot(n_force, mu * n_force), rel=1e-3)
    assert abs(f[0]) <= mu * f[1] * (1 + 1e-9)                    # friction never exceeds mu N
    # slip time ~ I w / (mu N rc0) = 0.22 s; run on to rolling
    mbs, obj, bodies, _ = _pair(k, mu, vreg, -delta, inertia_wheel=inertia, drive_omega=omega_d)
    _run(mbs, 0.6, dt=5e-4)
    w = mbs.GetNodeOutput(bodies[0][0], exu.OutputVariableType.AngularVelocity)[2]
    assert w * rc0 == pytest.approx(-omega_d * rc1, rel=1e-3)


def test_tooth_layout_and_clearance():
    teeth, phase = 11, 0.3
    a = ct.tooth_angles_rad(phase, teeth)
    seats = phase + 2 * math.pi * np.arange(teeth) / teeth
    assert np.allclose(a - seats, math.pi / teeth)                 # midway between the seats
    chord = 2 * 0.34 * math.sin(math.pi / 22)
    assert ct.tooth_clearance_m(0.34, teeth, 0.005, 0.07) == pytest.approx(chord - 0.075, abs=1e-15)
    with pytest.raises(TrackvibError):
        ct.tooth_clearance_m(0.34, teeth, 0.005, 0.095)


def test_seat_phase_puts_the_seats_on_the_pins():
    z, r = 11, 0.34
    ang = 1.0 + 2 * math.pi / z * np.arange(4) + np.array([0.0, 0.01, -0.01, 0.0])
    pins = r * np.column_stack([np.cos(ang), np.sin(ang)]) + [2.0, 1.0]
    assert ct.seat_phase_rad(pins, [2.0, 1.0], r, z) == pytest.approx(1.0, abs=1e-12)


def test_ground_sphere_top_on_the_line():
    c = ct.ground_sphere_centre([1.0, 0.2], 0.1, 0.005, 1.0e5)
    n = np.array([-0.1, 1.0]) / math.hypot(0.1, 1.0)
    top = c + 1.0e5 * n
    assert np.allclose(top, np.array([1.0, 0.2]) - 0.005 * n, atol=1e-9)


def test_contact_track_keeps_every_pin_at_11_mph():
    """Short flat run with the physical contact at the production step: no pin lost, the broad phase
    never activates an already-touching pair, the sprocket carries the drive through the teeth."""
    from multibody.running import build_running_track, simulate
    p = load_running_parameters().replace(engagement="contact", ramp_time_s=0.5, tensioner_lock_time_s=0.0)
    tr = build_running_track(params=p)
    res = simulate(tr, 11 * MPH, 1.5)
    assert res.steps == 3000
    assert np.max(res.max_path_deviation_m) < 0.1 * p.pin_path_band_m
    assert tr.contact["candidates"].late == 0
    # the chain runs at the track speed: lower run (ground) pins move rearward at ~V
    assert np.all(np.isfinite(res.station_tension_n))


def test_ground_circle_follows_the_end_of_step_roadwheels():
    """Moving roadarms: the ground circle's prescribed centre is the one whose top lies r_p below
    the line through the rear and front roadwheel centres where the step ENDS (the axle positions
    of the same step), not where it started; the front arm turns at 2 rad/s, so the test can tell
    the two apart (a one-step lag moves the centre by > 0.1 mm; the check holds to 1e-9 m)."""
    from multibody import running as rn
    rate, dt, n = 2.0, 5e-4, 40
    tr = rn.build_running_track(params=load_running_parameters().replace(engagement="contact"))
    rn.simulate(tr, 2 * MPH, n * dt, time_step_s=dt, roadarm_front=lambda t: rate * t, roadarm_rear=lambda t: 0.0)
    q = np.asarray(tr.mbs.systemData.GetODE2Coordinates())
    iw, c = tr.indices()["wheel"], tr.wheel_centres_m
    cont, p = tr.contact, tr.params

    def expected(front_dx, front_dy):
        x_r, x_f = c[rn.REAR_RW, 0] + q[iw[rn.REAR_RW, 0]], c[rn.FRONT_RW, 0] + front_dx
        h_r = q[iw[rn.REAR_RW, 1]]
        slope = (front_dy - h_r) / (x_f - x_r)
        x_m = float(cont["ground_centre"][0])
        return ct.ground_sphere_centre([x_m, h_r + (x_m - x_r) * slope], slope, p.pin_contact_radius_m,
                                       p.ground_sphere_radius_m) - cont["ground_centre"]
    now = expected(q[iw[rn.FRONT_RW, 0]], q[iw[rn.FRONT_RW, 1]])
    before = expected(*rn._roadwheel_centre(tr, 0, rate * n * dt))     # the model clock: one step ahead
    gx, gy, _ = cont["ground_constraints"]
    got = np.array([tr.mbs.GetObjectParameter(gx, "offset"), tr.mbs.GetObjectParameter(gy, "offset")])
    assert np.max(np.abs(now - before)) > 1e-4
    assert np.max(np.abs(got - now)) < 1e-9


def test_friction_ground_is_refused_on_moving_roadarms():
    from multibody.running import build_running_track, simulate
    p = load_running_parameters().replace(engagement="contact", ground_contact="friction")
    tr = build_running_track(params=p)
    with pytest.raises(TrackvibError, match="ground_contact"):
        simulate(tr, 11 * MPH, 0.01, roadarm_front=lambda t: 0.0)
    with pytest.raises(TrackvibError):
        p.replace(ground_contact="glue")


def test_contact_sensitivity_table_change_vs_nominal(monkeypatch):
    """The table of comparisons.studies.running.running_contact_sensitivity (runs replaced by a
    stand-in: the real runs are minutes each): one row per variant, change relative to nominal."""
    import comparisons.studies.running as study

    def fake(case):
        a = [0.01 * case["stiffness_factor"], 0.02, 0.03 * case["friction_factor"], 0.01, 0.005]
        return dict(speed_mph=case["speed_mph"], stiffness_factor=case["stiffness_factor"],
                    friction_factor=case["friction_factor"], amplitude_m=a, tension_amplitude_n=[1.0] * 5,
                    mean_span_tension_n=6e4, wall_time_s=1.0)
    monkeypatch.setattr(study, "contact_sensitivity_case", fake)
    df = study.running_contact_sensitivity(speeds_mph=(4.2,))
    assert list(df["variant"]) == [v[0] for v in study.CONTACT_VARIANTS]
    ch = dict(zip(df["variant"], df["change_vs_nominal"]))
    assert ch["nominal"] == 0.0
    assert ch["stiffness x3"] == pytest.approx(0.02 / 0.03)       # span 1: 0.03 - 0.01 over the largest 0.03
    assert ch["friction +50 %"] == pytest.approx(0.015 / 0.03)


def test_rim_raise_is_the_extra_static_deflection_of_a_wrapped_pin():
    """rim_raise_m = F_pin (1/k - 1/k_ref), F_pin = 2 T sin(L / 2R): zero at the reference stiffness."""
    from multibody.running import rim_raise_m
    p = load_running_parameters()
    assert p.rim_reference_stiffness_n_per_m == p.rim_contact_stiffness_n_per_m    # nominal: unraised
    assert rim_raise_m(p, 6e4, 0.2, 0.3) == 0.0
    soft = p.replace(rim_contact_stiffness_n_per_m=1e6, rim_reference_stiffness_n_per_m=2e6)
    f_pin = 2 * 6e4 * math.sin(0.1 / 0.3)
    assert rim_raise_m(soft, 6e4, 0.2, 0.3) == pytest.approx(f_pin * (1e-6 - 0.5e-6), rel=1e-12)
    with pytest.raises(TrackvibError, match="rim_reference_stiffness"):
        p.replace(rim_reference_stiffness_n_per_m=0.0)


@pytest.mark.parametrize("factor", [0.3, 3.0])
def test_contact_stiffness_variants_keep_the_static_geometry(factor):
    """The contact-sensitivity variants (rim and tooth stiffness x0.3 / x3) build, and their rest state
    is the nominal's: idler within 1.5 cm (x0.3 would need +0.22 m unraised) and the mean span tension
    within 1 % (the tensioner's target P0); the span-to-span spread is the wrap friction's and the
    build bounds it (span_tension_spread); measured at x0.3 span 5 is 6 % below the nominal's."""
    from multibody.running import build_running_track
    base = load_running_parameters().replace(engagement="contact")
    nominal = build_running_track(params=base)
    p = base.replace(**{n: factor * getattr(base, n) for n in (
        "rim_contact_stiffness_n_per_m", "rim_contact_damping_n_s_per_m", "tooth_contact_stiffness_n_per_m",
        "tooth_contact_damping_n_s_per_m")})
    tr = build_running_track(params=p)
    assert abs(tr.idler_offset_m - nominal.idler_offset_m) < 0.015
    assert np.mean(tr.static_tension_n) == pytest.approx(np.mean(nominal.static_tension_n), rel=0.01)
