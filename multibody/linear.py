"""Statics -> linearisation helpers for exudyn models: static solve, modes, classification, FRF.

Linearisation in exudyn is about the *initial* state: :func:`solve_statics` solves the static
equilibrium and copies the Current state to Initial, so that :func:`linearized_system`
(``mbs.ComputeLinearizedSystem``: M, K with the geometric stiffness of the spring connectors, D)
and :func:`linear_modes` describe small motions about the sagged, tensioned equilibrium.

Prescribed coordinates (e.g. an actuator point held by ``CoordinateConstraint``s) are handled by
**partitioning, not penalties**: the linearised ODE2 system is split into free (f) and prescribed
(p) coordinates; the modes are those of (K_ff, M_ff) (the prescribed coordinates held fixed, the
algebraic equations ignored), and a prescribed harmonic motion u_p enters as the load
-(K_fp + i w D_fp - w^2 M_fp) u_p on the free coordinates.  The reaction on the prescribed
coordinates, R = K_pf x_f + K_pp u_p (+ i w D_p. x), is the force the
connectors attached to the support carry (a load cell's force; the support body's own inertia
is excluded).

Modal FRF (the paper's eqs (24)-(30) applied to the multibody's own modes, all modes retained):
x_f(w) = sum_j phi_j phi_j^T F(w) / (w_j^2 - w^2 + 2 i zeta w_j w), phi mass-normalised.
:func:`direct_frf` solves (K - w^2 M + i w D) x = F with the physical damping matrix instead (used
to check time integration with the same damping).

Public API
----------
``solve_statics(mbs, *, load_steps=1, stabilizer=0.0, relative_tolerance=1e-8, max_iterations=50)
-> exudyn.SimulationSettings``; ``linearized_system(mbs, prescribed_coordinates=()) -> LinearSystem``;
``linear_modes(system, n_modes=None, fmax_hz=None) -> Modes``; ``exudyn_frequencies_hz(mbs, constrained_coordinates)``;
``classify_modes(chain, mbs, shapes, tolerance=1e-3) -> (kinds, node_counts, longitudinal_fraction)``;
``modal_frf(system, modes, frequencies_hz, prescribed_amplitude, damping_ratio) -> HarmonicResponse``;
``direct_frf(system, frequencies_hz, prescribed_amplitude) -> HarmonicResponse``.

Units: SI (kg, N/m, s); frequencies in Hz where named ``_hz``; shapes in ODE2 coordinates (m, rad).
"""
from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from continuum.shared.errors import TrackvibError, check_int, check_positive, check_range


# ----------------------------------------------------------------------------- statics
@contextmanager
def quiet_exudyn():
    """Silence exudyn's console output (solver banners would corrupt the CLI's JSON stdout)."""
    import exudyn as exu
    old = exu.config.printToConsole
    exu.config.printToConsole = False
    try:
        yield
    finally:
        exu.config.printToConsole = old


def quiet_settings(s):
    """Switch off files, timers and statistics in ``exudyn.SimulationSettings`` ``s``; returns ``s``."""
    s.show.computationTime = False
    s.show.statistics = False
    s.show.globalTimers = False
    s.solution.file.write = False
    s.solution.sensors.writeHeader = False
    s.timeIntegration.verboseMode = 0
    s.staticSolver.verboseMode = 0
    return s


def solve_statics(mbs, *, load_steps: int = 1, stabilizer: float = 0.0, relative_tolerance: float = 1e-8,
                  absolute_tolerance: float = 1e-10, max_iterations: int = 50, settings=None):
    """Static equilibrium of an assembled ``mbs``; on success Current -> Initial.

    Parameters
    ----------
    load_steps : int
        Number of load steps (loads ramped linearly); 1 when the reference is close to equilibrium.
    stabilizer : float
        ``staticSolver.stabilizerODE2term`` (mass-proportional regularisation, ~1e2 from a
        stress-free start; 0 from a good start).
    relative_tolerance, absolute_tolerance : float
        Newton tolerances.
    max_iterations : int
        Newton iterations per load step.
    settings : exudyn.SimulationSettings, optional
        Start from these settings (copied fields are overwritten).

    Returns
    -------
    exudyn.SimulationSettings
        The settings used (reuse for linearisation).

    Raises
    ------
    TrackvibError
        If exudyn reports no convergence or the state is not finite.  The caller must still check
        the physics of the state (tension, sag): a converged state can be spurious.
    """
    import exudyn as exu
    s = exu.SimulationSettings() if settings is None else settings
    s.staticSolver.verboseMode = 0
    s.staticSolver.numberOfLoadSteps = check_int("load_steps", load_steps, 1)
    s.staticSolver.stabilizerODE2term = float(stabilizer)
    s.staticSolver.newton.relativeTolerance = float(relative_tolerance)
    s.staticSolver.newton.absoluteTolerance = float(absolute_tolerance)
    s.staticSolver.newton.maxIterations = check_int("max_iterations", max_iterations, 1)
    s.staticSolver.adaptiveStep = True
    quiet_settings(s)
    try:
        with quiet_exudyn():
            ok = mbs.SolveStatic(s, showHints=False, showCausingItems=False)
    except Exception as exc:  # exudyn raises on singular Jacobians
        raise TrackvibError(f"multibody static solve failed ({str(exc).splitlines()[0] if str(exc) else exc!r}): "
                            "Newton stalled above the tolerance or the stiffness is singular (is every pitch supported?)") from None
    if not ok:
        raise TrackvibError("multibody static solve did not converge (Newton failed)")
    q = mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Current)
    if not np.all(np.isfinite(q)):
        raise TrackvibError("multibody static solve returned a non-finite state")
    if s.staticSolver.stabilizerODE2term != 0.0:
        # the stabiliser term vanishes only at equilibrium; re-solve without it from the result
        mbs.systemData.SetSystemState(mbs.systemData.GetSystemState(exu.ConfigurationType.Current),
                                      exu.ConfigurationType.Initial)
        s.staticSolver.stabilizerODE2term = 0.0
        s.staticSolver.numberOfLoadSteps = 1
        with quiet_exudyn():
            ok = mbs.SolveStatic(s, showHints=False, showCausingItems=False)
        if not ok:
            raise TrackvibError("multibody static solve did not converge without the stabiliser")
    mbs.systemData.SetSystemState(mbs.systemData.GetSystemState(exu.ConfigurationType.Current),
                                  exu.ConfigurationType.Initial)
    return s


# ----------------------------------------------------------------------------- linearisation
@dataclass
class LinearSystem:
    """Linearised ODE2 system M q'' + D q' + K q = f about the initial (static) state.

    Attributes
    ----------
    mass, stiffness, damping : ndarray (n, n)
        Full ODE2 matrices (kg / N/m / N s/m in translational coordinates).
    free, prescribed : ndarray of int
        Free and prescribed coordinate indices.
    stiffness_asymmetry : float
        ||K - K^T|| / ||K|| before symmetrisation of the free block (should be ~1e-10).
    """

    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    free: np.ndarray
    prescribed: np.ndarray
    stiffness_asymmetry: float

    def block(self, matrix: str, rows: str, cols: str) -> np.ndarray:
        a = getattr(self, matrix)
        return a[np.ix_(getattr(self, rows), getattr(self, cols))]


def linearized_system(mbs, prescribed_coordinates=(), settings=None) -> LinearSystem:
    """M, K, D of the assembled ``mbs`` about its Initial state (``ComputeLinearizedSystem``).

    Parameters
    ----------
    prescribed_coordinates : sequence of int
        ODE2 indices held by constraints (removed from the free set; algebraic equations ignored).
    """
    import exudyn as exu
    s = exu.SimulationSettings() if settings is None else settings
    with quiet_exudyn():
        m, k, d = mbs.ComputeLinearizedSystem(s)[:3]
    m, k, d = (np.asarray(a, dtype=float) for a in (m, k, d))
    n = m.shape[0]
    prescribed = np.array(sorted(set(int(i) for i in prescribed_coordinates)), dtype=int)
    free = np.setdiff1d(np.arange(n), prescribed)
    kff = k[np.ix_(free, free)]
    # element-wise Frobenius norms (np.linalg.norm calls multi-threaded BLAS, slow on a busy 2-core box)
    norm = math.sqrt(float(np.sum(kff * kff)))
    diff = kff - kff.T
    asym = math.sqrt(float(np.sum(diff * diff))) / norm if norm > 0 else 0.0
    return LinearSystem(mass=m, stiffness=k, damping=d, free=free, prescribed=prescribed, stiffness_asymmetry=asym)


@dataclass
class Modes:
    """Undamped modes of the free coordinates.

    Attributes
    ----------
    frequencies_hz : ndarray (n,)
        Ascending natural frequencies, Hz.
    omega2 : ndarray (n,)
        Eigenvalues w^2, (rad/s)^2 (may be slightly negative for a mechanism).
    shapes : ndarray (n_ode2, n)
        Mass-normalised shapes as full ODE2 vectors (prescribed coordinates 0).
    """

    frequencies_hz: np.ndarray
    omega2: np.ndarray
    shapes: np.ndarray


def linear_modes(system: LinearSystem, n_modes: int | None = None, fmax_hz: float | None = None) -> Modes:
    """Eigen-solution of K_ff phi = w^2 M_ff phi (symmetrised K), mass-normalised.

    With a diagonal M_ff (rigid 2-D bodies referenced at their centres) the problem is brought to
    standard form D^-1/2 K D^-1/2 and, if that matrix is banded (a chain in pitch order), solved by
    LAPACK's banded solver; otherwise a dense generalized solve.

    Parameters
    ----------
    n_modes : int, optional
        Keep the lowest ``n_modes`` (default all).
    fmax_hz : float, optional
        Keep only modes below ``fmax_hz`` (computed selectively; cheaper).

    Raises
    ------
    TrackvibError
        If the stiffness is clearly indefinite (an unstable, i.e. wrong, static state).
    """
    mff = system.block("mass", "free", "free")
    kff = system.block("stiffness", "free", "free")
    kff = 0.5 * (kff + kff.T)
    mff = 0.5 * (mff + mff.T)
    n = len(kff)
    w2_max = None if fmax_hz is None else (2 * np.pi * check_positive("fmax", fmax_hz, "Hz")) ** 2
    diag = np.diag(mff)
    if np.all(diag > 0) and not np.any(mff - np.diag(diag)):
        dinv = 1.0 / np.sqrt(diag)
        a = kff * dinv[:, None] * dinv[None, :]
        rows, cols = np.nonzero(a)
        bw = int(np.max(np.abs(rows - cols))) if len(rows) else 0
        scale = float(np.max(np.abs(np.diag(a)))) if n else 1.0
        if bw < n // 4:
            ab = np.zeros((bw + 1, n))
            for k in range(bw + 1):
                ab[bw - k, k:] = np.diagonal(a, k)
            if w2_max is None:
                w2, y = scipy.linalg.eig_banded(ab)
            else:
                w2, y = scipy.linalg.eig_banded(ab, select="v", select_range=(-2.0 * scale, w2_max))
        elif w2_max is None:
            w2, y = np.linalg.eigh(a)
        else:
            w2, y = scipy.linalg.eigh(a, subset_by_value=(-2.0 * scale, w2_max))
        phi = y * dinv[:, None]
        # lowest eigenvalue (for the stability check) if not in the selection
        w2_min = w2[0] if len(w2) else scipy.linalg.eigh(a, eigvals_only=True, subset_by_index=(0, 0))[0]
    else:
        scale = float(np.max(np.abs(np.diag(kff))) / max(np.max(np.abs(np.diag(mff))), 1e-300))
        if w2_max is None:
            w2, phi = scipy.linalg.eigh(kff, mff, driver="gvd")
        else:
            w2, phi = scipy.linalg.eigh(kff, mff, subset_by_value=(-2.0 * scale, w2_max), driver="gvx")
        w2_min = w2[0] if len(w2) else scipy.linalg.eigh(kff, mff, eigvals_only=True, subset_by_index=(0, 0))[0]
    if w2_min < -1e-8 * max(scale, 1.0):
        raise TrackvibError(f"multibody linearised stiffness is indefinite (omega^2 = {w2_min:.3g}): "
                            "the static state is not a stable equilibrium")
    if n_modes is not None:
        n_modes = check_int("n_modes", n_modes, 1, len(w2))
        w2, phi = w2[:n_modes], phi[:, :n_modes]
    full = np.zeros((system.mass.shape[0], phi.shape[1]))
    full[system.free] = phi
    return Modes(frequencies_hz=np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi), omega2=w2, shapes=full)


def exudyn_frequencies_hz(mbs, constrained_coordinates=()) -> np.ndarray:
    """Frequencies (Hz) from exudyn's own ``ComputeODE2Eigenvalues`` (independent cross-check)."""
    cc = [int(i) for i in constrained_coordinates]
    vals, _ = mbs.ComputeODE2Eigenvalues(constrainedCoordinates=cc, ignoreAlgebraicEquations=bool(cc),
                                         convert2Frequencies=True, useAbsoluteValues=True)
    return np.sort(np.asarray(vals, dtype=float))


# ----------------------------------------------------------------------------- classification
def pitch_motion(chain, mbs, shapes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pitch-centre motion of shape(s) in each pitch's static (Current) frame.

    Parameters
    ----------
    shapes : ndarray (n_ode2,) or (n_ode2, n_modes)

    Returns
    -------
    tangential, normal, rotation : ndarray (N,) or (N, n_modes)
        Centre displacement along / normal to the static pitch axis (m) and rotation (rad).
    """
    idx = chain.ode2_indices(mbs)
    theta = chain.pitch_poses(mbs)[:, 2]
    q = np.asarray(shapes)
    dx, dy, dth = (q[idx[:, i]] for i in range(3))
    c, s = np.cos(theta), np.sin(theta)
    if q.ndim == 2:
        c, s = c[:, None], s[:, None]
    return c * dx + s * dy, -s * dx + c * dy, dth


def pin_motion(chain, mbs, shapes) -> tuple[np.ndarray, np.ndarray]:
    """Pin displacement (m) along / normal to the local chain tangent, one row per pin.

    The end pins of an open chain are the pitch-end points; inner pins the mean of the two
    pitch ends.  Tangent at a pin = mean of the adjacent pitch axes (small-angle mean).
    """
    t, nrm, rot = pitch_motion(chain, mbs, shapes)
    half = 0.5 * chain.pitch_length_m
    left_n, right_n = nrm - half * rot, nrm + half * rot
    if chain.closed:
        return 0.5 * (t + np.roll(t, 1, axis=0)), 0.5 * (left_n + np.roll(right_n, 1, axis=0))
    tang = np.concatenate([t[:1], 0.5 * (t[1:] + t[:-1]), t[-1:]])
    norm = np.concatenate([left_n[:1], 0.5 * (left_n[1:] + right_n[:-1]), right_n[-1:]])
    return tang, norm


def count_nodes(values, tolerance: float = 1e-3) -> int:
    """Sign changes of a sampled shape, ignoring entries below ``tolerance`` * max|value|."""
    v = np.asarray(values, dtype=float)
    big = np.abs(v) > tolerance * max(np.abs(v).max(), 1e-300)
    signs = np.sign(v[big])
    return int(np.count_nonzero(signs[1:] != signs[:-1]))


def classify_modes(chain, mbs, shapes, tolerance: float = 1e-3):
    """Kind and node count of each mode from the kinetic energy of the pitches.

    A mode is ``longitudinal`` when the kinetic energy of pitch-centre motion along the static
    pitch axes exceeds that of the motion normal to them plus the rotational energy, else
    ``transverse``.  Node count = sign changes of the dominant component sampled at the pins
    (inner nodes; a span mode with lambda = L/n has n-1).

    Parameters
    ----------
    shapes : ndarray (n_ode2, n_modes)

    Returns
    -------
    kinds : list of str
    node_counts : list of int
    longitudinal_fraction : ndarray (n_modes,)
        Share of the kinetic energy in motion along the pitch axes.
    """
    q = np.asarray(shapes).reshape(np.shape(shapes)[0], -1)
    m, j = chain.pitch_mass_kg, chain.pitch_inertia_kg_m2
    t, nrm, rot = pitch_motion(chain, mbs, q)
    e_long = m * np.sum(t ** 2, axis=0)
    e_tr = m * np.sum(nrm ** 2, axis=0) + j * np.sum(rot ** 2, axis=0)
    total = e_long + e_tr
    frac = np.divide(e_long, total, out=np.zeros_like(total), where=total > 0)
    pt, pn = pin_motion(chain, mbs, q)
    kinds = ["longitudinal" if f > 0.5 else "transverse" for f in frac]
    nodes = [count_nodes(pt[:, i] if kinds[i] == "longitudinal" else pn[:, i], tolerance) for i in range(len(kinds))]
    return kinds, nodes, frac


# ----------------------------------------------------------------------------- harmonic response
@dataclass
class HarmonicResponse:
    """Complex amplitudes per unit of the prescribed motion pattern.

    Attributes
    ----------
    frequency_hz : ndarray (nf,)
    displacement : ndarray (nf, n_ode2) complex
        Full ODE2 displacement amplitudes (prescribed coordinates = the input amplitudes), m / rad.
    reaction : ndarray (nf, n_prescribed) complex
        Connector force on the prescribed coordinates (load-cell force K_pf x_f + K_pp u, N, in
        ``system.prescribed`` order; the prescribed bodies' own inertia excluded).
    """

    frequency_hz: np.ndarray
    displacement: np.ndarray
    reaction: np.ndarray

    @property
    def acceleration(self) -> np.ndarray:
        """-w^2 x, m/s^2 (complex)."""
        w = 2 * np.pi * self.frequency_hz
        return -(w ** 2)[:, None] * self.displacement


def _input_vector(system: LinearSystem, prescribed_amplitude) -> np.ndarray:
    u = np.asarray(prescribed_amplitude, dtype=complex).ravel()
    if u.shape != (len(system.prescribed),):
        raise TrackvibError(f"prescribed_amplitude needs {len(system.prescribed)} values, got {u.size}")
    return u


def _reaction(system, x_free, u, w, with_damping):
    """Elastic (+ damping) force K_pf x_f + K_pp u (+ i w D_p. x) on the prescribed coordinates.

    This is the force the connectors attached to the prescribed coordinates carry (a load cell
    between the support and the chain); the inertia of the prescribed bodies themselves is
    excluded.  Sign: positive along +coordinate when the springs are stretched towards +.
    """
    r = system.block("stiffness", "prescribed", "free") @ x_free + system.block("stiffness", "prescribed", "prescribed") @ u
    if with_damping:
        r = r + 1j * w * (system.block("damping", "prescribed", "free") @ x_free
                          + system.block("damping", "prescribed", "prescribed") @ u)
    return r


def modal_frf(system: LinearSystem, modes: Modes, frequencies_hz, prescribed_amplitude,
              damping_ratio: float) -> HarmonicResponse:
    """Response to harmonic prescribed motion, modal superposition with modal damping ``zeta``.

    Parameters
    ----------
    modes : Modes
        Mass-normalised free-coordinate modes (use all of them for an exact expansion).
    frequencies_hz : array (nf,)
    prescribed_amplitude : array (n_prescribed,)
        Complex amplitude of each prescribed coordinate (m), e.g. [1, 0] for unit x motion.
    damping_ratio : float
        Modal damping ratio zeta in [0, 1) (zero damping: infinite response at the roots).

    Notes
    -----
    The input load is F = -(K_fp - w^2 M_fp) u (no damping coupling: damping is modal).
    """
    zeta = check_range("damping", damping_ratio, 0.0, 1.0)
    f_hz = np.asarray(frequencies_hz, dtype=float)
    u = _input_vector(system, prescribed_amplitude)
    k_fp, m_fp = system.block("stiffness", "free", "prescribed"), system.block("mass", "free", "prescribed")
    phi = modes.shapes[system.free]
    wj = np.sqrt(np.clip(modes.omega2, 0.0, None))
    n = system.mass.shape[0]
    disp = np.zeros((len(f_hz), n), dtype=complex)
    reac = np.zeros((len(f_hz), len(system.prescribed)), dtype=complex)
    for i, f in enumerate(f_hz):
        w = 2 * np.pi * f
        load = -(k_fp - w ** 2 * m_fp) @ u
        denom = wj ** 2 - w ** 2 + 2j * zeta * wj * w
        x = phi @ ((phi.T @ load) / denom)
        disp[i, system.free] = x
        disp[i, system.prescribed] = u
        reac[i] = _reaction(system, x, u, w, with_damping=False)
    return HarmonicResponse(frequency_hz=f_hz, displacement=disp, reaction=reac)


def direct_frf(system: LinearSystem, frequencies_hz, prescribed_amplitude) -> HarmonicResponse:
    """Response to harmonic prescribed motion with the physical damping matrix D (direct solve)."""
    f_hz = np.asarray(frequencies_hz, dtype=float)
    u = _input_vector(system, prescribed_amplitude)
    mff, kff, dff = (system.block(a, "free", "free") for a in ("mass", "stiffness", "damping"))
    mfp, kfp, dfp = (system.block(a, "free", "prescribed") for a in ("mass", "stiffness", "damping"))
    n = system.mass.shape[0]
    disp = np.zeros((len(f_hz), n), dtype=complex)
    reac = np.zeros((len(f_hz), len(system.prescribed)), dtype=complex)
    for i, f in enumerate(f_hz):
        w = 2 * np.pi * f
        x = np.linalg.solve(kff - w ** 2 * mff + 1j * w * dff, -(kfp - w ** 2 * mfp + 1j * w * dfp) @ u)
        disp[i, system.free] = x
        disp[i, system.prescribed] = u
        reac[i] = _reaction(system, x, u, w, with_damping=True)
    return HarmonicResponse(frequency_hz=f_hz, displacement=disp, reaction=reac)
