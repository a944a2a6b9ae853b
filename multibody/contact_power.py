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

The roller-link contacts (``ObjectContactCurveCircles``, no force output per pair) are not
measured: their dissipation is part of the residual of the balance.
Units: W (N m/s).
"""
from __future__ import annotations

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
    tau = float(np.ravel(mbs.GetObjectOutput(track.sprocket_constraint, exu.OutputVariableType.Force))[0])
    w_s = qd[track.indices()["wheel"][SPROCKET, 2]]
    return dict(drive_w=drive, drive_constraint_w=tau * w_s, ground_w=ground, friction_w=friction,
                contact_damping_w=damping, bushing_w=bushing, span_damper_w=span, longitudinal_damper_w=longi,
                longitudinal_dissipation_w=longi_diss, longitudinal_reference_input_w=longi_diss - longi)


def mechanical_energy_j(track, q=None, qd=None) -> float:
    """Kinetic energy of pitches and wheels + gravity potential of the pitches + elastic energy of the
    bushings (radial) and of the sphere contacts in contact, J (the roller links and the bending
    springs are left out)."""
    mbs = track.mbs
    if q is None:
        q = np.asarray(mbs.systemData.GetODE2Coordinates())
        qd = np.asarray(mbs.systemData.GetODE2Coordinates_t())
    ch = track.chain
    idx = track.indices()["chain"]
    v = qd[idx]
    ke = 0.5 * ch.pitch_mass_kg * float(np.sum(v[:, :2] ** 2)) + 0.5 * ch.pitch_inertia_kg_m2 * float(np.sum(v[:, 2] ** 2))
    idx_w = track.indices()["wheel"]
    inertias = [mbs.GetObjectParameter(b, "physicsInertia") for b in track.wheel_bodies]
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
    return ke + pe + el
