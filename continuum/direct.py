"""Direct frequency-domain solution of the inhomogeneous circuit boundary-value problem.

No modal truncation: at every frequency the 20x20 system ``R(w) a = b`` of eq (24) is solved with
the prescribed boundary displacements of eqs (17)-(22) on the right-hand side (rows documented in
:func:`continuum.circuit.circuit_matrix`), and the mid-span transverse displacement and dynamic
tension are read from the span solutions (9), (11).  This is the independent check of the modal
expansion of :mod:`continuum.modal`.

Damping is *hysteretic* (structural): P0 and EA in the dynamic equations become ``P0 (1 + i eta)``
and ``EA (1 + i eta)`` (the equilibrium curvature K is geometry and stays real).  Because the whole
stiffness operator is scaled, ``(1 + i eta) K - w^2 M = (1 + i eta) (K - w~^2 M)`` with the complex
frequency ``w~ = w / sqrt(1 + i eta)``: the damped solve is the undamped R evaluated at ``w~``
with the same kinematic right-hand side.  The modal model with loss factor ``eta = 2 zeta``
(``damping_model="hysteretic"``) converges to it as modes are added; the reported tension is the
elastic part ``EA eps``.

:func:`continuum.circuit.circuit_matrix` takes real frequencies only, so for ``eta > 0`` the
quasi-static rows are evaluated here at complex ``w~`` with the same layout
(:func:`complex_circuit_matrix`); the tests check it equals ``circuit_matrix`` at real ``w``.

A driven sprocket (``sprocket="driven"``) replaces eqs (13)-(14) at the sprocket by
``U_4(L_4) = 0`` and ``U_5(0) = 0`` (the rows of :func:`continuum.circuit.chain_matrix` for a held
wheel), with the same right-hand sides; its transverse (polygonal) input is unchanged.

The test-span accelerance (paper sec 3, Fig 5) is solved in closed form for the one fixed-fixed
span with a longitudinal actuator displacement at ``S = L``: :func:`test_span_accelerance`.
"""
from __future__ import annotations

import numpy as np

from .circuit import ROW_FRONT_U, ROW_FRONT_V, SpanChain, chain_matrix, rear_rows, span_fields, wheel_rows
from .inputs import N_INPUTS, N_SPANS, default_amplitude, harmonic_input_index, held_wheels_for, prescribed_span_ends
from .lifting import static_lifting
from .responses import HarmonicResponse, split_outputs
from .shared.errors import TrackvibError, check_range

_U, _N, _V = 0, 1, 2


def _row(span: int, end: str, component: str) -> int:
    """Row of R that prescribes ``component`` (U or V) at ``end`` (start/end) of ``span`` (1..n)."""
    if (span, end) == (1, "start"):
        return ROW_FRONT_U if component == "U" else ROW_FRONT_V
    if (span, end) == (N_SPANS, "end"):
        return rear_rows(N_SPANS)[component]
    if component != "V":
        raise TrackvibError(f"no boundary input prescribes U at the {end} of span {span}")
    return wheel_rows(span)["V_end"] if end == "end" else wheel_rows(span - 1)["V_start"]


def input_rows() -> tuple:
    """Rows of R carrying the six boundary inputs of :data:`continuum.inputs.INPUTS`.

    Returns a tuple of 6 tuples of rows (the idler and sprocket inputs prescribe two rows each:
    V_1(L_1) and V_2(0), V_4(L_4) and V_5(0))."""
    return tuple(tuple(_row(*end) for end in ends) for ends in prescribed_span_ends())


def right_hand_sides() -> np.ndarray:
    """``b`` for unit boundary inputs: shape (4 n_spans, n_inputs) = (20, 6), column j for input j."""
    b = np.zeros((4 * N_SPANS, N_INPUTS))
    for j, rows in enumerate(input_rows()):
        b[list(rows), j] = 1.0
    return b


def _quasi_static_rows(span, w):
    """End values of (U, N/EA, V) at S = 0 and S = L per unknown (A, B, F, G), complex w allowed."""
    a = w * np.sqrt(span.density_kg_per_m / span.tension_n)
    c = span.curvature_per_m * span.ea_n / (span.density_kg_per_m * w * w)
    length, k = span.length_m, span.curvature_per_m
    sin, cos = np.sin(a * length), np.cos(a * length)
    start = np.array([[0, 0, 0, 1], [0, 0, 1, 0], [0, 1, -c, 0]], dtype=complex)
    end = np.array([[k * (1 - cos) / a, k * sin / a, length - k * c * length, 1],
                    [0, 0, 1, 0], [sin, cos, -c, 0]], dtype=complex)
    return start, end


def complex_circuit_matrix(chain: SpanChain, omega) -> np.ndarray:
    """Quasi-static R(w) of a span chain at one (possibly complex) frequency, layout of
    :func:`continuum.circuit.circuit_matrix`."""
    w = complex(omega)
    n = chain.n_spans
    r = np.zeros((4 * n, 4 * n), dtype=complex)
    rows = [_quasi_static_rows(s, w) for s in chain.spans]
    masses = chain.wheel_masses_kg
    r[ROW_FRONT_U, 0:4] = rows[0][0][_U]
    r[ROW_FRONT_V, 0:4] = rows[0][0][_V]
    for i in range(n - 1):
        wr = wheel_rows(i + 1)
        end_i, start_j = rows[i][1], rows[i + 1][0]
        ci, cj = slice(4 * i, 4 * i + 4), slice(4 * i + 4, 4 * i + 8)
        r[wr["V_end"], ci] = end_i[_V]
        r[wr["V_start"], cj] = start_j[_V]
        if i + 1 in chain.held_wheels:   # rotation prescribed: U_i(L_i) = 0, U_{i+1}(0) = 0 (as chain_matrix)
            r[wr["U_continuity"], ci] = end_i[_U]
            r[wr["moment"], cj] = start_j[_U]
            continue
        r[wr["U_continuity"], ci] = end_i[_U]
        r[wr["U_continuity"], cj] = -start_j[_U]
        r[wr["moment"], cj] = start_j[_N] + (w * w * masses[i] / chain.ea_n) * start_j[_U]
        r[wr["moment"], ci] = -end_i[_N]
    r[4 * n - 2, 4 * n - 4:] = rows[-1][1][_U]
    r[4 * n - 1, 4 * n - 4:] = rows[-1][1][_V]
    return r


def _midspan_and_strain(chain: SpanChain, w, coeffs):
    """Mid-span V and strain of every span for coefficient columns ``coeffs`` (20, k) at complex w."""
    v_mid, strain = [], []
    for i, sp in enumerate(chain.spans):
        a_c, b_c, f_c, _ = coeffs[4 * i: 4 * i + 4]
        a = w * np.sqrt(sp.density_kg_per_m / sp.tension_n)
        c = sp.curvature_per_m * sp.ea_n / (sp.density_kg_per_m * w * w)
        x = a * sp.length_m / 2
        v_mid.append(a_c * np.sin(x) + b_c * np.cos(x) - c * f_c)
        strain.append(f_c)
    return np.array(v_mid), np.array(strain)


def direct_frequency_response(params, frequency_hz, loss_factor: float = 0.0,
                              stretching: str = "quasi-static", sprocket: str = "free") -> np.ndarray:
    """Complex FRF ``H[f, output, input]`` of the full BVP (outputs/inputs as in
    :class:`continuum.modal.ModalForcedModel`: mid-span V of every span, then ``EA eps``).

    Parameters
    ----------
    params : CircuitParameters
    frequency_hz : array_like
        Frequencies, Hz (>= 0; ``f = 0`` gives the static solution of
        :func:`continuum.lifting.static_lifting`).
    loss_factor : float
        Hysteretic loss factor eta in [0, 2) (``eta = 2 zeta`` matches modal damping zeta at
        resonance).  0: undamped (singular exactly at a natural frequency).
    stretching : {"quasi-static", "dynamic"}
        ``dynamic`` is available undamped only (through :func:`circuit_matrix`).
    sprocket : {"free", "driven"}
        ``driven``: sprocket rotation held (``U = 0`` at the sprocket on spans 4 and 5, the rows of
        :func:`continuum.circuit.chain_matrix` for a held wheel); its transverse input is kept.
    """
    eta = check_range("loss factor", loss_factor, 0.0, 2.0)
    f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    if np.any(~np.isfinite(f)) or np.any(f < 0):
        raise TrackvibError("frequency_hz must be finite and >= 0 (in Hz)")
    if stretching != "quasi-static" and eta > 0:
        raise TrackvibError("the direct solve with dynamic stretching is available undamped only (loss factor 0)")
    held = held_wheels_for(sprocket)
    chain = SpanChain.from_circuit(params, held)
    ea = params.track.ea_n
    rhs = right_hand_sides()
    out = np.zeros((len(f), 2 * N_SPANS, N_INPUTS), dtype=complex)
    lift = static_lifting(params, held)
    static = np.vstack([lift.midspan_transverse().T, ea * lift.strain.T])
    for k, fk in enumerate(f):
        if fk == 0:
            out[k] = static
            continue
        w = 2 * np.pi * fk
        if stretching == "quasi-static":
            wt = w / np.sqrt(1 + 1j * eta)
            coeffs = np.linalg.solve(complex_circuit_matrix(chain, wt), rhs)
            v_mid, strain = _midspan_and_strain(chain, wt, coeffs)
        else:
            coeffs = np.linalg.solve(chain_matrix(chain, w, stretching), rhs)
            v_mid = np.array([span_fields(chain, w, coeffs, i + 1, params.span_lengths_m[i] / 2, stretching)[1]
                              for i in range(N_SPANS)])
            strain = np.array([span_fields(chain, w, coeffs, i + 1, params.span_lengths_m[i] / 2, stretching)[2]
                               for i in range(N_SPANS)])
        out[k, :N_SPANS] = v_mid
        out[k, N_SPANS:] = ea * strain
    return out


def direct_harmonic_response(params, frequency_hz, input: str = "front-roadwheel",
                             direction: str = "longitudinal", amplitude_m: float | None = None,
                             loss_factor: float | None = None, sprocket: str = "free") -> HarmonicResponse:
    """Harmonic roadwheel input through the direct solve (hysteretic damping ``loss_factor``,
    default ``2 * params.modal_damping_ratio``, equal to modal damping at resonance);
    ``sprocket`` as :func:`direct_frequency_response`."""
    b = harmonic_input_index(input, direction)
    amp = default_amplitude(amplitude_m)
    eta = 2 * params.modal_damping_ratio if loss_factor is None else loss_factor
    h = direct_frequency_response(params, frequency_hz, eta, sprocket=sprocket)[:, :, b] * amp
    v_mid, tension = split_outputs(h)
    return HarmonicResponse(np.atleast_1d(np.asarray(frequency_hz, float)), v_mid, tension,
                            method="direct", modes=None, input=input, direction=direction, amplitude_m=amp)


# ----------------------------------------------------------------------------- test span
def test_span_accelerance(test_span, frequency_hz, loss_factor: float = 0.0):
    """Accelerance of the 7-pitch test span at the accelerometers per load-cell force.

    One span, horizontal, fixed at S = 0; the actuator at S = L prescribes U(L) = u e^{iwt}
    (V(L) = 0).  Quasi-static stretching gives the closed form (eqs 9, 11):
    ``B = C F`` (V(0) = 0), ``A = C F tan(aL/2)`` (V(L) = 0), and ``U(L) = F L + K int_0^L V = u``
    fixes F; the load-cell force is the dynamic tension ``EA F``.

    Returns
    -------
    (transverse, longitudinal) : complex ndarrays (F,)
        ``-w^2 V(S_a) / (EA F)`` and ``-w^2 U(S_a) / (EA F)`` at ``S_a`` = the accelerometer
        position (after ``accelerometer_after_pitch`` pitches), m s^-2 per N.
    """
    eta = check_range("loss factor", loss_factor, 0.0, 2.0)
    f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    if np.any(~np.isfinite(f)) or np.any(f <= 0):
        raise TrackvibError("frequency_hz must be finite and > 0 (in Hz) for the accelerance")
    tr = test_span.track
    p0, ea, rho = test_span.static_tension_n, tr.ea_n, tr.density_kg_per_m
    k = tr.weight_n_per_m / p0
    length = test_span.span_length_m
    s_a = test_span.accelerometer_after_pitch * test_span.pitch_length_m
    w = 2 * np.pi * f
    wt = w / np.sqrt(1 + 1j * eta)
    a = wt * np.sqrt(rho / p0)
    c = k * ea / (rho * wt * wt)
    t = np.tan(a * length / 2)

    def v_and_int(s):  # per unit F
        v = c * (t * np.sin(a * s) + np.cos(a * s) - 1)
        int_v = c * (t * (1 - np.cos(a * s)) / a + np.sin(a * s) / a - s)
        return v, int_v

    v_a, int_a = v_and_int(s_a)
    u_a = s_a + k * int_a                   # U(S_a) per unit F (G = 0)
    force = ea * (1 + 1j * eta)             # load-cell force per unit F (hysteretic EA)
    return -w**2 * v_a / force, -w**2 * u_a / force


test_span_accelerance.__test__ = False
