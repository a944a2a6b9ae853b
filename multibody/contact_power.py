"""Power balance of the running track with physical contact (``engagement = "contact"``).

At constant speed on flat ground the power the prescribed motions put in (sprocket, moving ground)
must equal the power dissipated (dashpots, contact damping, friction) plus the rate of change of
the mechanical energy (zero on average over whole pitch periods).  :func:`power_terms` evaluates
every term at the current exudyn state:

* ``drive_w``: power the sprocket puts into its contact pairs, sum f . v_0 over the sprocket's pairs
  (f the contact force on the pin, exudyn ``Force`` output; v_0 the velocity of the sprocket's contact
  point, ``Position`` output, omega_s x (p - c_s)); ``drive_constraint_w`` the same from the sprocket
  rotation constraint (Lagrange multiplier x omega_s, a cross-check that includes the sprocket's
  inertia);
* ``ground_w``: power the moving ground puts in, sum f . v_0 over the ground pairs;
* ``friction_w``: -f_t . v_t and ``contact_damping_w``: d (dg/dt)^2 over the sphere pairs in contact
  (v the relative contact-point velocity, exudyn ``Velocity`` output; n ``Director1``);
* ``bushing_w``: c |v_rel|^2 (+ c_t (omega_rel)^2) of every bushing;
* ``span_damper_w``: d (dL/dt)^2 of the active transverse span dashpots;
* ``longitudinal_damper_w``: d (dL/dt - dL_0/dt) dL/dt, the power the co-moving longitudinal dashpots
  (spans, and the lower run with ``ground_contact = "held"``) take out of the track (exudyn
  f = k (L - L0) + d (dL/dt - dL_0/dt), here k = 0; dL_0/dt = -V, so this includes the work the
  moving reference does); split into ``longitudinal_dissipation_w`` = d (dL/dt - dL_0/dt)^2 and
  ``longitudinal_reference_input_w`` = -d (dL/dt - dL_0/dt) dL_0/dt (the work of the co-moving
  reference: on the lower run, the ground's traction).

* ``roller_link_damping_w``: d (dg/dt) (dg/dt)_true over the roller-link contacts
  (``ObjectContactCurveCircles``, which has no force output): exudyn applies per segment
  f = (k_c g + d_c g_t) len = k g + d g_t (k_c = k / L_b, len = L_b) along the segment-to-circle normal n,
  with g_t = n . (v_c - v_0 - omega x c) (c the contact vector from the segment point to the circle
  centre, exudyn ``CObjectContactCurveCircles::ComputeConnectorProperties``); the power the pair takes
  out of the system is f (dg/dt)_true with (dg/dt)_true = n . (v_c - v_0 - omega x r_s) (r_s the
  segment point), and its elastic part k g dg/dt is the rate of ½ k g² (in
  :func:`mechanical_energy_j`).  :func:`roller_link_pairs` reproduces exudyn's gaps (tested against
  exudyn's data coordinates).

What is not measured: the elastic energy of the bending springs (its rate averages out over whole
pitch periods) and any numerical loss of the integrator, which the residual then shows.
Units: W (N m/s).
"""
from __future__ import annotations

import math

import numpy as np


def _pitch_end_velocities(track, q, qd):
    idx = track.indices()["chain"]
    pose = track.chain.reference_poses + q[idx]
    vel = qd[idx]
    half = 0.5 * track.chain.pitch_length_m
    e = np.column_stack([np.cos(pose[:, 2]), np.sin(pose[:, 2])])
    perp = np.column_stack([-e[:, 1], e[:, 0]])
    w = vel[:, 2:3]
    return vel[:, :2] - half * w * perp, vel[:, :2] + half * w * perp, vel[:, 2]


def _pair_powers(track, q, qd):
    """(drive, ground, friction, contact damping) powers of the active sphere pairs in contact, W."""
    import exudyn as exu
    from .running import SPROCKET
    mbs, cont = track.mbs, track.contact
    cand = cont["candidates"]
    idx_w = track.indices()["wheel"]
    c_s = track.wheel_centres_m[SPROCKET] + q[idx_w[SPROCKET, :2]]
    w_s = qd[idx_w[SPROCKET, 2]]
    ig = list(mbs.systemData.GetObjectLTGODE2(cont["ground_body"]))
    c_g = cont["ground_centre"] + q[ig[:2]]
    v_g, w_g = qd[ig[:2]], qd[ig[2]]
    data = np.asarray(mbs.systemData.GetDataCoordinates())
    drive = ground = friction = damping = 0.0
    out = exu.OutputVariableType
    for i in np.nonzero(cand.active)[0]:
        obj = int(cand.objects[i])
        if data[mbs.systemData.GetObjectLTGData(obj)[0]] >= 0.0:
            continue
        f = -np.asarray(mbs.GetObjectOutput(obj, out.Force))[:2]       # on the pin
        v = np.asarray(mbs.GetObjectOutput(obj, out.Velocity))[:2]      # pin relative to partner
        n = np.asarray(mbs.GetObjectOutput(obj, out.Director1))[:2]
        gdot = float(v @ n)
        damping += cand.damping_n_s_per_m[i] * gdot ** 2
        friction -= float((f - (f @ n) * n) @ (v - gdot * n))
        if cand.partners[i] == SPROCKET or cand.partners[i] < 0:
            p = np.asarray(mbs.GetObjectOutput(obj, out.Position))[:2]
            if cand.partners[i] == SPROCKET:
                r = p - c_s
                drive += float(f @ (w_s * np.array([-r[1], r[0]])))
            else:
                r = p - c_g
                ground += float(f @ (v_g + w_g * np.array([-r[1], r[0]])))
    return drive, ground, friction, damping


def roller_link_pairs(track, q, qd) -> dict:
    """The roller-link contacts in contact at this state, exudyn's force law evaluated in numpy.

    A link is in contact when its ``NodeGenericData`` (data of the last PostNewton step) holds a
    circle index >= 0 and a gap < 0 (exudyn's ``useDataStates`` rule of ``ComputeODE2LHS``).

    Returns
    -------
    dict
        ``pitch`` (m,) pitch index, ``roller`` (m,) index into ROLLERS, ``gap_m`` (m,) current gap g
        (distance of the roller centre to the link segment minus the roller radius, < 0 penetrating),
        ``gap_rate_m_s`` (m,) exudyn's g_t, ``gap_rate_true_m_s`` (m,) dg/dt, ``force_n`` (m,)
        k g + d g_t (negative: pressing).
    """
    from .running import ROLLERS
    mbs, cont, p = track.mbs, track.contact, track.params
    data = np.asarray(mbs.systemData.GetDataCoordinates())
    links = cont["links"]
    ltg = [mbs.systemData.GetObjectLTGData(int(o))[0] for o in links]
    circle = data[np.array(ltg)]
    gap_data = data[np.array(ltg) + 1]
    on = np.nonzero((circle >= 0) & (gap_data < 0) & np.asarray(cont["links_active"], bool))[0]
    out = {k: np.zeros(len(on)) for k in ("gap_m", "gap_rate_m_s", "gap_rate_true_m_s", "force_n")}
    out["pitch"], out["roller"] = on, circle[on].astype(int)
    if not len(on):
        return out
    idx = track.indices()["chain"]
    pose = track.chain.reference_poses + q[idx]
    vel = qd[idx]
    idx_w = track.indices()["wheel"]
    rollers = np.array(ROLLERS)[out["roller"]]
    centres = track.wheel_centres_m[rollers] + q[idx_w[rollers, :2]]
    v_c = qd[idx_w[rollers, :2]]
    radii = track.wheel_radii_m[rollers]
    half = 0.5 * track.chain.pitch_length_m
    k, d = p.rim_contact_stiffness_n_per_m, p.rim_contact_damping_n_s_per_m
    for m, j in enumerate(on):
        th = pose[j, 2]
        e = np.array([math.cos(th), math.sin(th)])
        rel = centres[m] - pose[j, :2]
        u = float(np.clip(rel @ e, -half, half))           # segment [+half, -half] along e (both ends)
        seg = u * e
        cvec = rel - seg
        dist = math.hypot(*cvec)
        n = cvec / dist
        w = vel[j, 2]
        v0 = vel[j, :2]
        g = dist - radii[m]
        g_t = float(n @ (v_c[m] - (v0 + w * np.array([-cvec[1], cvec[0]]))))
        g_true = float(n @ (v_c[m] - (v0 + w * np.array([-seg[1], seg[0]]))))
        out["gap_m"][m], out["gap_rate_m_s"][m], out["gap_rate_true_m_s"][m] = g, g_t, g_true
        out["force_n"][m] = k * g + d * g_t
    return out


def power_terms(track, q=None, qd=None) -> dict:
    """The power terms (W) of the module docstring at the current state of ``track``."""
    import exudyn as exu
    from .running import SPROCKET, _pin_points
    mbs = track.mbs
    if q is None:
        q = np.asarray(mbs.systemData.GetODE2Coordinates())
        qd = np.asarray(mbs.systemData.GetODE2Coordinates_t())
    drive, ground, friction, damping = _pair_powers(track, q, qd)
    left_v, right_v, omega = _pitch_end_velocities(track, q, qd)
    b = track.chain.bushing
    dv = left_v - np.roll(right_v, 1, axis=0)
    bushing = b.radial_damping_n_s_per_m * float(np.sum(dv ** 2))
    bushing += b.bending_damping_nm_s_per_rad * float(np.sum((omega - np.roll(omega, 1)) ** 2))
    pins, pv = _pin_points(track, q, qd)
    lever = track.params.damper_lever_m
    span = 0.0
    for j in np.nonzero(track.damper_span > 0)[0]:
        s = track.damper_span[j] - 1
        e = pins[j] - (track.stations_m[s] + lever * track.span_normals[s])
        span += track.span_damper_n_s_per_m[s] * float(pv[j] @ e / np.hypot(*e)) ** 2
    longi = longi_diss = 0.0
    if track.long_region is not None and track.longitudinal_damper_n_s_per_m > 0:
        v_off = -track.transport_speed_m_s
        for j in np.nonzero(track.long_region > 0)[0]:
            s = track.long_region[j] - 1
            if s == 5 and track.params.ground_contact == "friction":
                continue                                   # no lower-run dashpots: friction holds it
            c = track.params.ground_longitudinal_damping_n_s_per_m if s == 5 else track.longitudinal_damper_n_s_per_m
            e = pins[j] - (track.region_origin[s] - lever * track.region_tangent[s])
            ldot = float(pv[j] @ e / np.hypot(*e))
            longi += c * (ldot - v_off) * ldot
            longi_diss += c * (ldot - v_off) ** 2
    links = roller_link_pairs(track, q, qd)
    link_damping = track.params.rim_contact_damping_n_s_per_m * float(
        np.sum(links["gap_rate_m_s"] * links["gap_rate_true_m_s"]))
    tau = float(np.ravel(mbs.GetObjectOutput(track.sprocket_constraint, exu.OutputVariableType.Force))[0])
    w_s = qd[track.indices()["wheel"][SPROCKET, 2]]
    return dict(drive_w=drive, drive_constraint_w=tau * w_s, ground_w=ground, friction_w=friction,
                contact_damping_w=damping, roller_link_damping_w=link_damping, bushing_w=bushing, span_damper_w=span, longitudinal_damper_w=longi,
                longitudinal_dissipation_w=longi_diss, longitudinal_reference_input_w=longi_diss - longi)


def mechanical_energy_j(track, q=None, qd=None) -> float:
    """Kinetic energy of pitches and wheels + gravity potential of the pitches + elastic energy of the
    bushings (radial), of the sphere contacts and of the roller-link contacts in contact, J (the
    bending springs are left out)."""
    mbs = track.mbs
    if q is None:
        q = np.asarray(mbs.systemData.GetODE2Coordinates())
        qd = np.asarray(mbs.systemData.GetODE2Coordinates_t())
    ch = track.chain
    idx = track.indices()["chain"]
    v = qd[idx]
    ke = 0.5 * ch.pitch_mass_kg * float(np.sum(v[:, :2] ** 2)) + 0.5 * ch.pitch_inertia_kg_m2 * float(np.sum(v[:, 2] ** 2))
    idx_w = track.indices()["wheel"]
    inertias = [mbs.GetObjectParameter(b, "inertia") for b in track.wheel_bodies]
    ke += 0.5 * float(np.sum(np.asarray(inertias) * qd[idx_w[:, 2]] ** 2))
    pose = ch.reference_poses + q[idx]
    g = track.circuit.track.gravity_m_s2 if hasattr(track.circuit.track, "gravity_m_s2") else 9.81
    pe = ch.pitch_mass_kg * g * float(np.sum(pose[:, 1]))
    half = 0.5 * ch.pitch_length_m
    e = np.column_stack([np.cos(pose[:, 2]), np.sin(pose[:, 2])])
    left, right = pose[:, :2] - half * e, pose[:, :2] + half * e
    el = 0.5 * ch.bushing.radial_stiffness_n_per_m * float(np.sum((left - np.roll(right, 1, axis=0)) ** 2))
    cand = track.contact["candidates"]
    data = np.asarray(mbs.systemData.GetDataCoordinates())
    for i in np.nonzero(cand.active)[0]:
        gap = data[mbs.systemData.GetObjectLTGData(int(cand.objects[i]))[0]]
        if gap < 0:
            el += 0.5 * cand.stiffness_n_per_m[i] * gap ** 2
    links = roller_link_pairs(track, q, qd)
    el += 0.5 * track.params.rim_contact_stiffness_n_per_m * float(np.sum(links["gap_m"] ** 2))
    return ke + pe + el


#: the input terms of :func:`power_balance` (W): sprocket pairs, moving ground, work of the
#: co-moving dashpots' reference
INPUT_TERMS = ("drive_w", "ground_w", "longitudinal_reference_input_w")
#: the dissipation terms of :func:`power_balance` (W)
DISSIPATION_TERMS = ("contact_damping_w", "roller_link_damping_w", "friction_w", "bushing_w", "span_damper_w",
                     "longitudinal_dissipation_w")


def power_balance(speed_mph: float = 11.0, duration_s: float = 10.5, window_start_s: float = 4.5,
                  time_step_s: float | None = None, overrides: dict | None = None) -> dict:
    """Power balance of the contact engagement at constant speed on flat ground.

    Runs ``engagement = "contact"`` (data/running.toml, ``overrides`` applied) for ``duration_s``,
    evaluates :func:`power_terms` and :func:`mechanical_energy_j` at every sample, and averages
    them over the steady window (whole pitch periods from ``window_start_s``,
    :func:`multibody.running.steady_window`).

    Returns
    -------
    dict
        Mean of every term of :func:`power_terms` (W); ``input_w`` (sum of ``INPUT_TERMS``),
        ``dissipation_w`` (sum of ``DISSIPATION_TERMS``), ``energy_rate_w`` (dE/dt from a straight
        line through E(t) over the window), ``residual_w`` = input - dissipation - dE/dt,
        ``residual_fraction`` = residual / input; ``window_s``, ``samples``, ``time_step_s``,
        ``speed_mph``, ``wall_time_s``.
    """
    from continuum.shared.errors import TrackvibError
    from . import running as rn
    over = dict(overrides or {})
    over["engagement"] = "contact"
    p = rn.load_running_parameters().replace(**over)
    track = rn.build_running_track(params=p)
    rec = {"t": [], "e": [], "terms": []}

    def monitor(t, q, qd):
        rec["t"].append(t)
        rec["terms"].append(power_terms(track, q, qd))
        rec["e"].append(mechanical_energy_j(track, q, qd))

    res = rn.simulate(track, speed_mph * rn.MPH, duration_s, time_step_s=time_step_s, monitor=monitor)
    t = np.asarray(rec["t"])
    if len(t) != len(res.time_s) or not np.allclose(t, res.time_s, rtol=0, atol=1e-12):
        raise TrackvibError("power_balance: monitor samples do not match the run's samples")
    m = rn.steady_window(res, window_start_s)
    out = {k: float(np.mean([r[k] for r, keep in zip(rec["terms"], m) if keep])) for k in rec["terms"][0]}
    e = np.asarray(rec["e"])[m]
    out["energy_rate_w"] = float(np.polyfit(t[m] - t[m][0], e, 1)[0])
    out["input_w"] = float(sum(out[k] for k in INPUT_TERMS))
    out["dissipation_w"] = float(sum(out[k] for k in DISSIPATION_TERMS))
    out["residual_w"] = out["input_w"] - out["dissipation_w"] - out["energy_rate_w"]
    out["residual_fraction"] = out["residual_w"] / out["input_w"]
    out.update(window_s=(float(t[m][0]), float(t[m][-1])), samples=int(np.sum(m)), time_step_s=float(res.time_step_s),
               speed_mph=float(speed_mph), wall_time_s=float(res.wall_time_s))
    return out
