"""Checks of the boundary-site extractor (multibody/sites.py, issue 16 ``measured-input``).

* Closed forms on a hand-made chain: a straight pin row crossing a site's normal line gives its
  offset and fractional label; a rigid translation d gives V = d.n, U = d.t; a transport of whole
  pitches (pins renumbered) with the same transport X gives U = 0.
* At rest: the running track's static state, re-solved, reads zero site motion to the static
  solve's tolerance (1e-9 m).
* Kinematics (static roadwheel offset, the lower run held as in the running track: the
  ``"rolling"`` condition of :func:`comparisons.realised.roadwheel_kinematics`): at the front
  roadwheel both pins of the crossing pitch are seated, so the site moves rigidly with the wheel;
  the site is carried by the centre (d_c), so the polygon's first-order reading (chord angle beta
  at the site) sees the rotation r alone: ``V = (d_c + r).n - tan(beta) r.t``,
  ``U = d_c.t + r.t / cos(beta)``, checked to 2 % with the realised centre motion and rotation;
  against the smooth-path rolling map (eqs 17-18 with the rolling k_u1 = 0.313, k_v1 = 0.441
  m/rad) the reading differs by the chord slope, at most ``tan(phi/2)`` (phi the roadwheel's pitch
  angle, tan(phi/2) = 0.33), times the rolled-in track (0.225 m/rad): 0.073 m/rad.  Measured
  (alpha = +-0.002 rad): the wheel turns 0.664 rad/rad (continuous rolling 0.703).  The rear
  roadwheel carries one seated pin; its site pitch joins a free span pin and the wheel pivots about
  the first lower-run pin (rotation 1.12 rad/rad against rolling 0.70): its site motion is not the
  rolling map (a finding on the running track's rear boundary, not checked here).
* ``sample_sites`` reads the state only: a short run with and without it gives identical outputs.
"""
import math

import numpy as np
import pytest

from multibody import running as rn
from multibody import sites
from multibody.linear import solve_statics


def _frame(points, tangents, normals, pins):
    normal, label = sites._crossings(points, tangents, normals, pins)
    return sites.SiteFrame(points, tangents, normals, normal, label, 0.2, len(pins))


def test_crossing_of_a_straight_chain_closed_form():
    pitch = 0.2
    pins = np.column_stack([np.arange(10) * pitch - 0.93, np.full(10, 0.013)])
    pts, tan, nrm = np.zeros((1, 2)), np.array([[1.0, 0.0]]), np.array([[0.0, 1.0]])
    b, lab = sites._crossings(pts, tan, nrm, pins)
    assert b[0] == pytest.approx(0.013, abs=1e-15)
    assert lab[0] == pytest.approx(4 + 0.13 / 0.2, abs=1e-12)      # between pins 4 (x=-0.13) and 5


def test_translation_and_transport_closed_form():
    rng = np.random.default_rng(3)
    pitch, n = 0.2, 40
    theta = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    pins = np.column_stack([np.cos(theta), np.sin(theta)]) * pitch / (2 * math.sin(math.pi / n))
    t = np.array([[0.0, 1.0], [-1.0, 0.0]])
    nrm = np.array([[-1.0, 0.0], [0.0, -1.0]])          # inward normals
    pts = np.array([pins[3] * 0.5 + pins[4] * 0.5, 0.3 * pins[12] + 0.7 * pins[13]])
    fr = _frame(pts, t, nrm, pins)
    d = rng.normal(size=2) * 1e-4
    b, lab, _ = sites.site_readings(fr, pins + d)
    v, u = sites.site_motion(fr, b[None], lab[None], np.zeros(1))
    # first order in d: V = d.n - tan(beta) d.t, U = d.t / cos(beta); beta = chord angle to t
    for i in range(2):
        k = int(fr.static_label_pitches[i])
        e = pins[k + 1] - pins[k]
        beta = math.atan2(e @ nrm[i], e @ t[i])
        assert v[0, i] == pytest.approx(d @ nrm[i] - math.tan(beta) * (d @ t[i]), abs=1e-9)
        assert u[0, i] == pytest.approx((d @ t[i]) / math.cos(beta), abs=1e-9)
    # sites carried by their wheel: a rigid translation of chain and wheel reads V = d.n, U = d.t exactly
    fr_w = sites.SiteFrame(fr.points_m, fr.tangents, fr.normals, fr.static_normal_m, fr.static_label_pitches, 0.2,
                           n, np.array([0, 0]), np.zeros(2))
    b3, lab3, along3 = sites.site_readings(fr_w, pins + 1e-2 * d, np.array([1e-2 * d]))
    v3, u3 = sites.site_motion(fr_w, b3[None], lab3[None], np.zeros(1), along3[None])
    assert np.allclose(v3[0], 1e-2 * nrm @ d, atol=1e-14) and np.allclose(u3[0], 1e-2 * t @ d, atol=1e-14)
    # the material moves 3 pitches along -S (pins renumbered) with transport X = 3 pitches: U = 0
    moved = np.roll(pins, 3, axis=0)
    b2, lab2, _ = sites.site_readings(fr, moved)
    v2, u2 = sites.site_motion(fr, np.vstack([fr.static_normal_m, b2]),
                               np.vstack([fr.static_label_pitches, lab2]), np.array([0.0, 3 * pitch]))
    assert np.allclose(v2, 0.0, atol=1e-12) and np.allclose(u2, 0.0, atol=1e-12)


def test_continuum_inputs_map():
    from continuum.inputs import INPUTS
    v = np.arange(10.0)[None, :] + np.zeros((3, 1))
    u = 100 + np.arange(10.0)[None, :] + np.zeros((3, 1))
    q = sites.continuum_inputs(v, u, rollers=True)
    assert sites.input_names() == INPUTS                      # the continuum's order, from the layout
    assert q.shape == (len(INPUTS) + 2, 3)
    # U1(0), V1(0), idler (span1 end, span2 start), sprocket (4 end, 5 start), U5(L5), V5(L5), rollers
    assert q[:, 0].tolist() == [100.0, 0.0, 1.5, 7.5, 109.0, 9.0, 3.5, 5.5]


@pytest.fixture(scope="module")
def held_track():
    """A running track in its static state with the lower run held along the ground (stiff x
    springs at zero force, as the damping calibration holds it) and the pinless wheels locked."""
    # the seat statics (a seated pin moves rigidly with its wheel, the kinematics checked here);
    # the contact engagement's statics are checked in test_contact.py and test_rest_sag.py
    tr = rn.build_running_track(params=rn.load_running_parameters().replace(engagement="seats"))
    mbs = tr.mbs
    q0 = np.asarray(mbs.systemData.GetODE2Coordinates())
    pins = tr.pin_positions(q0)
    ks = tr.params.seat_stiffness_factor * tr.chain.bushing.radial_stiffness_n_per_m
    for j in np.nonzero(tr.state.ground)[0]:
        mbs.SetObjectParameter(int(tr.ground_connectors[j]), "stiffness", [ks, ks, 0.0])
        mbs.SetObjectParameter(int(tr.ground_connectors[j]), "offset", [float(pins[j, 0]), 0.0, 0.0])
    for w, con in tr.static_locks.items():
        mbs.SetObjectParameter(con, "activeConnector", not np.any(tr.state.wheel == w))
    return tr, sites.site_frame(tr), q0


def _static_reading(tr, fr, alpha):
    mbs = tr.mbs
    for which, w in ((0, rn.FRONT_RW), (1, rn.REAR_RW)):
        d = rn._roadwheel_centre(tr, which, alpha)
        mbs.SetObjectParameter(tr.axle_constraints[w][0], "offset", float(d[0]))
        mbs.SetObjectParameter(tr.axle_constraints[w][1], "offset", float(d[1]))
    solve_statics(mbs, relative_tolerance=1e-10)
    q = np.asarray(mbs.systemData.GetODE2Coordinates())
    b, lab, along = sites.site_readings(fr, tr.pin_positions(q), q[tr.indices()["wheel"][:, :2]])
    v, u = sites.site_motion(fr, b[None], lab[None], np.zeros(1), along[None])
    return v[0], u[0], q


def test_static_state_reads_zero(held_track):
    tr, fr, _ = held_track
    v, u, _ = _static_reading(tr, fr, 0.0)        # re-solved statics (lower run held at zero force)
    assert np.abs(v).max() < 1e-9 and np.abs(u).max() < 1e-9


def test_front_roadwheel_offset_against_rigid_and_rolling_kinematics(held_track):
    from comparisons.realised import roadwheel_kinematics
    tr, fr, q0 = held_track
    a = 0.002
    vp, up, qp = _static_reading(tr, fr, a)
    vm, um, qm = _static_reading(tr, fr, -a)
    _static_reading(tr, fr, 0.0)
    v, u = (vp - vm) / (2 * a), (up - um) / (2 * a)       # per radian, second order cancelled
    i, w = sites.SITE_NAMES.index("span1_start"), rn.FRONT_RW
    idx = tr.indices()["wheel"]
    dq = (qp - qm) / (2 * a)
    dc, dphi = dq[idx[w, :2]], dq[idx[w, 2]]
    c, p = tr.wheel_centres_m[w], fr.points_m[i]
    t, n = fr.tangents[i], fr.normals[i]
    pins = tr.pin_positions(q0)
    k = int(np.floor(fr.static_label_pitches[i])) % fr.n_pins
    assert tr.state.wheel[k] == w and tr.state.wheel[(k + 1) % fr.n_pins] == w   # the crossing pitch is seated
    e = pins[(k + 1) % fr.n_pins] - pins[k]
    beta = math.atan2(e @ n, e @ t)
    rot = dphi * np.array([-(p - c)[1], (p - c)[0]])          # the wheel's rotation at the site
    # the site moves with the centre: the chain on the wheel, rigid with it, is read at the carried
    # site after the rotation alone (the chord at angle beta reads a shift s as -tan(beta) s)
    assert v[i] == pytest.approx((dc + rot) @ n - math.tan(beta) * (rot @ t), rel=0.02)
    assert u[i] == pytest.approx(dc @ t + (rot @ t) / math.cos(beta), rel=0.02)
    # against the smooth-path rolling map: the chord slope at the site, at most tan(phi / 2), times
    # the rolled-in track (the rolling part of k_u, 0.225 m/rad)
    k_roll = roadwheel_kinematics(tr_geometry(), roadwheels="rolling")
    k_held = roadwheel_kinematics(tr_geometry(), roadwheels="held")
    slope = math.tan(math.asin(tr.running_pitch_m / (2 * tr.wheel_radii_m[w])))
    rolled = abs(k_roll["k_u1"] - k_held["k_u1"])
    assert abs(v[i] - k_roll["k_v1"]) <= slope * rolled
    assert abs(u[i] - k_roll["k_u1"]) <= slope * rolled
    assert abs(u[i] - k_roll["k_u1"]) < abs(u[i] - k_held["k_u1"])   # rolling, not held


def tr_geometry():
    from continuum.shared.geometry import load_geometry
    return load_geometry()


def test_sampling_sites_leaves_the_run_unchanged():
    runs = []
    for flag in (False, True):
        tr = rn.build_running_track()
        runs.append(rn.simulate(tr, 2.0, 0.1, sample_sites=flag))
    a, b = runs
    assert a.site_transverse_m is None and b.site_transverse_m.shape == (len(b.time_s), len(sites.SITES))
    assert np.array_equal(a.midspan_transverse_m, b.midspan_transverse_m)
    assert np.array_equal(a.station_tension_n, b.station_tension_n)
    assert np.all(np.isfinite(b.site_longitudinal_m))
    assert b.site_transverse_m[0] == pytest.approx(np.zeros(len(sites.SITES)), abs=1e-12)
