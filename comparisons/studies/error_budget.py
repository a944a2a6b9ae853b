"""Study "Error budget" (issue 16): which assumption of the paper's continuum owns which part of its gap to the multibody.

Each correction of :mod:`continuum.corrections` is added to the paper's continuum **cumulatively**
in the order :data:`CUMULATIVE_ORDER` (one row per step) and **alone** (one row each); every row
carries the error of that continuum against the multibody (fractions, e = continuum / multibody - 1).
The multibody results are the forced study's (its caches in :mod:`comparisons.studies.forced`:
the linearised circuit FRF for Fig 8, the running track per span resonance speed for Fig 9, the
bump-course ensemble); this study never runs the multibody's dynamics.  Nothing is fitted: the
multibody is only the judge.  The realised static circuit (``geometry``, ``wrap-inertia``,
``roller-sites``' kinks) comes from :func:`comparisons.realised.realised_circuit` (the exudyn
circuit's statics, ~2 s).

Outputs per span:

* Fig 8 (0-14 Hz, front roadwheel longitudinal, 5 % modal damping on each model's own modes):
  mid-span peak frequency, peak amplitude, peak dynamic tension (refined grid maxima).
* Fig 9 (polygonal action): the continuum's resonance speed and peak (the 5 % sweep of the forced
  study) against the running track at the speed where the pitch passing hits the span's lowest
  running-track mode; the amplitude at that same speed with the multibody's zeta(omega) (mode by
  mode, as the forced study's same-speed column).
* Bump course: peak and RMS of the mid-span displacement and the station-tension band (1st / 99th
  percentile of P0 + dynamic tension) over the multibody window, judged against the ensemble band;
  the continuum gets the multibody's zeta(omega) per mode (:func:`continuum.modal.with_mode_damping`);
  the row ``paper, 5 %`` is the forced study's scalar-damped continuum, so the damping's share is
  measured too.

The circuit part: frequencies and MAC of the circuit modes below 20 Hz (pairing of
:mod:`comparisons.studies.circuit`) for ``geometry``, ``wrap-inertia``, ``boundary``,
``dynamic-stretching`` and ``bending`` (the last one projected on the corrected modes below
40 Hz: ``K = W^2 + EI int psi'' psi''``).

``boundary`` takes the boundary conditions of the multibody it is compared with: for Fig 8 and
the circuit part the multibody *circuit*'s (roadwheels held = the paper's eqs 17-18, sprocket
free: ``boundary`` changes nothing there), for Fig 9 and the bump course the *running track*'s
(:func:`comparisons.realised.running_realised_circuit`: sprocket driven, i.e. its rotation held
in the continuum's modes, liftings and forced response, and the rolling roadwheels' k_u1 = 0.313,
k_u5 = -0.218 m/rad against the paper's 0.088 / -0.443).  The ``paper`` rows stay the paper's
free-sprocket continuum.
``measured-input`` (rows ``measured-input`` alone and ``+measured-input`` after every other
correction): the continuum driven by the multibody's *measured* boundary motion at every site
(:mod:`multibody.sites`: V and U at the ten span ends of the running track, sampled with
``simulate(..., sample_sites=True)`` in the forced study's running-track runs) instead of the
kinematic input model of eqs (19)-(23).  Fig 9: the resonance run's first harmonic (f_pp) of the
measured inputs through the continuum's H(f_pp) (with the multibody's zeta(omega), as the
same-speed column); bump course: ensemble member 0's measured inputs over its whole run, stepped
from rest, judged on the same window and band.  The summary's ``measured_input`` splits each
error into the input model's factor (kinematic / measured continuum) and the response model's
(measured continuum / multibody).  Fig 8's reference (the linearised circuit FRF) prescribes the
continuum's own input: ``not run`` rows say so.  The budget table is ``tables/error_budget.csv``.
"""
from __future__ import annotations

import math

import numpy as np

from continuum.shared import metrics, params
from continuum.shared.errors import TrackvibError
from continuum.shared.layout import LAYOUT

KEY = "error_budget"
TITLE = "Error budget: which continuum assumption owns which part of the gap to the multibody"

#: The stated order of the cumulative rows (issue 16's list; ``measured-input`` replaces the input
#: model rather than correcting the response model: its rows come after, see :func:`measured_configurations`).
CUMULATIVE_ORDER = ("geometry", "wrap-inertia", "boundary", "dynamic-stretching", "roller-sites", "transport",
                    "bending")
#: The input-model correction (the multibody's measured boundary motion instead of eqs 19-23).
MEASURED = "measured-input"
#: Corrections of the circuit (mode) part.
CIRCUIT_CORRECTIONS = ("geometry", "wrap-inertia", "boundary", "dynamic-stretching", "bending")
#: Goal of issue 16 (measured, not tuned).
GOAL = {"fig8_frequency": 0.01, "fig8_amplitude": 0.10, "fig9_amplitude": 0.25}
SPANS = LAYOUT.spans
#: Projection band of the ``bending`` circuit modes, Hz.
BENDING_PROJECTION_HZ = 40.0
FMAX_HZ = 20.0
PAPER = "paper"
#: Why Fig 8 has no measured-input row.
FIG8_NOT_MEASURED = ("the Fig 8 reference is the linearised multibody circuit's FRF, whose boundary motion is the "
                     "prescribed roadwheel input the continuum already gets (fixed axles elsewhere, no polygon): no "
                     "measured site motion beyond the kinematic input")


def configurations(order=CUMULATIVE_ORDER) -> list:
    """``(mode, label, corrections)`` rows: ``paper``, then each cumulative step, then each alone."""
    rows = [("paper", PAPER, frozenset())]
    acc = []
    for c in order:
        acc.append(c)
        rows.append(("cumulative", "+" + c, frozenset(acc)))
    rows += [("alone", c, frozenset([c])) for c in order]
    return rows


def measured_configurations(order=CUMULATIVE_ORDER) -> list:
    """The ``measured-input`` rows: alone (the paper's response model driven by the measured
    boundary motion) and cumulative (every correction of ``order`` plus the measured input)."""
    return [("alone", MEASURED, frozenset([MEASURED])),
            ("cumulative", "+" + MEASURED, frozenset(order) | {MEASURED})]


def not_run_rows(output, configs, reason, spans=SPANS) -> list:
    """Rows saying that a configuration was not run for ``output`` and why (``status``)."""
    return [{"output": output, "mode": mode, "configuration": label, "corrections": _label(cs), "span": s,
             "status": f"not run: {reason}"} for mode, label, cs in configs for s in spans]


def _label(cs) -> str:
    from continuum.corrections import ordered
    return ",".join(ordered(cs)) or "none"


# ============================================================================= evaluation (memoised per set)
class Evaluator:
    """Continuum outputs per correction set, computed once per set (a cumulative row with one
    correction is the same computation as that correction's alone row)."""

    def __init__(self, circuit, realised, zeta, quick, mb_damping=None, hist=None, window_s=None,
                 running_realised=None, mb_bump=None):
        """``realised``: the multibody circuit's realised circuit (Fig 8); ``running_realised``: the
        running track's (Fig 9, bump; default ``realised``); ``mb_bump``: the running track's bump
        member with measured site motion (``measured-input``)."""
        self.circuit, self.realised, self.zeta, self.quick = circuit, realised, zeta, quick
        self.mb_damping, self.hist, self.window_s = mb_damping, hist, window_s
        self.running_realised = realised if running_realised is None else running_realised
        self.mb_bump = mb_bump
        self._memo = {}

    def __call__(self, what, cs, *args):
        key = (what, frozenset(cs)) + tuple(tuple(np.ravel(a).tolist()) if isinstance(a, np.ndarray) else a
                                            for a in args)
        if key not in self._memo:
            self._memo[key] = getattr(self, "_" + what)(frozenset(cs), *args)
        return self._memo[key]

    # ---------------------------------------------------------------- Fig 8
    def _fig8(self, cs, f, modes=None):
        from comparisons import cases
        from continuum import forcing
        from comparisons.studies import forced
        amp = cases.fig8().amplitude_m
        modes = forced.CONTINUUM_MODES if modes is None else modes
        return forcing.harmonic_response(self.circuit, f, "front-roadwheel", "longitudinal", amp, modes,
                                         self.zeta, corrections=cs or None, realised=self.realised if cs else None)

    # ---------------------------------------------------------------- Fig 9
    def _fig9(self, cs, v_mph):
        from continuum import forcing
        from comparisons.studies import forced
        return forcing.polygonal_response(self.circuit, np.asarray(v_mph) * params.MPH, forced.CONTINUUM_MODES,
                                          self.zeta, band_samples=2, corrections=cs or None,
                                          realised=self.running_realised if cs else None)

    def polygonal_at(self, cs, speed_mph):
        """Continuum mid-span amplitudes (5,) at one speed with the multibody's zeta(omega)."""
        return self("same_speed", cs, float(speed_mph))

    def _same_speed(self, cs, speed_mph):
        from comparisons.studies import forced
        from continuum import forcing
        sites = forcing.polygonal_sites_from_geometry()
        v = speed_mph * params.MPH
        if not cs:
            model, _ = forced._polygonal_model(self.circuit, self.zeta, self.mb_damping, sprocket="free")   # the paper's
            return forced.continuum_polygonal_amplitudes(model, sites, speed_mph)
        model, cm = self._polygonal_model(cs, v)
        q = cm.polygonal_phasors(sites)
        return np.abs(model.harmonic_amplitudes(v / sites.pitch_length_m, q)[0][:len(SPANS)])

    def _polygonal_model(self, cs, v):
        """(model at track speed v with the multibody's zeta(omega), CorrectedModel) of a non-empty set."""
        from comparisons.studies import forced
        from continuum.corrections import corrected_model
        from continuum.modal import with_mode_damping
        cm = corrected_model(self.circuit, cs, forced.CONTINUUM_MODES, self.zeta, v, realised=self.running_realised)
        model = cm.model_at(v)
        if self.mb_damping is not None:
            model = with_mode_damping(model, forced.matched_damping_for(model, self.mb_damping))
        return model, cm

    def measured_at(self, cs, run):
        """``measured-input``: continuum mid-span amplitudes (5,) at the pitch passing of a running-track
        resonance run, driven by that run's measured first-harmonic boundary motion (its 6 inputs, and
        the 2 roller sites under ``roller-sites``) instead of eqs (19)-(23); the model (``cs`` without
        ``measured-input``, the multibody's zeta(omega)) as :meth:`polygonal_at`."""
        q = np.asarray(run["site_input_phasor_re_m"]) + 1j * np.asarray(run["site_input_phasor_im_m"])
        return self("measured_speed", frozenset(cs) - {MEASURED}, float(run["speed_mph"]),
                    float(run["pitch_passing_hz"]), q)

    def _measured_speed(self, cs, speed_mph, f_pp, q):
        from comparisons.studies import forced
        q = np.asarray(q, complex)
        v = speed_mph * params.MPH
        if not cs:   # the paper's continuum (free sprocket) driven by the measured inputs
            model, _ = forced._polygonal_model(self.circuit, self.zeta, self.mb_damping, sprocket="free")
        else:
            model, _ = self._polygonal_model(cs, v)
        q = q[:len(model.input_names)]
        return np.abs(model.harmonic_amplitudes(f_pp, q)[0][:len(SPANS)])

    # ---------------------------------------------------------------- bump
    def _bump_model(self, cs, matched, v):
        """(model, CorrectedModel or None, P0) of the bump rows."""
        from comparisons.studies import forced
        from continuum import forcing
        from continuum.corrections import corrected_model, corrected_parameters
        from continuum.modal import with_mode_damping
        if cs:
            cm = corrected_model(self.circuit, cs, forced.CONTINUUM_MODES, self.zeta, v, realised=self.running_realised)
            model = cm.model
            p0 = corrected_parameters(self.circuit, cs, realised=self.running_realised).static_tension_n
        else:
            cm = None
            model = forcing.model_for(self.circuit, forced.CONTINUUM_MODES, self.zeta)
            p0 = self.circuit.static_tension_n
        if matched and self.mb_damping is not None:
            model = with_mode_damping(model, forced.matched_damping_for(model, self.mb_damping))
        return model, cm, p0

    def _window_stats(self, time_s, vm, tn, p0, window_end_s):
        w = (time_s >= -1e-9) & (time_s <= window_end_s + 1e-9)
        vm, tn = vm[:, w], tn[:, w]
        return {"peak_m": np.abs(vm).max(axis=1), "rms_m": metrics.rms(vm, axis=1),
                "tension_p01_n": p0 + np.percentile(tn, 1.0, axis=1),
                "tension_p99_n": p0 + np.percentile(tn, 99.0, axis=1),
                "tension_peak_n": np.abs(tn).max(axis=1)}

    def _bump_measured(self, cs, matched):
        """``measured-input`` on the bump course: the continuum (``cs`` without ``measured-input``)
        driven by the multibody member's measured boundary motion over its whole run (from its
        static start, about the pre-bump running mean, ``site_inputs_m``), every mode stepped
        dynamically; statistics over the same window as :meth:`_bump`."""
        from continuum.modalcoupling import CoupledForcedModel, simulate_coupled
        from continuum.responses import split_outputs
        from continuum.timeresponse import simulate
        mb = self.mb_bump
        t = np.asarray(mb["site_time_s"], float)
        model, _, p0 = self._bump_model(frozenset(cs) - {MEASURED}, matched, self.hist.speed_m_s)
        q = np.asarray(mb["site_inputs_m"], float)[:len(model.input_names)]
        run = simulate_coupled if isinstance(model, CoupledForcedModel) else simulate
        r = run(model, float(t[1] - t[0]), q)
        vm, tn = split_outputs(r.outputs, axis=0)
        window = self.window_s if self.window_s is not None else float(t[-1])
        return self._window_stats(t, vm, tn, p0, window)

    def _bump(self, cs, matched):
        """Window peak, RMS (5,), tension p01/p99 (P0 + dynamic, 5,) of the continuum on the course."""
        from comparisons.studies import forced
        from continuum import forcing
        if MEASURED in cs:
            return self._bump_measured(cs, matched)
        hist = self.hist
        v = hist.speed_m_s
        model, cm, p0 = self._bump_model(cs, matched, v)
        if cm is not None:
            import dataclasses
            model = dataclasses.replace(cm, model=model)
        r = forcing.roadarm_time_response(
            self.circuit, hist.time_s, hist.alpha_front_rad, hist.alpha_rear_rad, speed_m_s=v,
            alpha_front_accel_rad_s2=hist.alpha_front_accel_rad_s2, alpha_rear_accel_rad_s2=hist.alpha_rear_accel_rad_s2,
            modes=forced.CONTINUUM_MODES, damping=self.zeta, model=model,
            realised=self.running_realised if cs else None)
        w = hist.time_s <= (self.window_s if self.window_s is not None else hist.time_s[-1]) + 1e-9
        vm, tn = r.midspan_transverse_m[:, w], r.dynamic_tension_n[:, w]
        return {"peak_m": np.abs(vm).max(axis=1), "rms_m": metrics.rms(vm, axis=1),
                "tension_p01_n": p0 + np.percentile(tn, 1.0, axis=1),
                "tension_p99_n": p0 + np.percentile(tn, 99.0, axis=1),
                "tension_peak_n": np.abs(tn).max(axis=1)}


# ============================================================================= rows
def modes_below(circuit, cs, realised, fmax_hz=FMAX_HZ) -> int:
    """Number of modes of the corrected basis below ``fmax_hz`` (the supplement row of Fig 8)."""
    from continuum.corrections import corrected_parameters
    from continuum.modal import circuit_basis
    p = corrected_parameters(circuit, cs, realised=realised)
    b = circuit_basis(p, 24, "dynamic" if "dynamic-stretching" in cs else "quasi-static")
    return int(np.sum(b.frequencies_rad_s / (2 * np.pi) < fmax_hz))


def fig8_rows(ev, configs, f, mb8, supplement=None) -> list:
    """One row per (configuration, span): peak frequency, peak amplitude, peak dynamic tension and their errors.

    ``supplement`` ``(label, corrections, modes)``: one further row with more retained modes (the
    8-mode basis of the paper truncates the longitudinal mode of the upper run, ~16 Hz)."""
    rows = []
    mref = []
    for i in range(len(SPANS)):
        fm, am = metrics.refined_peak(f, np.abs(mb8["midspan_transverse_m"][:, i]))
        _, tm = metrics.refined_peak(f, np.abs(mb8["dynamic_tension_n"][:, i]))
        mref.append((fm, am, tm))
    todo = [(m, lab, cs, None) for m, lab, cs in configs]
    if supplement is not None:
        todo.append(("supplement",) + tuple(supplement))
    for mode, label, cs, n in todo:
        r = ev("fig8", cs, np.asarray(f), n)
        for i, s in enumerate(SPANS):
            fc, ac = metrics.refined_peak(f, np.abs(r.midspan_transverse_m[:, i]))
            _, tc = metrics.refined_peak(f, np.abs(r.dynamic_tension_n[:, i]))
            fm, am, tm = mref[i]
            rows.append({"output": "fig8", "mode": mode, "configuration": label, "corrections": _label(cs), "span": s,
                         "continuum_peak_hz": fc, "multibody_peak_hz": fm, "peak_frequency_error": metrics.relative_error(fc, fm),
                         "continuum_peak_m": ac, "multibody_peak_m": am, "peak_amplitude_error": metrics.relative_error(ac, am),
                         "continuum_tension_peak_n": tc, "multibody_tension_peak_n": tm,
                         "tension_peak_error": metrics.relative_error(tc, tm)})
    return rows


def fig9_rows(ev, configs, v_mph, running, measured=()) -> list:
    """One row per (configuration, span) with a running-track resonance run of that span.

    ``measured`` configurations (:func:`measured_configurations`): the continuum driven by the
    run's measured boundary motion at the run's speed (``continuum_same_speed_m``; a resonance
    speed and peak over speed are not defined for one measured run: NaN), or a ``not run`` row."""
    by_span = {r["span"]: r for r in running if r.get("span") is not None and "error" not in r}
    rows = []
    for mode, label, cs in measured:
        for i, s in enumerate(SPANS):
            r = by_span.get(s)
            if r is None:
                continue
            if "site_input_phasor_re_m" not in r:
                rows += not_run_rows("fig9", [(mode, label, cs)], "the running-track run has no measured "
                                     "boundary-site motion (simulate(..., sample_sites=True))", (s,))
                continue
            am = float(r["amplitude_m"][i])
            same = float(ev.measured_at(cs, r)[i])
            rows.append({"output": "fig9", "mode": mode, "configuration": label, "corrections": _label(cs), "span": s,
                         "continuum_resonance_mph": math.nan, "multibody_resonance_mph": float(r["speed_mph"]),
                         "resonance_speed_error": math.nan, "continuum_peak_m": math.nan, "multibody_peak_m": am,
                         "peak_amplitude_error": math.nan, "continuum_same_speed_m": same,
                         "same_speed_error": metrics.relative_error(same, am), "status": "run"})
    for mode, label, cs in configs:
        pr = ev("fig9", cs, np.asarray(v_mph, float))
        for i, s in enumerate(SPANS):
            r = by_span.get(s)
            if r is None:
                continue
            vc, ac = metrics.refined_peak(v_mph, np.abs(pr.midspan_transverse_m[:, i]))
            am = float(r["amplitude_m"][i])
            same = float(ev.polygonal_at(cs, r["speed_mph"])[i])
            rows.append({"output": "fig9", "mode": mode, "configuration": label, "corrections": _label(cs), "span": s,
                         "continuum_resonance_mph": vc, "multibody_resonance_mph": float(r["speed_mph"]),
                         "resonance_speed_error": metrics.relative_error(vc, float(r["speed_mph"])),
                         "continuum_peak_m": ac, "multibody_peak_m": am, "peak_amplitude_error": metrics.relative_error(ac, am),
                         "continuum_same_speed_m": same, "same_speed_error": metrics.relative_error(same, am)})
    return rows


def bump_rows(ev, configs, ensemble, matched=True, measured=()) -> list:
    """One row per (configuration, span) against the ensemble band (``paper, 5 %`` row: scalar damping).

    ``measured`` configurations run when the multibody member carries its measured boundary-site
    motion (``ev.mb_bump["site_inputs_m"]``), else give ``not run`` rows."""
    from comparisons.studies.running import verdict
    rows = []
    if measured and (ev.mb_bump is None or "site_inputs_m" not in ev.mb_bump):
        rows += not_run_rows("bump", measured, "the bump-course member has no measured boundary-site motion "
                             "(bump_cases(..., sample_sites=True))")
        measured = ()
    extra = [("paper", PAPER + ", 5 %", frozenset(), False)] if (matched and ev.mb_damping is not None) else []
    for mode, label, cs, m in extra + [(a, b, c, matched) for a, b, c in tuple(configs) + tuple(measured)]:
        out = ev("bump", cs, bool(m and ev.mb_damping is not None))
        for i, s in enumerate(SPANS):
            e = ensemble[str(s)]
            row = {"output": "bump", "mode": mode, "configuration": label, "corrections": _label(cs), "span": s,
                   "damping": "multibody zeta(omega)" if (m and ev.mb_damping is not None) else "5 % scalar"}
            if MEASURED in cs:
                row["status"] = "run"
            for name, key in (("peak", "peak_m"), ("rms", "rms_m"), ("tension_p01", "tension_p01_n"),
                              ("tension_p99", "tension_p99_n")):
                vd = verdict(float(out[key][i]), e[key])
                row.update({f"continuum_{name}": vd["continuum"], f"multibody_{name}_median": vd["multibody_median"],
                            f"multibody_{name}_p05": vd["multibody_p05"], f"multibody_{name}_p95": vd["multibody_p95"],
                            f"{name}_error": vd["error_vs_median"], f"{name}_verdict": vd["verdict"]})
            rows.append(row)
    return rows


# ============================================================================= circuit part
class ProjectedModes:
    """Circuit modes with the ``bending`` stiffness ``EI int psi'' psi''`` added in the basis of
    corrected circuit modes (``fields``/``frequencies_hz``/``kind``/``dominant_span``/``chain``
    as :class:`continuum.modes.CircuitModes`, for :func:`comparisons.studies.circuit.compare`)."""

    def __init__(self, cmodes, ei_n_m2, fmax_hz=FMAX_HZ):
        from continuum.modal import modal_basis
        from continuum.modalcoupling import _span_derivatives, bending_matrix
        basis = modal_basis(cmodes)
        _, dd = _span_derivatives(basis.transverse_at_nodes, basis.span_lengths_m)
        k = np.diag(basis.frequencies_rad_s ** 2) + bending_matrix(ei_n_m2, dd, basis.quadrature_w_m)
        lam, vec = np.linalg.eigh(0.5 * (k + k.T))
        keep = np.sqrt(np.maximum(lam, 0)) / (2 * np.pi) <= fmax_hz
        self._base, self._scale = cmodes, 1.0 / np.sqrt(np.asarray(cmodes.modal_masses_kg, float))
        self._vec = vec[:, keep]
        self.frequencies_hz = np.sqrt(lam[keep]) / (2 * np.pi)
        self.n_modes = int(keep.sum())
        self.chain = cmodes.chain
        dom = np.argmax(np.abs(self._vec), axis=0)
        self.kind = tuple(cmodes.kind[j] for j in dom)
        self.dominant_span = tuple(cmodes.dominant_span[j] for j in dom)

    def fields(self, m, span, s):
        out = None
        for j in range(self._base.n_modes):
            c = self._vec[j, m] * self._scale[j]
            if c == 0.0:
                continue
            parts = [c * np.asarray(x) for x in self._base.fields(j, span, s)]
            out = parts if out is None else [a + b for a, b in zip(out, parts)]
        return tuple(out)


def circuit_modes_for(circuit, cs, realised):
    from continuum.corrections import IDENTIFIED_BENDING_STIFFNESS_NM_PER_RAD, corrected_circuit_modes
    from continuum.modalcoupling import bending_stiffness_ei
    rest = frozenset(cs) - {"bending"}
    real = realised if any(c in ("geometry", "boundary") for c in rest) else None
    if "bending" not in cs:
        return corrected_circuit_modes(circuit, FMAX_HZ, rest or None, real, certify=False)
    from continuum.corrections import corrected_parameters
    base = corrected_circuit_modes(circuit, BENDING_PROJECTION_HZ, rest or None, real, certify=False)
    p = corrected_parameters(circuit, rest, realised=real)
    return ProjectedModes(base, bending_stiffness_ei(IDENTIFIED_BENDING_STIFFNESS_NM_PER_RAD, p.track.pitch_length_m))


def circuit_rows(circuit, realised, mmodes, configs) -> list:
    """One row per (configuration, multibody mode below 20 Hz): paired frequency error and MAC."""
    from comparisons.studies.circuit import compare
    rows = []
    memo = {}
    for mode, label, cs in configs:
        if cs not in memo:
            cm = circuit_modes_for(circuit, cs, realised)
            memo[cs] = (cm, compare(cm, mmodes))
        cm, (pairs, mac, how) = memo[cs]
        matched = {j: i for i, j in pairs}
        for j, fm in enumerate(mmodes.frequencies_hz):
            i = matched.get(j)
            rows.append({"output": "circuit", "mode": mode, "configuration": label, "corrections": _label(cs),
                         "multibody_mode": j + 1, "multibody_hz": float(fm), "kind": mmodes.kinds[j],
                         "dominant_span": int(mmodes.dominant_span[j]),
                         "continuum_hz": float(cm.frequencies_hz[i]) if i is not None else math.nan,
                         "frequency_error": float(cm.frequencies_hz[i] / fm - 1.0) if i is not None else math.nan,
                         "mac": float(mac[i, j]) if i is not None else math.nan,
                         "pairing": how[(i, j)] if i is not None else "unmatched"})
    return rows


_MB_MODES: dict = {}


def multibody_circuit_modes():
    """The multibody circuit's modes below 20 Hz (static + linearised eigen, a few seconds; cached)."""
    if "m" not in _MB_MODES:
        from multibody import circuit as mc
        model = mc.build_circuit()
        mc.solve_static(model)
        _MB_MODES["m"] = mc.modes(model, FMAX_HZ)
    return _MB_MODES["m"]


_REALISED: dict = {}


def realised():
    """The multibody circuit's realised circuit (roadwheels held, sprocket free; cached)."""
    if "r" not in _REALISED:
        from comparisons.realised import realised_circuit
        _REALISED["r"] = realised_circuit()
    return _REALISED["r"]


def running_realised():
    """The running track's realised circuit (rolling roadwheels, driven sprocket; cached):
    :func:`comparisons.realised.running_realised_circuit`, the same statics as :func:`realised`."""
    if "running" not in _REALISED:
        from comparisons.realised import running_realised_circuit
        _REALISED["running"] = running_realised_circuit()
    return _REALISED["running"]


# ============================================================================= summary
def _worst(df, col, label):
    d = df[df["configuration"] == label][col].abs()
    return float(d.max()) if len(d) and np.isfinite(d).any() else None


def summary(df8, df9, dfb, dfc, full_label) -> dict:
    """Accuracy of the paper's continuum vs the fully corrected one per output (largest |e| over
    spans / paired modes; bump: spans inside the band), and the goal status of issue 16."""
    out = {"fully_corrected": full_label, "outputs": {}, "goal": {}}
    specs = []
    if df8 is not None:
        specs += [("fig8_peak_frequency", df8, "peak_frequency_error"), ("fig8_peak_amplitude", df8, "peak_amplitude_error"),
                  ("fig8_tension_peak", df8, "tension_peak_error")]
    if df9 is not None:
        specs += [("fig9_resonance_speed", df9, "resonance_speed_error"), ("fig9_peak_amplitude", df9, "peak_amplitude_error"),
                  ("fig9_same_speed_amplitude", df9, "same_speed_error")]
    if dfb is not None:
        specs += [("bump_peak", dfb, "peak_error"), ("bump_rms", dfb, "rms_error"),
                  ("bump_tension_p01", dfb, "tension_p01_error"), ("bump_tension_p99", dfb, "tension_p99_error")]
    if dfc is not None:
        specs += [("circuit_frequency", dfc, "frequency_error")]
    for name, df, col in specs:
        lab = _circuit_full() if name.startswith("circuit") else full_label
        out["outputs"][name] = {"paper_max_abs_error": _worst(df, col, PAPER),
                                "corrected_max_abs_error": _worst(df, col, lab), "corrected": lab}
    if dfb is not None:
        for name in ("peak", "rms"):
            for lab in (PAPER, full_label):
                d = dfb[dfb["configuration"] == lab]
                out["outputs"][f"bump_{name}"][("paper" if lab == PAPER else "corrected") + "_spans_inside_band"] = \
                    int((d[f"{name}_verdict"] == "inside band").sum())
    if dfc is not None:
        for lab in (PAPER, _circuit_full()):
            d = dfc[dfc["configuration"] == lab]
            out["outputs"]["circuit_frequency"][("paper" if lab == PAPER else "corrected") + "_min_mac"] = \
                float(d["mac"].min()) if d["mac"].notna().any() else None
            out["outputs"]["circuit_frequency"][("paper" if lab == PAPER else "corrected") + "_paired_modes"] = \
                int(d["mac"].notna().sum())
    g = out["goal"]
    if df8 is not None:
        d = df8[df8["configuration"] == full_label]
        g["fig8_peak_frequency_within_1pct"] = bool((d["peak_frequency_error"].abs() <= GOAL["fig8_frequency"]).all())
        g["fig8_peak_amplitude_within_10pct"] = bool((d["peak_amplitude_error"].abs() <= GOAL["fig8_amplitude"]).all())
    if df9 is not None and len(df9):
        d = df9[df9["configuration"] == full_label]
        g["fig9_peak_amplitude_within_25pct"] = bool((d["peak_amplitude_error"].abs() <= GOAL["fig9_amplitude"]).all())
    if dfb is not None:
        d = dfb[dfb["configuration"] == full_label]
        g["bump_inside_band"] = bool(((d["peak_verdict"] == "inside band") & (d["rms_verdict"] == "inside band")).all())
    return out


def input_split(df, col, full_label) -> list:
    """The split of an output's error into input model and response model, per span.

    With the kinematic input (eqs 19-23) the continuum / multibody ratio is ``1 + e_k``; driven by
    the multibody's measured boundary motion it is ``1 + e_m``: ``1 + e_m`` is the response model's
    factor, ``(1 + e_k) / (1 + e_m)`` the input model's (their product is the whole gap), for the
    paper's response model (rows ``paper`` / ``measured-input``) and the corrected one
    (``full_label`` / ``+measured-input``).  Spans without a measured row are left out.
    """
    out = []
    if df is None or "status" not in df.columns or col not in df.columns:
        return out
    for s in sorted(set(df["span"])):
        d = df[df["span"] == s].drop_duplicates("configuration").set_index("configuration")
        row = {"span": int(s)}
        for name, kin, mea in (("paper", PAPER, MEASURED), ("corrected", full_label, "+" + MEASURED)):
            if kin not in d.index or mea not in d.index:
                continue
            ek, em = float(d.loc[kin, col]), float(d.loc[mea, col])
            if not (np.isfinite(ek) and np.isfinite(em)):
                continue
            row.update({f"{name}_kinematic_error": ek, f"{name}_measured_error": em,
                        f"{name}_input_model_factor": (1 + ek) / (1 + em), f"{name}_response_model_factor": 1 + em})
        if len(row) > 1:
            out.append(row)
    return out


def _split_text(split, what) -> str:
    if not split:
        return ""
    parts = []
    for r in split:
        if "paper_kinematic_error" not in r:
            continue
        txt = (f"span {r['span']} {100 * r['paper_kinematic_error']:+.0f} % → {100 * r['paper_measured_error']:+.0f} % "
               f"(input model x{r['paper_input_model_factor']:.2f}, response model x{r['paper_response_model_factor']:.2f})")
        if "corrected_kinematic_error" in r:
            txt += (f", corrected {100 * r['corrected_kinematic_error']:+.0f} % → "
                    f"{100 * r['corrected_measured_error']:+.0f} %")
        parts.append(txt)
    return f"{what}, kinematic → measured boundary input: " + "; ".join(parts) if parts else ""


def _circuit_full() -> str:
    return "+" + CIRCUIT_CORRECTIONS[-1]


def _share(df, col, order, quantity_label, spans=SPANS) -> str:
    """Plain words: per span, the paper's error and how much each cumulative step moved it."""
    parts = []
    for s in spans:
        d = df[df["span"] == s].set_index("configuration")
        if PAPER not in d.index:
            continue
        e0 = float(d.loc[PAPER, col])
        prev = e0
        moves = []
        for c in order:
            lab = "+" + c
            if lab not in d.index:
                continue
            e = float(d.loc[lab, col])
            if abs(abs(prev) - abs(e)) >= 0.02:
                moves.append((abs(prev) - abs(e), c, e))
            prev = e
        moves.sort(reverse=True)
        txt = f"span {s} {100 * e0:+.0f} % → {100 * prev:+.0f} %"
        if moves:
            txt += " (" + ", ".join(f"{c} {'closes' if m > 0 else 'opens'} {100 * abs(m):.0f} pt" for m, c, _ in moves[:3]) + ")"
        parts.append(txt)
    return f"{quantity_label}: " + "; ".join(parts)


def owners(df, col, order, threshold=0.05) -> list:
    """Corrections that, alone, shrink the summed |error| over spans by more than ``threshold``
    (fraction), largest first: ``[(name, summed |e| closed, paper's summed |e|)]``."""
    d = df.groupby("configuration")[col].apply(lambda x: float(np.nansum(np.abs(x))))
    if PAPER not in d.index:
        return []
    base = float(d[PAPER])
    out = [(c, base - float(d[c]), base) for c in order if c in d.index and base - float(d[c]) > threshold]
    return sorted(out, key=lambda x: -x[1])


def _lead(df8, df9, dfb, order) -> str:
    """Plain words first: which assumption owns which part of the gap (alone rows)."""
    items = []
    for df, col, what in ((df8, "peak_amplitude_error", "Fig 8 amplitude"), (df8, "tension_peak_error", "Fig 8 dynamic tension"),
                          (df9, "peak_amplitude_error", "Fig 9 resonant peak"),
                          (df9, "same_speed_error", "Fig 9 amplitude at equal speed"),
                          (dfb, "peak_error", "bump peak"), (dfb, "rms_error", "bump RMS")):
        if df is None or not len(df):
            continue
        own = owners(df, col, order)
        if own:
            items.append(f"{what}: " + ", ".join(f"{c} ({100 * g / b:.0f} % of the paper's summed |error|)"
                                                  for c, g, b in own[:3]))
        else:
            items.append(f"{what}: no correction alone moves it by more than 5 points in sum")
    if not items:
        return ""
    return ("Who owns the gap (each correction alone, share of the paper's |error| summed over spans that it closes): "
            + "; ".join(items) + ".")


def _boundary_text(df9, dfb) -> str:
    """Plain words: what ``boundary`` alone (the running track's driven sprocket; on the bump course
    also its rolling roadwheels' k_u, k_v) changes against the paper's continuum, per span."""
    parts = []

    def pair(df, col, scale=100.0, unit="cm"):
        d = df.set_index(["configuration", "span"])[col]
        spans = sorted({s for c, s in d.index if c == PAPER} & {s for c, s in d.index if c == "boundary"})
        return ", ".join(f"span {s} {scale * d[(PAPER, s)]:.2f} → {scale * d[('boundary', s)]:.2f} {unit}" for s in spans)
    if df9 is not None and len(df9) and "boundary" in set(df9["configuration"]):
        parts.append("Fig 9 resonant peak (5 %) " + pair(df9, "continuum_peak_m") + "; at the multibody's speed "
                     "(its zeta(omega)) " + pair(df9, "continuum_same_speed_m"))
    if dfb is not None and len(dfb) and "boundary" in set(dfb["configuration"]):
        parts.append("bump-course window peak " + pair(dfb, "continuum_peak"))
    if not parts:
        return ""
    return ("boundary alone beside the running track (its driven sprocket: rotation held in the continuum; on the "
            "bump course also its rolling roadwheels' k_u1 = 0.313, k_u5 = -0.218 m/rad against the paper's "
            "0.088 / -0.443), paper → boundary: " + "; ".join(parts) + ".")


def sprocket_effect(circuit, zeta, hist=None, fmax_hz=12.0) -> dict:
    """What holding the sprocket (the running track's condition) alone changes in the paper's
    continuum, no multibody involved: circuit frequencies below ``fmax_hz``, the Fig 9 resonant
    peak per span (5 %), and with ``hist`` the bump-course peak per span (5 %, the paper's k_u, k_v)."""
    from comparisons.studies import forced
    from continuum import forcing
    from continuum.inputs import held_wheels_for
    from continuum.modes import circuit_modes
    out = {"frequencies_hz": {}, "fig9_peak_m": {}, "bump_peak_m": {}, "bump_tension_peak_n": {}}
    v = np.linspace(0.5, params.load_fig9().speed_max_mph, 261)
    for spr in ("free", "driven"):
        out["frequencies_hz"][spr] = circuit_modes(circuit, fmax_hz, certify=False,
                                                   held_wheels=held_wheels_for(spr)).frequencies_hz.tolist()
        pr = forcing.polygonal_response(circuit, v * params.MPH, forced.CONTINUUM_MODES, zeta, band_samples=2,
                                        sprocket=spr)
        out["fig9_peak_m"][spr] = [metrics.refined_peak(v, np.abs(pr.midspan_transverse_m[:, i]))[1]
                                   for i in range(len(SPANS))]
        if hist is not None:
            r = forced.continuum_bump(circuit, hist, model=forcing.model_for(circuit, forced.CONTINUUM_MODES, zeta,
                                                                           sprocket=spr))
            out["bump_peak_m"][spr] = np.abs(r.midspan_transverse_m).max(axis=1).tolist()
            out["bump_tension_peak_n"][spr] = np.abs(r.dynamic_tension_n).max(axis=1).tolist()
    return out


def _sprocket_text(eff) -> str:
    f0, f1 = eff["frequencies_hz"]["free"], eff["frequencies_hz"]["driven"]
    n = min(len(f0), len(f1), 8)
    txt = ("Driven sprocket alone (the running track's condition; paper continuum, no multibody), free → driven: "
           "circuit frequencies " + ", ".join(f"{a:.3f}→{b:.3f}" for a, b in zip(f0[:n], f1[:n])) + " Hz; Fig 9 "
           "resonant peak (5 %) " + ", ".join(f"span {s} {100 * a:.2f}→{100 * b:.2f}" for s, a, b in
                                            zip(SPANS, eff["fig9_peak_m"]["free"], eff["fig9_peak_m"]["driven"]))
           + " cm")
    if eff["bump_peak_m"]:
        txt += ("; bump-course peak (5 %, the paper's k_u, k_v) " + ", ".join(
            f"span {s} {100 * a:.1f}→{100 * b:.1f}" for s, a, b in
            zip(SPANS, eff["bump_peak_m"]["free"], eff["bump_peak_m"]["driven"]))
            + " cm, peak dynamic tension " + ", ".join(
            f"{a / 1e3:.0f}→{b / 1e3:.0f}" for a, b in zip(eff["bump_tension_peak_n"]["free"],
                                                         eff["bump_tension_peak_n"]["driven"]))
            + " kN: the held sprocket cuts the loop in two, spans 1-4 no longer feel the rear roadarm and span 5 "
              "alone takes the rear roadwheel's stretch")
    return txt + "."


def _findings(df8, df9, dfb, dfc, summ, order, notes) -> str:
    full = summ["fully_corrected"]
    parts = [_lead(df8, df9, dfb, order), f"Corrections added cumulatively in the order {', '.join(order)} (rows '+name'), and each alone; "
             "e = continuum / multibody - 1, nothing fitted."]
    if df8 is not None:
        parts.append("Fig 8 " + _share(df8, "peak_amplitude_error", order, "peak amplitude") + ". "
                     + _share(df8, "tension_peak_error", order, "peak dynamic tension") + ". "
                     + _share(df8, "peak_frequency_error", order, "peak frequency") + ".")
        sup = df8[df8["mode"] == "supplement"]
        if len(sup):
            parts.append(f"The paper's 8 modes end near 12 Hz and so truncate the upper run's longitudinal mode "
                         f"(multibody 15.3 Hz) that dynamic stretching adds: with all corrections and "
                         f"{sup['configuration'].iloc[0].split(', ')[1]} the peak dynamic tension errors are "
                         + ", ".join(f"{100 * e:+.0f} %" for e in sup["tension_peak_error"])
                         + " and the amplitude errors " + ", ".join(f"{100 * e:+.0f} %" for e in sup["peak_amplitude_error"])
                         + " (spans " + ", ".join(str(s) for s in sup["span"]) + "); the multibody tension still rises "
                         "to the 14 Hz grid edge towards its 15.3 Hz mode, which the continuum puts 7-9 % higher "
                         "(circuit rows), so the rest of the tension gap is that mode's frequency.")
    if df9 is not None and len(df9):
        parts.append("Fig 9 " + _share(df9, "peak_amplitude_error", order, "resonant peak", sorted(set(df9["span"])))
                     + ". " + _share(df9, "same_speed_error", order, "amplitude at the multibody's speed (its zeta(omega))",
                                     sorted(set(df9["span"]))) + ".")
    else:
        parts.append("Fig 9: the running track did not run in this report (full report only): no budget rows.")
    if dfb is not None:
        d5 = dfb[dfb["configuration"] == PAPER + ", 5 %"].set_index("span")
        d0 = dfb[dfb["configuration"] == PAPER].set_index("span")
        if len(d5):
            parts.append("Bump course, damping alone (paper continuum, 5 % scalar → the multibody's zeta(omega) per mode): "
                         "peak error " + ", ".join(f"span {s} {100 * d5.loc[s, 'peak_error']:+.0f} → "
                                                   f"{100 * d0.loc[s, 'peak_error']:+.0f} %" for s in d0.index) + ".")
        parts.append("Bump " + _share(dfb, "peak_error", order, "peak vs ensemble median") + ". "
                     + _share(dfb, "rms_error", order, "RMS vs ensemble median") + ".")
    else:
        parts.append("Bump course: no multibody ensemble in this report (full report only): no budget rows.")
    bt = _boundary_text(df9, dfb)
    if bt:
        parts.append(bt[0].upper() + bt[1:])
    if dfc is not None:
        o = summ["outputs"]["circuit_frequency"]
        parts.append(f"Circuit modes (corrections {', '.join(CIRCUIT_CORRECTIONS)}): largest |frequency error| of a "
                     f"paired mode {100 * o['paper_max_abs_error']:.1f} % (paper, {o['paper_paired_modes']} paired, "
                     f"min MAC {o['paper_min_mac']:.2f}) → {100 * o['corrected_max_abs_error']:.1f} % "
                     f"({o['corrected_paired_modes']} paired, min MAC {o['corrected_min_mac']:.2f}).")
    mi = summ.get("measured_input", {})
    texts = [t for t in (_split_text(mi.get("fig9_same_speed"), "Fig 9 amplitude at the multibody's resonance speed"),
                         _split_text(mi.get("bump_peak"), "Bump peak"), _split_text(mi.get("bump_rms"), "Bump RMS"))
             if t]
    if texts:
        parts.append("measured-input (the continuum driven by the multibody's measured boundary motion at every site, "
                     "multibody.sites; factor = continuum / multibody): " + ". ".join(texts) + ".")
    g = summ["goal"]
    if g:
        parts.append(f"Goal with all corrections ({full}): " + ", ".join(f"{k.replace('_', ' ')}: {'met' if v else 'NOT met'}"
                                                                         for k, v in g.items()) + ".")
    parts.append("Left, named: " + " ".join(notes))
    return " ".join(parts)


# ============================================================================= the study
def _stats_from_forced():
    """The forced study's multibody results from its process caches (never runs the multibody)."""
    from comparisons.studies import forced
    running = forced.cached_running_polygonal()
    mb_bump = forced.cached_running_bump()
    ensemble = None if mb_bump is None else mb_bump.get("ensemble")
    damping = forced._DAMPING_CACHE.get("d") if running else None
    return running, mb_bump, ensemble, damping


def run(ctx):
    import pandas as pd
    from comparisons.report import StudyResult
    from comparisons.studies import forced

    circuit = params.load_circuit()
    zeta = circuit.modal_damping_ratio
    notes = ["boundary: the compliant wheel contacts of the multibody circuit (contact_lengths_m) stay in the circuit "
             "modes only (the forced response's liftings assume a rigid hold);",
             "bending: the multibody itself has k_t = 0 (data/bushing.toml); the identified k_t = 2791 N m/rad "
             "stands for the exudyn chain's pitch discreteness, and as a beam-string EI it raises the circuit "
             "frequencies above the multibody's (circuit rows), so discreteness is not explained by it;",
             "the multibody's nonlinearity on the bump course (slack spans, 0.13-7.9 P0 station tension) is outside "
             "every linear correction."]
    configs = configurations()
    try:
        real = realised()
    except TrackvibError as exc:
        return StudyResult.unavailable(KEY, TITLE, f"realised multibody circuit: {exc}")
    running, mb_bump, ensemble, mb_damping = _stats_from_forced()
    hist = None
    if ensemble is not None:
        hist = forced.bump_histories(forced.BUMP_DURATION_S[bool(ctx.quick)])
    run_real = real
    if running or ensemble is not None:
        try:
            run_real = running_realised()
        except TrackvibError as exc:
            notes.append(f"boundary beside the running track: {exc} (the circuit's conditions used);")
    ev = Evaluator(circuit, real, zeta, ctx.quick, mb_damping, hist,
                   None if mb_bump is None else float(mb_bump["time_s"][-1]), run_real, mb_bump)
    measured = measured_configurations()
    # Fig 8: the forced study's (cached) multibody FRF
    f = forced.fig8_frequencies(ctx.quick)
    mb = forced.multibody_frfs([forced.multibody_frf_case_spec(f, damping=zeta)], ctx.sweeper)[0]
    df8 = None
    if "error" not in mb:
        from comparisons import cases
        amp = cases.fig8().amplitude_m
        mb8 = {"midspan_transverse_m": mb["midspan_transverse_m"] * amp, "dynamic_tension_n": mb["dynamic_tension_n"] * amp}
        full_cs = configs[len(CUMULATIVE_ORDER)][2]
        n20 = modes_below(circuit, full_cs, real)
        df8 = pd.DataFrame(fig8_rows(ev, configs, f, mb8, (f"+{CUMULATIVE_ORDER[-1]}, {n20} modes < {FMAX_HZ:g} Hz",
                                                           full_cs, n20)) + not_run_rows("fig8", measured, FIG8_NOT_MEASURED))
    else:
        notes.append(f"Fig 8 multibody: {mb['error']}.")
    df9 = None
    if running:
        fig9 = params.load_fig9()
        v_mph = np.linspace(max(forced.FIG9_SPEED_MIN_MPH, fig9.speed_min_mph), fig9.speed_max_mph,
                            forced.FIG9_POINTS[bool(ctx.quick)])
        df9 = pd.DataFrame(fig9_rows(ev, configs, v_mph, running, measured))
    else:
        notes.append("measured-input for Fig 9: not run (no running-track resonance runs in this report).")
    dfb = pd.DataFrame(bump_rows(ev, configs, ensemble, measured=measured)) if ensemble is not None else None
    if dfb is None:
        notes.append("measured-input for the bump course: not run (no multibody bump ensemble in this report).")
    circuit_configs = configurations(CIRCUIT_CORRECTIONS)
    dfc = None
    try:
        dfc = pd.DataFrame(circuit_rows(circuit, real, multibody_circuit_modes(), circuit_configs))
    except TrackvibError as exc:
        notes.append(f"circuit part: {exc}.")
    full = "+" + CUMULATIVE_ORDER[-1]
    summ = summary(df8, df9, dfb, dfc, full)
    summ["measured_input"] = {"fig9_same_speed": input_split(df9, "same_speed_error", full),
                              "bump_peak": input_split(dfb, "peak_error", full),
                              "bump_rms": input_split(dfb, "rms_error", full)}
    findings = _findings(df8, df9, dfb, dfc, summ, CUMULATIVE_ORDER, notes)
    try:
        eff_hist = hist if hist is not None else forced.bump_histories(forced.BUMP_DURATION_S[bool(ctx.quick)])
    except TrackvibError:
        eff_hist = None
    effect = sprocket_effect(circuit, zeta, eff_hist)
    findings += " " + _sprocket_text(effect)
    frames = [d for d in (df8, df9, dfb, dfc) if d is not None]
    budget = pd.concat(frames, ignore_index=True, sort=False) if frames else pd.DataFrame()
    results = {"error_budget": {
        "order": list(CUMULATIVE_ORDER), "circuit_corrections": list(CIRCUIT_CORRECTIONS), "goal": GOAL,
        "summary": summ, "validity": validity_text(summ), "notes": notes,
        "bump_damping": None if mb_damping is None else "continuum given the multibody's zeta(omega) per mode "
                                                          "(nearest running-track mode); row 'paper, 5 %' scalar",
        "fig8": _records(df8), "fig9": _records(df9), "bump": _records(dfb), "circuit": _records(dfc),
        "driven_sprocket_effect": metrics.json_clean(effect)}}
    tables = budget_tables(budget)
    return StudyResult(KEY, TITLE, findings=findings, tables=tables, results=results)


def budget_tables(budget) -> dict:
    """The study's tables: the budget, written to ``tables/error_budget.csv`` (issue 16; a table
    named like its study, :func:`comparisons.report.table_file`)."""
    return {KEY: budget}


def validity_text(summ) -> dict:
    """One cell per validity row of the report's summary (``comparisons.summary``): the fully
    corrected continuum's worst error against the multibody, in words."""
    o = summ.get("outputs", {})

    def worst(name):
        v = o.get(name, {}).get("corrected_max_abs_error")
        return None if v is None or v != v else float(v)

    def pct(v):
        return "n/a" if v is None else f"{100 * v:.1f} %"

    out = {}
    if "circuit_frequency" in o:
        out["circuit"] = f"worst |e| {pct(worst('circuit_frequency'))} ({o['circuit_frequency'].get('corrected')})"
    if "fig8_peak_frequency" in o:
        out["fig8"] = (f"peak frequency |e| <= {pct(worst('fig8_peak_frequency'))}, amplitude "
                       f"<= {pct(worst('fig8_peak_amplitude'))}, dynamic tension <= {pct(worst('fig8_tension_peak'))}")
    if "fig9_peak_amplitude" in o:
        out["fig9"] = (f"peak amplitude |e| <= {pct(worst('fig9_peak_amplitude'))}, resonance speed "
                       f"<= {pct(worst('fig9_resonance_speed'))}")
    if "bump_peak" in o:
        b = o["bump_peak"]
        out["bump"] = (f"{b.get('corrected_spans_inside_band', 0)} of 5 span peaks inside the multibody band "
                       f"(paper: {b.get('paper_spans_inside_band', 0)}); worst |e| {pct(worst('bump_peak'))}")
    return out


def _records(df):
    if df is None:
        return None
    return metrics.json_clean(df.to_dict("records"))
