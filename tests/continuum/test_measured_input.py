"""``measured-input`` fed with the continuum's own kinematic boundary motion reproduces the kinematic response.

:func:`continuum.forcing.measured_input_response` prescribes the boundary inputs q(t) directly;
fed with ``q = G alpha(t)`` (eqs 17-18) it must give :func:`continuum.forcing.roadarm_time_response`
(same model, same exact first-order-hold stepping): 1e-9 of the peak.  With the polygonal action
(eqs 19-23) the kinematic response adds the exact steady state ``Re(H(Omega) Q e^{i Omega t})``
while the measured-input run steps the sampled cosine from rest: after the start-up transient
has decayed (25 s, the slowest mode's e^(-zeta omega t) < 1e-10) the two differ only by the
first-order hold of the sampled cosine, whose gain is ``sinc^2(Omega h / 2) ~ 1 - (Omega h)^2 / 12``
(5e-4 at 11 mph, h = 0.5 ms): 1e-3 of the peak.  Under ``transport`` the kinematic response steps
only the requested N of its 2N modes dynamically (the rest quasi-statically,
``CorrectedModel.dynamic_modes``) while a measured input, broadband, needs all of them: the
roadarm part then differs by ~(f / f_j)^2 (5e-3 for this 1.1 Hz input), so that case is checked on
the polygonal action alone (the steady state uses every mode).
"""
import numpy as np
import pytest

from continuum import forcing
from continuum.corrections import corrected_model
from continuum.shared import params


def _roadarm(t):
    a = 0.04 * np.sin(2 * np.pi * 1.1 * t) * (1 - np.cos(2 * np.pi * 0.2 * t))
    aa = np.gradient(np.gradient(a, t), t)
    return np.vstack([a, -0.6 * a]), np.vstack([aa, -0.6 * aa])


def _max_error(r1, r2, window):
    out = []
    for name in ("midspan_transverse_m", "dynamic_tension_n"):
        x, y = getattr(r1, name)[:, window], getattr(r2, name)[:, window]
        out.append(np.abs(x - y).max() / np.abs(y).max())
    return max(out)


@pytest.mark.parametrize("corrections", [None, "wrap-inertia,roller-sites,bending"])
def test_kinematic_roadarm_input_reproduces_the_roadarm_response(corrections):
    circuit = params.load_circuit()
    t = np.arange(0.0, 4.0, 1e-3)
    a, aa = _roadarm(t)
    if corrections:
        cm = corrected_model(circuit, corrections, 8)
        g = cm.pad_inputs(forcing.roadarm_matrix_from_geometry())
    else:
        cm, g = None, forcing.roadarm_matrix_from_geometry()
    ref = forcing.roadarm_time_response(circuit, t, a[0], a[1], None, aa[0], aa[1], model=cm, corrections=None)
    got = forcing.measured_input_response(circuit, t, g @ a, corrections=corrections, boundary_accel_m_s2=g @ aa)
    assert _max_error(got, ref, slice(None)) < 1e-9


@pytest.mark.parametrize("corrections,roadarm", [(None, 1.0), ("roller-sites,transport", 0.0)])
def test_kinematic_polygonal_input_reproduces_the_steady_polygonal_response(corrections, roadarm):
    circuit = params.load_circuit()
    v = params.load_bump_course().speed_m_s
    h = 5e-4
    t = np.arange(0.0, 27.0, h)
    a, aa = _roadarm(t)
    a, aa = roadarm * a, roadarm * aa
    sites = forcing.polygonal_sites_from_geometry()
    omega = forcing.polygonal_frequency_rad_s(v, sites.pitch_length_m)
    if corrections:
        cm = corrected_model(circuit, corrections, 8, track_speed_m_s=v)
        g, qp = cm.pad_inputs(forcing.roadarm_matrix_from_geometry()), cm.polygonal_phasors(sites)
    else:
        cm, g, qp = None, forcing.roadarm_matrix_from_geometry(), forcing.polygonal_phasors(sites)
    ref = forcing.roadarm_time_response(circuit, t, a[0], a[1], v, aa[0], aa[1], model=cm)
    e = np.exp(1j * omega * t)
    q = g @ a + np.real(qp[:, None] * e[None, :])
    qdd = g @ aa + np.real(-omega ** 2 * qp[:, None] * e[None, :])
    got = forcing.measured_input_response(circuit, t, q, corrections=corrections, track_speed_m_s=v,
                                          boundary_accel_m_s2=qdd)
    assert _max_error(got, ref, t >= 25.0) < 1e-3
