"""Harmonic response of the multibody circuit to roadwheel motion (the multibody analogue of Fig 8).

Paper sec 4.4.1 / Fig 8: harmonic longitudinal motion of the front end of span 1 along its
tangent, 0-14 Hz, mid-span transverse amplitude of each span.  Here:

* **Input.**  The front (or rear) roadwheel body, with the pitches wrapped on it, is moved
  harmonically along the span-1 (span-5) tangent or normal; the ground run stays on the ground
  (the bushing between the ground run and the roadwheel's wrapped pitch takes up the relative
  motion).  The roadwheel coordinates are prescribed coordinates of the linearised system.
* **Linear response** (:func:`harmonic_response`): modal superposition over **all** modes of the
  linearised multibody with the same modal damping ratio on each (5 % by default: equal damping
  with the continuum's eqs (29)-(30)); outputs mid-span transverse amplitude (along the upward
  normal, interpolated at mid-chord) and the dynamic tension of the bushing nearest mid-span.
* **Time-domain confirmation** (:func:`time_domain_check`): the nonlinear exudyn model with the
  same prescribed motion, integrated (generalised-alpha) to steady state, against the linear
  response with the *same physical damping* (:func:`multibody.linear.direct_frf`): a mass-
  proportional damping alpha M (dashpots to ground on every body, alpha = 2 zeta omega_drive, i.e.
  zeta at the drive frequency) plus the bushings' own damping.

Units: SI (m, N, Hz, s).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from continuum.shared.errors import TrackvibError, check_choice, check_int, check_positive, check_range
from continuum.shared.params import CircuitParameters, load_fig8

from . import circuit as cc
from . import linear as li
from .chain import hidden
from .wheels import ground_coordinate_markers

INPUTS = ("front-roadwheel", "rear-roadwheel")
DIRECTIONS = ("longitudinal", "transverse")


@dataclass(frozen=True)
class CircuitHarmonicResponse:
    """Steady-state harmonic response of the circuit (amplitudes >= 0).

    Attributes
    ----------
    frequency_hz : ndarray (nf,)
    midspan_transverse_amplitude_m : dict span -> ndarray (nf,)
        Amplitude of the displacement along the span's upward normal at mid-chord, m.
    dynamic_tension_amplitude_n : dict span -> ndarray (nf,)
        Amplitude of the tension change of the bushing nearest mid-span, N.
    input, direction : str
    amplitude_m, damping_ratio : float
    pitches : int
    static_tension_n : tuple of 5 float
    """

    frequency_hz: np.ndarray
    midspan_transverse_amplitude_m: dict
    dynamic_tension_amplitude_n: dict
    input: str
    direction: str
    amplitude_m: float
    damping_ratio: float
    pitches: int
    static_tension_n: tuple

    def to_frame(self):
        """Long table: frequency_hz, span, midspan_transverse_amplitude_m, dynamic_tension_amplitude_n."""
        import pandas as pd
        rows = []
        for s in cc.SPANS:
            rows.append(pd.DataFrame({"frequency_hz": self.frequency_hz, "span": s,
                                      "midspan_transverse_amplitude_m": self.midspan_transverse_amplitude_m[s],
                                      "dynamic_tension_amplitude_n": self.dynamic_tension_amplitude_n[s]}))
        return pd.concat(rows, ignore_index=True)


def input_vector(model: cc.CircuitModel, system: li.LinearSystem, input: str = "front-roadwheel",
                 direction: str = "longitudinal", amplitude_m: float = 1.0) -> np.ndarray:
    """Amplitudes of the prescribed coordinates (``system.prescribed`` order) for a roadwheel input.

    ``longitudinal`` moves the roadwheel along the tangent of its span (span 1 front, span 5
    rear: the direction of increasing S), ``transverse`` along the span's upward normal.
    """
    check_choice("input", input, INPUTS)
    check_choice("direction", direction, DIRECTIONS)
    front = input == "front-roadwheel"
    span = cc.SPANS[0] if front else cc.SPANS[-1]
    g = model.geometry
    vec = np.array(g.span_tangents[span - 1] if direction == "longitudinal" else g.span_normals[span - 1])
    name = cc.ROADWHEELS[0] if front else cc.ROADWHEELS[1]
    idx = model.roadwheel_ode2(name)
    u = np.zeros(len(system.prescribed), dtype=complex)
    pos = {int(p): k for k, p in enumerate(system.prescribed)}
    for coord, comp in zip(idx[:2], vec):
        u[pos[int(coord)]] = amplitude_m * comp
    return u


def modal_displacement(system: li.LinearSystem, modes: li.Modes, frequencies_hz, prescribed_amplitude,
                       damping_ratio: float) -> np.ndarray:
    """Full ODE2 displacement amplitudes (nf, n_ode2) by modal superposition, vectorised over frequency.

    The same expansion as :func:`multibody.linear.modal_frf` (load -(K_fp - w^2 M_fp) u, modal
    damping zeta on every mode of ``modes``), evaluated for all frequencies at once.
    """
    f = np.asarray(frequencies_hz, dtype=float)
    u = np.asarray(prescribed_amplitude, dtype=complex)
    phi = modes.shapes[system.free]
    wj = np.sqrt(np.clip(modes.omega2, 0.0, None))
    a = -(phi.T @ (system.block("stiffness", "free", "prescribed") @ u))
    b = phi.T @ (system.block("mass", "free", "prescribed") @ u)
    w = 2 * np.pi * f
    modal = (a[:, None] + (w ** 2)[None, :] * b[:, None]) / (
        wj[:, None] ** 2 - (w ** 2)[None, :] + 2j * damping_ratio * wj[:, None] * w[None, :])
    disp = np.zeros((len(f), system.mass.shape[0]), dtype=complex)
    disp[:, system.free] = (phi @ modal).T
    disp[:, system.prescribed] = u[None, :]
    return disp


def _outputs(model, displacement):
    """Mid-span transverse and dynamic-tension complex amplitudes per span for (nf, n_ode2)."""
    shapes = np.asarray(displacement).T
    v = {s: np.asarray(cc.midspan_transverse(model, s, shapes)) for s in cc.SPANS}
    t = {s: np.asarray(cc.midspan_dynamic_tension(model, s, shapes)) for s in cc.SPANS}
    return v, t


def harmonic_response(model: cc.CircuitModel | None = None, frequencies_hz=None, *, amplitude_m: float | None = None,
                      damping_ratio: float = 0.05, input: str = "front-roadwheel",
                      direction: str = "longitudinal", system: li.LinearSystem | None = None,
                      modes: li.Modes | None = None) -> CircuitHarmonicResponse:
    """Linear harmonic response with modal damping on all multibody modes.

    Parameters
    ----------
    model : CircuitModel, optional
        Default: the data/ circuit (built and statically solved).
    frequencies_hz : array, optional
        Default 0-14 Hz, 1401 points (Fig 8).
    amplitude_m : float, optional
        Input amplitude, m (default Fig 8: 0.0305 m; the response is linear in it).
    damping_ratio : float
        Modal damping ratio on every mode.
    input, direction : str
        See :func:`input_vector`.
    """
    zeta = check_range("damping", damping_ratio, 0.0, 1.0)
    fig8 = load_fig8()
    amp = fig8.amplitude_m if amplitude_m is None else check_positive("amplitude", amplitude_m, "m")
    if frequencies_hz is None:
        frequencies_hz = np.linspace(fig8.frequency_min_hz, fig8.frequency_max_hz, 1401)
    f = np.asarray(frequencies_hz, dtype=float)
    if f.ndim != 1 or len(f) == 0 or not np.all(np.isfinite(f)) or np.any(f < 0):
        raise TrackvibError("frequencies_hz must be a non-empty list of finite frequencies >= 0 Hz")
    if model is None:
        model = cc.build_circuit()
    if model.static is None:
        cc.solve_static(model)
    system = cc.linearize(model) if system is None else system
    modes = li.linear_modes(system) if modes is None else modes
    u = input_vector(model, system, input, direction, amp)
    v, t = _outputs(model, modal_displacement(system, modes, f, u, zeta))
    return CircuitHarmonicResponse(frequency_hz=f, midspan_transverse_amplitude_m={s: np.abs(v[s]) for s in cc.SPANS},
                                   dynamic_tension_amplitude_n={s: np.abs(t[s]) for s in cc.SPANS},
                                   input=input, direction=direction, amplitude_m=amp, damping_ratio=zeta,
                                   pitches=model.pitch_count, static_tension_n=model.static.mean_tension_n)


# ----------------------------------------------------------------------------- time domain
@dataclass(frozen=True)
class TimeDomainCheck:
    """Time integration vs the linear response with the same physical damping, at one frequency.

    Attributes
    ----------
    frequency_hz, amplitude_m, mass_damping_per_s : float
    time_midspan_amplitude_m, linear_midspan_amplitude_m : dict span -> float
        Steady-state amplitude (half peak-to-peak over the last two periods) of the mid-span
        transverse displacement from the time integration / the linear direct solve, m.
    time_tension_amplitude_n, linear_tension_amplitude_n : dict span -> float
        Same for the mid-span bushing tension, N.
    time_mean_shift_m : dict span -> float
        Mean of the mid-span displacement over the last periods (a nonlinear drift), m.
    """

    frequency_hz: float
    amplitude_m: float
    mass_damping_per_s: float
    time_midspan_amplitude_m: dict
    linear_midspan_amplitude_m: dict
    time_tension_amplitude_n: dict
    linear_tension_amplitude_n: dict
    time_mean_shift_m: dict
    duration_s: float
    step_s: float

    def relative_difference(self, quantity: str = "midspan") -> dict:
        """(time - linear) / linear per span for ``midspan`` or ``tension``."""
        a, b = ((self.time_midspan_amplitude_m, self.linear_midspan_amplitude_m) if quantity == "midspan"
                else (self.time_tension_amplitude_n, self.linear_tension_amplitude_n))
        return {s: (a[s] - b[s]) / b[s] if b[s] > 0 else math.nan for s in cc.SPANS}


def _add_mass_damping(model: cc.CircuitModel, alpha: float) -> None:
    """Dashpots to ground on every pitch and wheel coordinate: damping matrix alpha * M."""
    import exudyn.itemInterface as ei
    mbs = model.mbs
    gm = ground_coordinate_markers(mbs)
    for chain_ in model.chains:
        for nd in chain_.nodes:
            for c, weight in ((0, chain_.pitch_mass_kg), (1, chain_.pitch_mass_kg), (2, chain_.pitch_inertia_kg_m2)):
                mk = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=nd, coordinate=c))
                mbs.AddObject(ei.ObjectConnectorCoordinateSpringDamper(markerNumbers=[gm[c], mk], stiffness=0.0,
                                                                       damping=alpha * weight,
                                                                       visualization=hidden()))
    for name in cc.WHEELS:
        w = model.wheels[name]
        mk = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=w.node, coordinate=2))
        mbs.AddObject(ei.ObjectConnectorCoordinateSpringDamper(markerNumbers=[gm[2], mk], stiffness=0.0,
                                                               damping=alpha * w.inertia_kg_m2,
                                                               visualization=hidden()))


def _midspan_point(model, span):
    """(chain index, pitch index, local offset along the pitch) of the static mid-chord point."""
    k = cc.SEGMENTS.index(f"span{span}")
    chain_ = model.chains[k]
    pins, tv, nv = cc._span_axes(model, span)
    s = (pins - pins[0]) @ tv
    half = 0.5 * s[-1]
    j = int(np.clip(np.searchsorted(s, half) - 1, 0, len(s) - 2))
    w = (half - s[j]) / (s[j + 1] - s[j])
    return k, j, (w - 0.5) * chain_.pitch_length_m, nv


def time_domain_check(frequency_hz: float, amplitude_m: float = 1.0e-3, *, zeta_at_drive: float = 0.05,
                      circuit: CircuitParameters | None = None, options: cc.CircuitOptions | None = None,
                      periods_settle: float | None = None,
                      periods_measure: int = 2, steps_per_period: int = 200,
                      input: str = "front-roadwheel", direction: str = "longitudinal") -> TimeDomainCheck:
    """Integrate the nonlinear circuit under harmonic roadwheel motion and compare with the linear model.

    Parameters
    ----------
    frequency_hz : float
        Drive frequency, Hz (> 0).
    amplitude_m : float
        Roadwheel amplitude, m (<= 1 mm for the linearity check; 0.0305 m for the paper's input).
    zeta_at_drive : float
        Mass-proportional damping alpha = 2 zeta omega (damping ratio zeta at the drive frequency).
    circuit, options : optional
        The case and the multibody choices (see :func:`multibody.circuit.build_circuit`).
    periods_settle : float, optional
        Periods integrated before measuring (default: 6 decay times 2/alpha, at least 10 periods).
    periods_measure : int
        Periods over which the steady-state amplitude is measured.
    steps_per_period : int
        Time steps per drive period (generalised-alpha, spectral radius 0.8).

    Returns
    -------
    TimeDomainCheck
    """
    import exudyn as exu

    f = check_positive("frequency_hz", frequency_hz, "Hz")
    amp = check_positive("amplitude_m", amplitude_m, "m")
    zeta = check_range("zeta_at_drive", zeta_at_drive, 0.0, 1.0, low_open=True)
    check_int("steps_per_period", steps_per_period, 20)
    check_int("periods_measure", periods_measure, 1)
    w = 2 * math.pi * f
    alpha = 2 * zeta * w
    model = cc.build_circuit(circuit, options)
    _add_mass_damping(model, alpha)
    model.mbs.Assemble()
    cc.solve_static(model)
    system = cc.linearize(model)
    u = input_vector(model, system, input, direction, amp)
    lin = li.direct_frf(system, [f], u)
    v_lin, t_lin = _outputs(model, lin.displacement)

    # sensors: mid-chord pitch nodes and mid-span bushings
    import exudyn.itemInterface as ei
    mbs = model.mbs
    static_state = mbs.systemData.GetSystemState(exu.ConfigurationType.Current)
    mid_pins = {}
    for s in cc.SPANS:
        chain_ = model.span_chain(s)
        pin = max(1, min(chain_.n_pitches - 1, int(round(chain_.n_pitches / 2))))
        mid_pins[s] = (pin, float(np.linalg.norm(cc._force(mbs, chain_.bushings[pin]))))
    sensors = {}
    for s in cc.SPANS:
        k, j, local, nv = _midspan_point(model, s)
        chain_ = model.chains[k]
        pin, static_force = mid_pins[s]
        sn = mbs.AddSensor(ei.SensorNode(nodeNumber=chain_.nodes[j], storeInternal=True, writeToFile=False,
                                         outputVariableType=exu.OutputVariableType.Coordinates))
        sb = mbs.AddSensor(ei.SensorObject(objectNumber=chain_.bushings[pin], storeInternal=True, writeToFile=False,
                                           outputVariableType=exu.OutputVariableType.Force))
        sensors[s] = (sn, sb, chain_.reference_poses[j], local, nv, static_force)
    name = cc.ROADWHEELS[0] if input == "front-roadwheel" else cc.ROADWHEELS[1]
    wheel = model.wheels[name]
    pos = {int(p): kk for kk, p in enumerate(system.prescribed)}
    idx = model.roadwheel_ode2(name)
    comps = [float(np.real(u[pos[int(c)]])) for c in idx[:2]]
    for con, comp in zip(wheel.constraints[:2], comps):
        mbs.SetObjectParameter(con, "offsetUserFunction",
                               lambda mbs_, t, item, off, comp=comp: comp * math.sin(w * t))
    mbs.Assemble()
    # Assemble resets the state to the reference: start from the static state again (at rest)
    mbs.systemData.SetSystemState(static_state, exu.ConfigurationType.Initial)
    settle = periods_settle if periods_settle is not None else max(10.0, 6.0 * (2.0 / alpha) * f)
    periods = int(math.ceil(settle)) + periods_measure
    duration = periods / f
    step = 1.0 / (f * steps_per_period)
    s = exu.SimulationSettings()
    li.quiet_settings(s)
    s.timeIntegration.numberOfSteps = int(round(duration / step))
    s.timeIntegration.endTime = duration
    s.timeIntegration.generalizedAlpha.spectralRadius = 0.8
    s.timeIntegration.newton.useModifiedNewton = True
    s.timeIntegration.newton.relativeTolerance = 1e-8
    s.solution.file.write = False
    s.solution.sensors.writePeriod = step
    s.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    with li.quiet_exudyn():
        mbs.SolveDynamic(s)
    v_time, t_time, shift = {}, {}, {}
    for sp in cc.SPANS:
        sn, sb, ref, local, nv, f0 = sensors[sp]
        q = np.asarray(mbs.GetSensorStoredData(sn))
        t = q[:, 0]
        th = ref[2] + q[:, 3]
        px = ref[0] + q[:, 1] + local * np.cos(th)
        py = ref[1] + q[:, 2] + local * np.sin(th)
        disp = (px - px[0]) * nv[0] + (py - py[0]) * nv[1]
        last = t >= duration - periods_measure / f - 1e-12
        v_time[sp] = 0.5 * float(np.max(disp[last]) - np.min(disp[last]))
        shift[sp] = float(np.mean(disp[last]))
        force = np.asarray(mbs.GetSensorStoredData(sb))
        mag = np.hypot(force[:, 1], force[:, 2])
        t_time[sp] = 0.5 * float(np.max(mag[last]) - np.min(mag[last]))
    return TimeDomainCheck(frequency_hz=f, amplitude_m=amp, mass_damping_per_s=alpha,
                           time_midspan_amplitude_m=v_time,
                           linear_midspan_amplitude_m={sp: float(np.abs(v_lin[sp][0])) for sp in cc.SPANS},
                           time_tension_amplitude_n=t_time,
                           linear_tension_amplitude_n={sp: float(np.abs(t_lin[sp][0])) for sp in cc.SPANS},
                           time_mean_shift_m=shift, duration_s=duration, step_s=step)
