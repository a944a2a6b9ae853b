"""The track circuit of paper sec 4.1-4.2: eqs (13)-(16), the matrix R(w) of eq (24) and its roots.

A *span chain* is n spans joined by n - 1 wheels that are free to rotate (the paper's circuit:
front roadwheel -> span 1 -> idler -> span 2 -> roller 1 -> span 3 -> roller 2 -> span 4 ->
sprocket -> span 5 -> rear roadwheel; the 7-pitch test span is a chain of one span).  The chain
ends are fixed (U = V = 0 at the front and rear roadwheels).  At wheel i (between span i and
span i+1): V_i(L_i) = 0, V_{i+1}(0) = 0, U_i(L_i) = U_{i+1}(0) (eq 13, no slip) and
I_i theta_i'' = r_i (N_{i+1}(0) - N_i(L_i)) (eq 14) with theta_i = U_{i+1}(0) / r_i (eq 16),
N = EA eps the dynamic tension (eq 15).

Root finding is complete by construction: the number of natural frequencies below w is
counted exactly with the Wittrick-Williams theorem (J = J0 + s{K(w)}, K the dynamic stiffness
of the free wheel/node displacements, s{} its number of negative eigenvalues, J0 the count of
clamped-span frequencies), so every frequency below f_max is isolated in a bracket that holds
exactly one root (repeated roots are resolved to their multiplicity) before it is refined.
Two independent counts are implemented:

* ``quasi-static`` (fast path): K is the 4x4 tridiagonal wheel stiffness of the closed-form span
  stiffness EA / (L D(w)) (:func:`continuum.span.quasi_static_axial_factor`) and J0 the
  closed-form Irvine count; roots refined on the pole-free determinant det K * prod_i D_i cos x_i,
  or at the exact antisymmetric string value of a span when that is the isolated root.
* subdivision (both variants; the only one for ``dynamic``): each span is cut into pieces so
  short that no piece has a clamped frequency below 2 f_max (J0 = 0), the pieces' exact end
  stiffnesses (:func:`continuum.span.end_stiffness`) are assembled (block tridiagonal), the count
  is s{K} from a block LDL^T sweep, and the roots are refined on det K (pole-free in the band).

Mode shapes come from the null space of R(w) (:func:`chain_matrix`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .shared.errors import TrackvibError, check_positive
from .shared.layout import LAYOUT
from .span import (SpanElement, axial_factor_from_x, check_stretching, clamped_count_from_x, end_stiffness,
                   particular_coefficient, quasi_static_fields, transfer_matrix, wavenumber)

#: Unknown names per span, by stretching variant (see :func:`circuit_matrix`).
UNKNOWNS = {"quasi-static": ("A", "B", "F", "G"), "dynamic": ("U0", "eps0", "V0", "dV0")}

# Row layout of R (documented in circuit_matrix; stable: other modules put right-hand sides here)
ROW_FRONT_U, ROW_FRONT_V = 0, 1


def wheel_rows(wheel: int) -> dict:
    """Rows of R for wheel ``wheel`` (1-based, wheel i between span i and span i+1).

    Keys: ``"V_end"`` (V_i(L_i) = 0), ``"V_start"`` (V_{i+1}(0) = 0), ``"U_continuity"``
    (U_i(L_i) - U_{i+1}(0) = 0), ``"moment"`` (eq 14, divided by EA).
    """
    base = 2 + 4 * (wheel - 1)
    return {"V_end": base, "V_start": base + 1, "U_continuity": base + 2, "moment": base + 3}


def rear_rows(n_spans: int = LAYOUT.n_spans) -> dict:
    """Rows of the rear-roadwheel conditions: ``{"U": 4n - 2, "V": 4n - 1}`` (18, 19 for 5 spans);
    ``n_spans`` defaults to the circuit of ``data/layout.toml``."""
    return {"U": 4 * n_spans - 2, "V": 4 * n_spans - 1}


def column(span: int, name: str, stretching: str = "quasi-static") -> int:
    """Column of R (index into the coefficient vector) of unknown ``name`` of span ``span`` (1-based)."""
    return 4 * (span - 1) + UNKNOWNS[check_stretching(stretching)].index(name)


@dataclass(frozen=True)
class SpanChain:
    """Spans joined by free wheels, fixed at both ends (SI units).

    Parameters
    ----------
    spans : tuple of SpanElement
        Span 1 .. n in circuit order.
    wheel_radii_m : tuple of float
        r_i of the n - 1 wheels, m (wheel i between span i and span i+1).
    wheel_inertias_kg_m2 : tuple of float
        I_i of the wheels, kg m^2.
    held_wheels : tuple of int
        Wheels (1-based) whose rotation is prescribed (e.g. a driven sprocket): ``U_i(L_i) =
        U_{i+1}(0) = 0`` replaces eqs (13)-(14) there; the limit of an infinite inertia.
        Default none (the paper: every wheel free).
    contact_lengths_m : tuple of float
        Longitudinal compliance of the track's hold on the wheel at each span end, as the length
        EA / k_c (m) of a massless spring k_c between the span end and the wheel rim (or the fixed
        end), ``2 n`` values: (start of span 1, end of span 1, start of span 2, ..., end of span n).
        The rim moves by U(0) - l_c eps(0) at a span start and U(L) + l_c eps(L) at an end, and
        the wheel conditions (eqs 13, 14, 16, a held wheel, the fixed ends) act on the rim.
        Default none (the paper: rigid hold); a realised multibody wheel contact is not rigid
        (:func:`comparisons.realised.contact_lengths_m`).  Found by the subdivision count only.
    """

    spans: tuple
    wheel_radii_m: tuple = ()
    wheel_inertias_kg_m2: tuple = ()
    held_wheels: tuple = ()
    contact_lengths_m: tuple = ()

    def __post_init__(self):
        if len(self.spans) < 1:
            raise TrackvibError("a span chain needs at least one span")
        n_w = len(self.spans) - 1
        if len(self.wheel_radii_m) != n_w or len(self.wheel_inertias_kg_m2) != n_w:
            raise TrackvibError(f"a chain of {len(self.spans)} spans needs {n_w} wheel radii and inertias")
        for i, (r, inertia) in enumerate(zip(self.wheel_radii_m, self.wheel_inertias_kg_m2), 1):
            check_positive(f"wheel {i} radius_m", r, "m")
            check_positive(f"wheel {i} inertia_kg_m2", inertia, "kg m^2")
        for h in self.held_wheels:
            if not (isinstance(h, int) and 1 <= h <= n_w):
                raise TrackvibError(f"held wheel must be a wheel number in [1, {n_w}], got {h!r}")
        if self.contact_lengths_m:
            if len(self.contact_lengths_m) != 2 * len(self.spans):
                raise TrackvibError(f"contact_lengths_m needs {2 * len(self.spans)} values (start and end of "
                                    f"every span), got {len(self.contact_lengths_m)}")
            for c in self.contact_lengths_m:
                if not (math.isfinite(float(c)) and float(c) >= 0.0):
                    raise TrackvibError(f"contact lengths must be finite and >= 0 m, got {c!r}")
        ea = {s.ea_n for s in self.spans}
        if len(ea) != 1:
            raise TrackvibError("all spans of a chain must share one EA (paper sec 4.1 assumption 2)")

    @classmethod
    def from_circuit(cls, params, held_wheels: tuple = (), contact_lengths_m: tuple = ()) -> "SpanChain":
        """The circuit of a :class:`continuum.shared.params.CircuitParameters` (``held_wheels``,
        ``contact_lengths_m``: see the class)."""
        spans = tuple(SpanElement.from_track(params.track, params.static_tension_n, length, theta)
                      for length, theta in zip(params.span_lengths_m, params.span_inclinations_rad))
        return cls(spans, tuple(params.wheel_radii_m), tuple(params.wheel_inertias_kg_m2), tuple(held_wheels),
                   tuple(float(c) for c in contact_lengths_m))

    @classmethod
    def from_test_span(cls, params, inclination_rad: float = 0.0) -> "SpanChain":
        """The fixed-fixed test span of a :class:`continuum.shared.params.TestSpanParameters` (horizontal)."""
        return cls((SpanElement.from_track(params.track, params.static_tension_n, params.span_length_m,
                                           inclination_rad),))

    @property
    def n_spans(self) -> int:
        return len(self.spans)

    @property
    def wheel_masses_kg(self) -> np.ndarray:
        """Equivalent translational masses I_i / r_i^2 at the pitch line, kg."""
        return np.array(self.wheel_inertias_kg_m2) / np.array(self.wheel_radii_m) ** 2

    @property
    def ea_n(self) -> float:
        return self.spans[0].ea_n


def _omega_array(omega_rad_s):
    w = np.asarray(omega_rad_s, dtype=float)
    if not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise TrackvibError(f"omega_rad_s must be positive finite (> 0 rad/s), got {omega_rad_s!r}")
    return w


# ----------------------------------------------------------------------------- R(w), eq (24)
def _span_rows(span: SpanElement, w, stretching):
    """End values of (U, N/EA, V) at S = 0 and S = L per unknown: arrays (..., 3, 4) each."""
    if stretching == "quasi-static":
        a = wavenumber(span, w)
        c = particular_coefficient(span, w)
        length, k = span.length_m, span.curvature_per_m
        sin, cos = np.sin(a * length), np.cos(a * length)
        zero, one = np.zeros_like(w), np.ones_like(w)
        start = np.stack([np.stack([zero, zero, zero, one], -1),       # U(0) = G
                          np.stack([zero, zero, one, zero], -1),       # N(0)/EA = F
                          np.stack([zero, one, -c, zero], -1)], -2)    # V(0) = B - C F
        u_end = np.stack([k * (1 - cos) / a, k * sin / a, length - k * c * length, one], -1)
        end = np.stack([u_end,
                        np.stack([zero, zero, one, zero], -1),
                        np.stack([sin, cos, -c, zero], -1)], -2)
        return start, end
    t = transfer_matrix(span, w, span.length_m, "dynamic")  # z = (U, eps, V, V')
    eye = np.broadcast_to(np.eye(4)[[0, 1, 2]], t.shape[:-2] + (3, 4))
    return eye, t[..., [0, 1, 2], :]


def _with_contact(start, end, l_start, l_end):
    """Span end rows with the U row moved to the wheel rim across a contact spring (see SpanChain)."""
    start, end = start.copy(), end.copy()
    start[..., 0, :] = start[..., 0, :] - float(l_start) * start[..., 1, :]
    end[..., 0, :] = end[..., 0, :] + float(l_end) * end[..., 1, :]
    return start, end


def chain_matrix(chain: SpanChain, omega_rad_s, stretching: str = "quasi-static") -> np.ndarray:
    """R(w) of a span chain, shape (..., 4n, 4n); see :func:`circuit_matrix` for the layout."""
    check_stretching(stretching)
    w = _omega_array(omega_rad_s)
    n = chain.n_spans
    r = np.zeros(w.shape + (4 * n, 4 * n))
    rows = [_span_rows(s, w, stretching) for s in chain.spans]
    if chain.contact_lengths_m:   # wheel conditions act on the rim: U_rim = U -+ l_c N / EA
        rows = [_with_contact(st, en, chain.contact_lengths_m[2 * j], chain.contact_lengths_m[2 * j + 1])
                for j, (st, en) in enumerate(rows)]
    masses = chain.wheel_masses_kg
    U, N, V = 0, 1, 2
    start0, _ = rows[0]
    r[..., ROW_FRONT_U, 0:4] = start0[..., U, :]
    r[..., ROW_FRONT_V, 0:4] = start0[..., V, :]
    for i in range(n - 1):  # wheel i+1 between span i+1 and span i+2 (1-based)
        base = 2 + 4 * i
        _, end_i = rows[i]
        start_j, _ = rows[i + 1]
        ci, cj = slice(4 * i, 4 * i + 4), slice(4 * i + 4, 4 * i + 8)
        r[..., base + 0, ci] = end_i[..., V, :]
        r[..., base + 1, cj] = start_j[..., V, :]
        if i + 1 in chain.held_wheels:   # rotation prescribed: U_i(L_i) = 0, U_{i+1}(0) = 0
            r[..., base + 2, ci] = end_i[..., U, :]
            r[..., base + 3, cj] = start_j[..., U, :]
            continue
        r[..., base + 2, ci] = end_i[..., U, :]
        r[..., base + 2, cj] = -start_j[..., U, :]
        wheel_term = (w * w * masses[i] / chain.ea_n)[..., None]
        r[..., base + 3, cj] = start_j[..., N, :] + wheel_term * start_j[..., U, :]
        r[..., base + 3, ci] = -end_i[..., N, :]
    _, end_n = rows[-1]
    r[..., 4 * n - 2, 4 * n - 4:] = end_n[..., U, :]
    r[..., 4 * n - 1, 4 * n - 4:] = end_n[..., V, :]
    return r


def circuit_matrix(params, omega_rad_s, stretching: str = "quasi-static") -> np.ndarray:
    """The circuit matrix R(w) of eq (24): R(w) a = 0 at a natural frequency.

    Parameters
    ----------
    params : CircuitParameters
        The circuit (:func:`continuum.shared.params.load_circuit`).
    omega_rad_s : float or array
        Circular frequency w > 0, rad/s (arrays give stacked matrices).
    stretching : {"quasi-static", "dynamic"}

    Returns
    -------
    ndarray, shape (..., 20, 20), real.

    Notes
    -----
    **Unknowns** (columns), 4 per span, span i (1-based) in columns 4(i-1) .. 4(i-1)+3:

    * quasi-static: (A_i, B_i, F_i, G_i) of eqs (9), (11): V = A sin aS + B cos aS - C F,
      U = F S + K int V + G; A, B, G in m, F = dynamic strain (dimensionless).
    * dynamic: the state at S = 0, (U_i(0) [m], eps_i(0) [-], V_i(0) [m], V_i'(0) [-]);
      z(S) = exp(M S) z(0) (:func:`continuum.span.transfer_matrix`).

    **Rows** (same in both variants; a right-hand side b in ``R a = b`` prescribes the value):

    * row 0: U_1(0) [m] and row 1: V_1(0) [m] -- front roadwheel (eq 17; eq 19 for V_1(0));
    * rows 2 + 4(i-1) + (0, 1, 2, 3) for wheel i = 1..4 (idler, roller 1, roller 2, sprocket):
      +0: V_i(L_i) [m] (eq 19/21), +1: V_{i+1}(0) [m] (eq 20/22), +2: U_i(L_i) - U_{i+1}(0) [m]
      (eq 13), +3: (N_{i+1}(0) - N_i(L_i) + w^2 (I_i / r_i^2) U_{i+1}(0)) / EA (eq 14 with eq 16,
      dimensionless; a torque T on the wheel enters as -T / (r_i EA));
    * row 18: U_5(L_5) [m] and row 19: V_5(L_5) [m] -- rear roadwheel (eq 18; eq 22).

    :func:`wheel_rows`, :func:`rear_rows` and :func:`column` return these indices by name.
    """
    return chain_matrix(SpanChain.from_circuit(params), omega_rad_s, stretching)


# ----------------------------------------------------------------------------- fields from a
def span_fields(chain: SpanChain, omega_rad_s: float, coefficients, span: int, s_m,
                stretching: str = "quasi-static"):
    """U_i(S), V_i(S) and the dynamic strain eps_i(S) of span ``span`` (1-based).

    Parameters
    ----------
    coefficients : array (4n,) or (4n, k)
        Solution(s) a of R(w) a = b; k columns give k solutions at once.
    s_m : array_like
        Positions along the span, m.

    Returns
    -------
    (U, V, strain) : arrays shaped ``s_m.shape (+ (k,))`` (m, m, dimensionless).
        The dynamic tension is ``EA * strain``, N.
    """
    check_stretching(stretching)
    w = float(_omega_array(omega_rad_s))
    a = np.asarray(coefficients)
    sp = chain.spans[span - 1]
    block = a[4 * (span - 1): 4 * span]
    s = np.asarray(s_m, dtype=float)
    if stretching == "quasi-static":
        if block.ndim == 1:
            return quasi_static_fields(sp, w, block, s)
        u, v, e = quasi_static_fields(sp, w, [block[j][None, :] for j in range(4)], s[..., None])
        return u, v, np.broadcast_to(e, u.shape)
    z = transfer_matrix(sp, w, s, "dynamic") @ block  # (..., 4) or (..., 4, k)
    return z[..., 0, :] if block.ndim > 1 else z[..., 0], \
        z[..., 2, :] if block.ndim > 1 else z[..., 2], \
        z[..., 1, :] if block.ndim > 1 else z[..., 1]


def wheel_rotations(chain: SpanChain, omega_rad_s: float, coefficients,
                    stretching: str = "quasi-static") -> np.ndarray:
    """theta_i = U_{i+1}(0) / r_i (eq 16) of the n - 1 wheels, rad (shape (n-1,) or (n-1, k))."""
    out = []
    for i, r in enumerate(chain.wheel_radii_m):
        u, _, _ = span_fields(chain, omega_rad_s, coefficients, i + 2, 0.0, stretching)
        out.append(u / r)
    return np.array(out)


# ----------------------------------------------------------------------------- exact counts
def _span_x(chain: SpanChain, w):
    """x_i = a_i L_i / 2 of every span, (..., n), and the spans' lambda_I^2, (n,)."""
    half = np.array([0.5 * s.length_m / s.transverse_wave_speed_m_s for s in chain.spans])
    lam2 = np.array([s.irvine_lambda_sq for s in chain.spans])
    return np.asarray(w)[..., None] * half, lam2


def _quasi_static_wheel_stiffness(chain: SpanChain, w):
    """Tridiagonal wheel stiffness (diag (..., n-1), off (..., n-2)) and span axial factors."""
    x, lam2 = _span_x(chain, w)
    d_fac, p_fac = axial_factor_from_x(x, lam2)
    k = np.array([s.ea_n / s.length_m for s in chain.spans]) / d_fac  # (..., n)
    masses = chain.wheel_masses_kg
    diag = k[..., :-1] + k[..., 1:] - (w * w)[..., None] * masses
    off = -k[..., 1:-1]
    if chain.held_wheels:   # a held wheel has no DOF: a decoupled positive unit (after scaling) entry
        diag, off = diag.copy(), off.copy()
        unit = chain.ea_n / min(s.length_m for s in chain.spans)
        for h in chain.held_wheels:
            diag[..., h - 1] = unit
            if h - 2 >= 0:
                off[..., h - 2] = 0.0
            if h - 1 < off.shape[-1]:
                off[..., h - 1] = 0.0
    return diag, off, p_fac


def _sturm(diag, off):
    """LDL^T pivots of symmetric tridiagonal matrices (no pivoting); (..., m)."""
    piv = np.empty_like(diag)
    if diag.shape[-1] == 0:
        return piv
    piv[..., 0] = diag[..., 0]
    for j in range(1, diag.shape[-1]):
        piv[..., j] = diag[..., j] - off[..., j - 1] ** 2 / piv[..., j - 1]
    return piv


def _quasi_static_count(chain: SpanChain, w):
    """Exact number of quasi-static natural frequencies below w, plus the antisymmetric count."""
    x, lam2 = _span_x(chain, w)
    a_c, s_c = clamped_count_from_x(x, lam2)
    antisym, sym = a_c.sum(axis=-1), s_c.sum(axis=-1)
    diag, off, _ = _quasi_static_wheel_stiffness(chain, w)
    negative = np.sum(_sturm(diag, off) < 0, axis=-1)
    return antisym + sym + negative, antisym


def _quasi_static_determinant(chain: SpanChain, w):
    """Pole-free det K(w) * prod_i P_i(w) (scaled); zero exactly at the coupled roots."""
    diag, off, p_fac = _quasi_static_wheel_stiffness(chain, w)
    scale = chain.ea_n / min(s.length_m for s in chain.spans)
    return np.prod(_sturm(diag / scale, off / scale), axis=-1) * np.prod(p_fac, axis=-1)


class _Subdivision:
    """Dynamic stiffness of the chain with each span cut into short pieces (block tridiagonal).

    Nodes run along the chain: the interior nodes of each span (DOFs u, v) and the wheel nodes
    (u only; their v is fixed and carried as a decoupled unit entry).  Each piece joins two
    consecutive nodes, so the assembled matrix is block tridiagonal with 2x2 blocks; its inertia
    (Sylvester count) and determinant come from a block LDL^T sweep.  Every DOF is scaled by
    sqrt(h / EA) or sqrt(h / P0) (a fixed congruence: inertia and root positions unchanged).
    """

    def __init__(self, chain: SpanChain, omega_max: float, stretching: str):
        self.chain, self.stretching = chain, stretching
        self.span_pieces = []      # per span: the piece element
        self.pieces = []           # (span index, node a or None, node b or None)
        self.node_scale = []       # per node (s_u, s_v)
        self.node_mass = []        # per node: wheel mass I/r^2 (0 for interior nodes)
        self.node_is_wheel = []
        self.held_nodes = []
        h_min = min(s.length_m for s in chain.spans)
        a = None
        for j, s in enumerate(chain.spans):
            # no clamped piece frequency below 2 omega_max: pi c_t / h >= 2 omega_max, with a 10 %
            # margin: a piece with a h = pi / 2 exactly at omega_max (L / h_max an integer, e.g.
            # fmax = 6.5 c / 2L) has a numerically singular stiffness there and the count at the
            # band top came out one too high (found by hypothesis); a h <= 0.45 pi keeps clear of it
            h_max = 0.9 * math.pi * s.transverse_wave_speed_m_s / (2.0 * omega_max)
            m = max(1, math.ceil(s.length_m / h_max))
            piece = SpanElement(s.length_m / m, s.tension_n, s.ea_n, s.density_kg_per_m, s.curvature_per_m)
            h_min = min(h_min, piece.length_m)
            self.span_pieces.append(piece)
            contact = chain.contact_lengths_m[2 * j: 2 * j + 2] if chain.contact_lengths_m else (0.0, 0.0)
            if contact[0] > 0:   # rim (a) -- spring -- span start node
                c = self._add_node(None, 0.0, True)
                self.pieces.append((("spring", s.ea_n / contact[0]), a, c))
                a = c
            for p in range(m):
                if p == m - 1 and contact[1] > 0:   # span end node -- spring -- rim
                    c = self._add_node(None, 0.0, True)
                    self.pieces.append((j, a, c))
                    a = c
                    j_piece = ("spring", s.ea_n / contact[1])
                else:
                    j_piece = j
                if p < m - 1:
                    b = self._add_node((math.sqrt(piece.length_m / s.ea_n), math.sqrt(piece.length_m / s.tension_n)),
                                       0.0, False)
                elif j < chain.n_spans - 1:
                    b = self._add_node(None, chain.wheel_masses_kg[j], True)
                    if j + 1 in chain.held_wheels:
                        self.held_nodes.append(b)
                else:
                    b = None
                self.pieces.append((j_piece, a, b))
                a = b
        wheel_scale = (math.sqrt(h_min / chain.ea_n), 1.0)
        self.node_scale = [wheel_scale if sc is None else sc for sc in self.node_scale]
        self.n_nodes = len(self.node_scale)

    def _add_node(self, scale, mass, is_wheel):
        self.node_scale.append(scale)
        self.node_mass.append(mass)
        self.node_is_wheel.append(is_wheel)
        return len(self.node_scale) - 1

    def blocks(self, w):
        """Diagonal blocks (n_nodes, ..., 2, 2) and off-diagonal blocks (n_nodes - 1, ..., 2, 2)."""
        ke = [end_stiffness(p, w, self.stretching) for p in self.span_pieces]
        diag = np.zeros((self.n_nodes,) + w.shape + (2, 2))
        off = np.zeros((max(self.n_nodes - 1, 0),) + w.shape + (2, 2))
        sc = np.array(self.node_scale)
        for j, a, b in self.pieces:
            if isinstance(j, tuple):   # contact spring k_c on u
                k = np.zeros(w.shape + (4, 4))
                k[..., 0, 0] = k[..., 2, 2] = j[1]
                k[..., 0, 2] = k[..., 2, 0] = -j[1]
            else:
                k = ke[j]
            if a is not None:
                diag[a] += k[..., :2, :2] * np.outer(sc[a], sc[a])
            if b is not None:
                diag[b] += k[..., 2:, 2:] * np.outer(sc[b], sc[b])
            if a is not None and b is not None:
                off[a] = k[..., :2, 2:] * np.outer(sc[a], sc[b])
        held = set(self.held_nodes)
        for n, (wheel, mass) in enumerate(zip(self.node_is_wheel, self.node_mass)):
            if n in held:  # rotation prescribed: u fixed as well
                diag[n][..., 0, :] = 0.0
                diag[n][..., :, 0] = 0.0
                diag[n][..., 0, 0] = 1.0
                if n > 0:
                    off[n - 1][..., :, 0] = 0.0
                if n < self.n_nodes - 1:
                    off[n][..., 0, :] = 0.0
            if wheel:  # v fixed at the wheel: decouple it as a unit entry
                diag[n][..., 0, 0] -= w * w * mass * sc[n, 0] ** 2
                diag[n][..., 1, :] = 0.0
                diag[n][..., :, 1] = 0.0
                diag[n][..., 1, 1] = 1.0
                if n > 0:
                    off[n - 1][..., :, 1] = 0.0
                if n < self.n_nodes - 1:
                    off[n][..., 1, :] = 0.0
        return diag, off

    def inertia_and_det(self, w):
        """(number of negative eigenvalues, determinant) of the scaled stiffness, per w."""
        w = np.asarray(w, dtype=float)
        diag, off = self.blocks(w)
        neg = np.zeros(w.shape, dtype=int)
        det = np.ones(w.shape)
        if self.n_nodes == 0:
            return neg, det
        broken = np.zeros(w.shape, dtype=bool)
        p = diag[0]
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            for n in range(self.n_nodes):
                d = p[..., 0, 0] * p[..., 1, 1] - p[..., 0, 1] * p[..., 1, 0]
                tr = p[..., 0, 0] + p[..., 1, 1]
                neg += (d < 0).astype(int) + 2 * ((d > 0) & (tr < 0)).astype(int)
                det = det * d
                broken |= ~np.isfinite(d) | (d == 0)
                if n < self.n_nodes - 1:
                    inv = np.empty_like(p)
                    inv[..., 0, 0] = p[..., 1, 1] / d
                    inv[..., 1, 1] = p[..., 0, 0] / d
                    inv[..., 0, 1] = -p[..., 0, 1] / d
                    inv[..., 1, 0] = -p[..., 1, 0] / d
                    b = off[n]
                    p = diag[n + 1] - np.swapaxes(b, -1, -2) @ inv @ b
        if np.any(broken):
            # a leading block is exactly singular at this w (commensurate pieces): no-pivot LDL
            # breaks down although K itself is regular; count on the assembled matrix instead
            lam = np.linalg.eigvalsh(self._dense(diag[:, broken], off[:, broken]))
            neg[broken] = np.sum(lam < 0, axis=-1)
            det[broken] = np.prod(lam, axis=-1)
        return neg, det

    def _dense(self, diag, off):
        """Assembled (..., 2 n_nodes, 2 n_nodes) matrix from the blocks."""
        n = self.n_nodes
        k = np.zeros(diag.shape[1:-2] + (2 * n, 2 * n))
        for i in range(n):
            k[..., 2 * i:2 * i + 2, 2 * i:2 * i + 2] = diag[i]
            if i < n - 1:
                k[..., 2 * i:2 * i + 2, 2 * i + 2:2 * i + 4] = off[i]
                k[..., 2 * i + 2:2 * i + 4, 2 * i:2 * i + 2] = np.swapaxes(off[i], -1, -2)
        return k

    def count(self, w):
        return self.inertia_and_det(w)[0]

    def determinant(self, w):
        return self.inertia_and_det(w)[1]


def eigenvalue_count(chain: SpanChain, omega_rad_s, stretching: str = "quasi-static",
                     method: str = "auto") -> np.ndarray:
    """Exact number of natural frequencies strictly below w (Wittrick-Williams), per w.

    ``method``: ``"closed-form"`` (quasi-static only), ``"subdivision"``, or ``"auto"``
    (closed form for quasi-static, subdivision for dynamic).
    """
    check_stretching(stretching)
    w = _omega_array(omega_rad_s)
    if chain.contact_lengths_m and method == "auto":
        method = "subdivision"   # the closed-form count has no contact springs
    method = _method(stretching, method)
    if method == "closed-form":
        return _quasi_static_count(chain, w)[0]
    return _Subdivision(chain, float(np.max(w)), stretching).count(w)


def _method(stretching, method):
    if method == "auto":
        return "closed-form" if stretching == "quasi-static" else "subdivision"
    if method not in ("closed-form", "subdivision"):
        raise TrackvibError(f"unknown root-finding method {method!r}; valid: auto, closed-form, subdivision")
    if method == "closed-form" and stretching != "quasi-static":
        raise TrackvibError("the closed-form count exists for quasi-static stretching only")
    return method


# ----------------------------------------------------------------------------- roots
def _illinois(f, lo, hi, flo, fhi, rtol=1e-14, max_iter=100):
    """Vectorised Illinois (modified regula falsi) on brackets with f(lo) f(hi) < 0."""
    lo, hi, flo, fhi = (np.array(x, dtype=float) for x in (lo, hi, flo, fhi))
    side = np.zeros(lo.shape, dtype=int)
    for _ in range(max_iter):
        active = (hi - lo) > rtol * hi
        if not np.any(active):
            break
        x = (lo * fhi - hi * flo) / (fhi - flo)
        bad = ~np.isfinite(x) | (x <= lo) | (x >= hi)
        x = np.where(bad, 0.5 * (lo + hi), x)
        fx = np.where(active, f(np.where(active, x, hi)), 0.0)
        same_lo = np.sign(fx) == np.sign(flo)
        upd_lo = active & same_lo
        upd_hi = active & ~same_lo
        lo = np.where(upd_lo, x, lo)
        flo = np.where(upd_lo, fx, flo)
        hi = np.where(upd_hi, x, hi)
        fhi = np.where(upd_hi, fx, fhi)
        # Illinois: halve the stale end's value when the same end is kept twice
        fhi = np.where(upd_lo & (side == 1), fhi * 0.5, fhi)
        flo = np.where(upd_hi & (side == -1), flo * 0.5, flo)
        side = np.where(upd_lo, 1, np.where(upd_hi, -1, side))
        done = fx == 0.0
        lo = np.where(active & done, x, lo)
        hi = np.where(active & done, x, hi)
    return 0.5 * (lo + hi)


def _isolate(count, w_max, n_grid, rtol=1e-12):
    """Brackets (lo, hi, multiplicity) holding all roots below w_max, each one distinct root."""
    grid = np.linspace(0.0, w_max, n_grid + 1)
    counts = np.concatenate([[0], count(grid[1:])])
    lo, hi = grid[:-1], grid[1:]
    nlo, nhi = counts[:-1], counts[1:]
    keep = nhi > nlo
    lo, hi, nlo, nhi = lo[keep], hi[keep], nlo[keep], nhi[keep]
    done = []
    for _ in range(200):
        multi = (nhi - nlo) > 1
        tight = (hi - lo) <= rtol * hi
        fin = ~multi | tight
        done.extend(zip(lo[fin], hi[fin], nlo[fin], nhi[fin]))
        lo, hi, nlo, nhi = lo[~fin], hi[~fin], nlo[~fin], nhi[~fin]
        if lo.size == 0:
            break
        mid = 0.5 * (lo + hi)
        nmid = count(mid)
        lo = np.concatenate([lo, mid])
        hi = np.concatenate([mid, hi])
        nlo, nhi = np.concatenate([nlo, nmid]), np.concatenate([nmid, nhi])
        keep = nhi > nlo
        lo, hi, nlo, nhi = lo[keep], hi[keep], nlo[keep], nhi[keep]
    done.sort()
    return done, int(counts[-1])


def natural_frequencies(chain: SpanChain, fmax_hz: float, stretching: str = "quasi-static",
                        method: str = "auto", rtol: float = 1e-13):
    """Every natural frequency of the chain below ``fmax_hz``, each repeated by its multiplicity.

    Parameters
    ----------
    chain : SpanChain
    fmax_hz : float
        Upper end of the band, Hz (> 0).
    stretching : {"quasi-static", "dynamic"}
    method : {"auto", "closed-form", "subdivision"}
        Eigenvalue count used for the isolation (see the module docstring).
    rtol : float
        Relative bracket width at which a root is accepted.

    Returns
    -------
    ndarray of circular frequencies, rad/s, ascending (length = exact count below fmax).
    """
    fmax_hz = check_positive("fmax_hz (fmax)", fmax_hz, "Hz")
    check_stretching(stretching)
    if chain.contact_lengths_m and method == "auto":
        method = "subdivision"   # the closed-form count has no contact springs
    method = _method(stretching, method)
    w_max = 2.0 * math.pi * fmax_hz
    if method == "closed-form":
        def count(w):
            return _quasi_static_count(chain, w)[0]
        n_grid = 64
    else:
        sub = _Subdivision(chain, w_max, stretching)
        count = sub.count
        n_grid = 48
    brackets, total = _isolate(count, w_max, n_grid, rtol)
    roots = []
    single = [(lo, hi, nlo) for lo, hi, nlo, nhi in brackets if nhi - nlo == 1 and hi - lo > rtol * hi]
    for lo, hi, nlo, nhi in brackets:
        if nhi - nlo > 1 or hi - lo <= rtol * hi:
            roots.extend([0.5 * (lo + hi)] * int(nhi - nlo))
    if single:
        lo, hi, nlo = (np.array(x) for x in zip(*single))
        if method == "closed-form":
            roots.extend(_refine_quasi_static(chain, lo, hi, rtol))
        else:
            roots.extend(_refine_subdivision(sub, lo, hi, nlo.astype(int), rtol))
    roots = np.sort(np.array(roots, dtype=float))
    if roots.size != total:  # cannot happen unless the count is inconsistent
        raise TrackvibError(f"root finding found {roots.size} roots but the exact count is {total} below "
                            f"{fmax_hz:g} Hz; completeness could not be certified (try another --fmax)")
    return roots


def _refine_quasi_static(chain, lo, hi, rtol):
    _, a_lo = _quasi_static_count(chain, lo)
    _, a_hi = _quasi_static_count(chain, hi)
    out = np.empty(lo.shape)
    anti = a_hi > a_lo
    if np.any(anti):  # isolated root is an uncoupled antisymmetric span mode: exact string value
        for idx in np.flatnonzero(anti):
            cands = []
            for s in chain.spans:
                step = 2.0 * math.pi * s.transverse_wave_speed_m_s / s.length_m
                n = math.floor(hi[idx] / step)
                if n >= 1 and lo[idx] < n * step <= hi[idx]:
                    cands.append(n * step)
            out[idx] = cands[0]
    coupled = ~anti
    if np.any(coupled):
        def f(w):
            return _quasi_static_determinant(chain, w)
        l, h = lo[coupled], hi[coupled]
        out[coupled] = _illinois_or_bisect(f, lambda w: _quasi_static_count(chain, w)[0], l, h, rtol)
    return list(out)


def _bisect_count(count, lo, hi, rtol):
    """Bisection on the exact count: the root is where count(w) steps up by one (vectorised)."""
    lo, hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
    n_lo = count(lo)
    for _ in range(200):
        active = (hi - lo) > rtol * hi
        if not np.any(active):
            break
        mid = 0.5 * (lo + hi)
        up = count(mid) > n_lo
        hi = np.where(active & up, mid, hi)
        lo = np.where(active & ~up, mid, lo)
    return 0.5 * (lo + hi)


def _illinois_or_bisect(f, count, lo, hi, rtol):
    """Illinois where f changes sign over the isolating bracket, count bisection elsewhere."""
    flo, fhi = f(lo), f(hi)
    out = np.empty(lo.shape)
    sign_change = np.sign(flo) * np.sign(fhi) < 0
    if np.any(sign_change):
        out[sign_change] = _illinois(f, lo[sign_change], hi[sign_change], flo[sign_change], fhi[sign_change], rtol)
    if np.any(~sign_change):  # not expected; the exact count still pins the root
        out[~sign_change] = _bisect_count(count, lo[~sign_change], hi[~sign_change], rtol)
    return out


def _refine_subdivision(sub, lo, hi, nlo, rtol):
    # det of the pole-free assembled stiffness changes sign exactly once in an isolating bracket
    return list(_illinois_or_bisect(sub.determinant, sub.count, lo, hi, rtol))


# ----------------------------------------------------------------------------- null vectors
def null_vectors(chain: SpanChain, omega_rad_s, multiplicity: int = 1,
                 stretching: str = "quasi-static", all_vectors: bool = False):
    """Coefficient vector(s) a with R(w) a = 0 at a natural frequency.

    Taken from the smallest right singular vectors of R itself (its columns are O(1) in the
    documented units).  R's columns are *not* normalised at the root: at an antisymmetric span
    root the A_i column vanishes identically (that column *is* the null vector), and dividing
    it by its norm would turn round-off into an O(1) column (the paper-notes trap).

    Returns
    -------
    (vectors (4n, multiplicity), singular values (4n,)) for a scalar ``omega_rad_s``; with
    ``all_vectors`` (any shape of w) the array (..., 4n, 4n) of all right singular vectors as
    columns, in descending singular value (the null vectors last).
    """
    r = chain_matrix(chain, omega_rad_s, stretching)
    _, sv, vt = np.linalg.svd(r)
    v = np.swapaxes(vt, -1, -2)
    if all_vectors:
        return v
    return v[:, -multiplicity:], sv
