"""Measured boundary motion of the running track at the continuum's boundary sites (issue 16, ``measured-input``).

The continuum is driven at the ends of its five upper spans (:mod:`continuum.inputs`, eqs 17-23):
``U_1(0)``, ``V_1(0)``, ``V`` at the idler, the rollers and the sprocket, ``U_5(L_5)``, ``V_5(L_5)``.
This module measures the same quantities on the running multibody track, so that the continuum can
be driven by the multibody's *measured* boundary motion instead of its kinematic input model.

Sites
-----
The ten static tangent points of the running track's static belt path
(:attr:`multibody.running.RunningTrack.path`, data/geometry.toml with the running idler position):
for span i = 1..5 (``LAYOUT.spans``) the point where it leaves wheel i (``S_i = 0``, ``"start"``)
and the point where it meets wheel i+1 (``S_i = L_i``, ``"end"``), in the order
``(1, start), (1, end), (2, start), ..., (5, end)``.  Each site carries the static span tangent
``t_i`` (towards +S, i.e. towards the next wheel in circuit order) and the static span normal ``n_i``
(upwards: towards the centre of curvature of the sagged span), the frame of
:mod:`continuum.inputs`.

Definitions (measured at points carried by the wheel centres; the chain moves through them)
-------------------------------------------------------------------------------------------
Each site moves with the centre of the wheel it lies on (``d_w(t)``, the roadwheels on their
roadarms, the idler during the running tensioner; fixed otherwise), its frame ``t_i``, ``n_i``
fixed: it stays at the tangent point of a translated wheel, so a roadwheel lifted by 10-15 cm on
the bump course is read at its span end and not on its wrap arc (a fixed site would add the arc's
``d_t^2 / 2R``, ~2 cm there).

* **Transverse** ``V(site, t)`` (m): ``d_w . n_i`` plus the normal coordinate ``b`` along ``n_i``,
  relative to the carried site, of the chain polygon (pins joined by straight pitches) where it
  crosses the line through the carried site along ``n_i``, minus its static value.  This is the
  continuum's ``V_i`` at that span end (positive upwards; a translation ``d`` of a smooth pin path
  gives ``V = d . n_i``, the ``k_v alpha`` of eqs 17-18, and the pin polygon on a wheel gives the
  chordal rise and fall of eqs 19-22 directly; on a chord at angle beta to ``t_i`` a shift ``s``
  of the chain along itself reads ``-tan(beta) s``).
* **Longitudinal** ``U(site, t)`` (m): the continuum's ``U_i`` at that span end, the displacement
  along ``t_i`` of the material at the site with the steady transport removed.  The material
  label at the crossing is ``sigma = (j + f) L_run`` (pin j, fraction f of the crossing along pitch
  j, pins numbered along +S, ``L_run`` the static pin spacing
  :attr:`~multibody.running.RunningTrack.running_pitch_m`).  The material moves at ``-V`` along S
  (upper run forward), so the material at a fixed site satisfies ``sigma(t) = S_site + X(t) - U``
  with ``X(t)`` the prescribed transport (the sprocket advances one pin per pitch angle:
  ``X = sprocket angle / phi_s * L_run``, the speed ramp included):
  ``U = d_w . t_i + X(t) - (sigma(t) - sigma_static)``, with ``sigma`` (read at the carried site)
  unwrapped over the 78-pin loop.  The transport is removed in pin counts (exact), so the label
  scale ``L_run`` only multiplies the small deviation.  A translation ``d`` of the path gives
  ``U = d . t_i`` (``k_u alpha``); a roadwheel rolling on the lower run adds the track it pays out
  (the ``"rolling"`` k_u of :func:`comparisons.realised.roadwheel_kinematics`).

The continuum's inputs (:func:`continuum_inputs`): ``U``/``V`` at the two roadwheel sites (span 1
start, span 5 end); at a wheel between two spans (idler, rollers, sprocket) the continuum has ONE
transverse input ``V_a(L_a) = V_b(0)``: the mean of the two measured sites (the arriving span's end
and the leaving span's start).  The longitudinal motion at the inner sites is the wheel rotation
``r theta``, a degree of freedom of the continuum, not an input: measured, not fed.

Measured (December 2026)
------------------------
* Fig 9 resonance runs (1.7-4.2 mph): first-harmonic site amplitudes 6.4-8.4 mm at the four
  wrapped wheels against (A11) 7.3-7.8 mm; 0.2-0.5 mm of U at the front, 1.2-1.3 mm at the rear
  roadwheel (none in eqs 19-23); phases relative to V_1(0), the same in all five runs within
  ~10 deg: idler -100, sprocket -173, rear roadwheel -104 deg against the fractional-pitch phases
  +82 / -159 / -168 deg; roller sites 0.03-0.08 mm (eqs 19-22: none; ``roller-sites``: 2.0-2.1 mm):
  the pitch resting on a roller does not move at the tangent points, the pin-on-top / link-on-top
  height change shows half a pitch away, so the measured input under-feeds the rollers.
* The rear roadwheel holds one seated pin statically: its site pitch joins a free span-5 pin, so
  the "boundary" motion read there is partly span 5's own response, and the wheel pivots about
  the first lower-run pin (1.12 rad/rad against rolling 0.70).
* At rest (1e-6 m/s, tensioner off) the running model leaves its static state in the first
  steps: site motion up to 4.8 mm (sprocket), 2.9 mm (idler), 3.2 mm (rear roadwheel) and 6 mm at
  the mid-span stations within 0.5 s (seat switching at the first pre-steps, not the extractor:
  the re-solved static state reads zero to 1e-9 m).

Cost: one vectorised crossing of the 78-pitch polygon with the 10 site normals per output sample
(:func:`site_readings`), inside the running track's existing sampler (``simulate(...,
sample_sites=True)``); the unwrapping and transport removal is vectorised over the whole record
(:func:`site_motion`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from continuum.shared.errors import TrackvibError
from continuum.shared.layout import LAYOUT

#: Site order: (span, end) for every upper span's start and end.
SITES = tuple((span, end) for span in LAYOUT.spans for end in ("start", "end"))
#: Site names (``span1_start`` ...).
SITE_NAMES = tuple(f"span{s}_{e}" for s, e in SITES)
#: Half-width (m) of the band about a (carried) site in which a chain crossing of its normal line
#: counts: keeps the far side of the wrapped wheels out (diameters 0.64-0.68 m; the rollers, 0.26 m,
#: carry no track on their far side) and the slack-span lift-off at the idler and rollers in.
CROSSING_BAND_M = 0.30


@dataclass(frozen=True)
class SiteFrame:
    """The boundary sites of a running track and their static readings (SI units).

    Attributes
    ----------
    points_m, tangents, normals : ndarray (10, 2)
        Static tangent points, span tangents (towards +S) and upward span normals, :data:`SITES` order.
    static_normal_m : ndarray (10,)
        Normal coordinate of the static chain polygon at each site, m.
    static_label_pitches : ndarray (10,)
        Material label (pin index + fraction) of the static chain at each site, pitches.
    pitch_m : float
        Static pin spacing L_run, m.
    n_pins : int
    wheels : ndarray (10,) int
        Loop index of the wheel each site lies on (its centre carries the site).
    static_along_m : ndarray (10,)
        ``d_w . t`` of the static state (the idler's static tensioner offset), m.
    """

    points_m: np.ndarray
    tangents: np.ndarray
    normals: np.ndarray
    static_normal_m: np.ndarray
    static_label_pitches: np.ndarray
    pitch_m: float
    n_pins: int
    wheels: np.ndarray = None
    static_along_m: np.ndarray = None


def site_geometry(track) -> tuple:
    """(points, tangents, normals) (10, 2) of the static belt path's span ends (:data:`SITES` order)."""
    pts, tan, nrm = [], [], []
    for i in range(LAYOUT.n_spans):
        a, b = (np.asarray(x, float) for x in track.path.lines[i])
        for p in (a, b):
            pts.append(p)
            tan.append(track.span_tangents[i])
            nrm.append(track.span_normals[i])
    return np.array(pts), np.array(tan), np.array(nrm)


def _crossings(points, tangents, normals, pins, band_m=CROSSING_BAND_M):
    """Normal coordinate (m) and label (pitches) of the chain polygon's crossing with each site's
    normal line, (n_sites,) each, NaN where no pitch crosses within ``band_m``."""
    pins = np.asarray(pins, float)
    nxt = np.roll(pins, -1, axis=0)
    r0 = pins[None, :, :] - points[:, None, :]               # (S, n, 2)
    r1 = nxt[None, :, :] - points[:, None, :]
    a0 = np.einsum("snk,sk->sn", r0, tangents)
    a1 = np.einsum("snk,sk->sn", r1, tangents)
    b0 = np.einsum("snk,sk->sn", r0, normals)
    b1 = np.einsum("snk,sk->sn", r1, normals)
    with np.errstate(invalid="ignore", divide="ignore"):
        f = a0 / (a0 - a1)
    b = b0 + f * (b1 - b0)
    ok = (a0 <= 0.0) != (a1 <= 0.0)
    ok &= np.abs(b) < band_m
    score = np.where(ok, np.abs(b), np.inf)
    k = np.argmin(score, axis=1)
    rows = np.arange(len(points))
    found = np.isfinite(score[rows, k])
    normal = np.where(found, b[rows, k], np.nan)
    label = np.where(found, k + f[rows, k], np.nan)
    return normal, label


def site_frame(track, q=None) -> SiteFrame:
    """The sites of ``track`` with their readings in the state ``q`` (default: the current
    coordinates, the static equilibrium of a freshly built track).

    Raises
    ------
    TrackvibError
        If the static chain does not cross a site's normal line within :data:`CROSSING_BAND_M`.
    """
    pts, tan, nrm = site_geometry(track)
    if q is None:
        q = np.asarray(track.mbs.systemData.GetODE2Coordinates())
    pins = track.pin_positions(q)
    wheels = np.array([w for k in range(LAYOUT.n_spans) for w in (k, k + 1)])   # span k+1: wheel k -> k+1
    d = np.asarray(q)[track.indices()["wheel"][:, :2]][wheels]
    normal, label = _crossings(pts + d, tan, nrm, pins)
    if not np.all(np.isfinite(normal)):
        bad = [SITE_NAMES[i] for i in np.nonzero(~np.isfinite(normal))[0]]
        raise TrackvibError(f"running track sites: the static chain does not cross site(s) {', '.join(bad)} "
                            f"within +-{CROSSING_BAND_M} m")
    normal = normal + np.einsum("sk,sk->s", d, nrm)
    return SiteFrame(pts, tan, nrm, normal, label, float(track.running_pitch_m), int(len(pins)), wheels,
                     np.einsum("sk,sk->s", d, tan))


def site_readings(frame: SiteFrame, pins, wheel_displacements_m=None) -> tuple:
    """Raw readings of one state at the sites carried by the wheel centres.

    Parameters
    ----------
    pins : array (n_pins, 2)
    wheel_displacements_m : array (n_wheels, 2), optional
        Centre displacement of every loop wheel from the static state, m (None: none).

    Returns
    -------
    normal_m : ndarray (10,)
        ``d_w . n`` plus the chain's normal coordinate relative to the carried site, m.
    label_pitches : ndarray (10,)
        Material label at the crossing, pitches.
    along_m : ndarray (10,)
        ``d_w . t``, m.
    """
    if wheel_displacements_m is None or frame.wheels is None:
        d = np.zeros_like(frame.points_m)
    else:
        d = np.asarray(wheel_displacements_m, float)[frame.wheels]
    normal, label = _crossings(frame.points_m + d, frame.tangents, frame.normals, pins)
    return (normal + np.einsum("sk,sk->s", d, frame.normals), label,
            np.einsum("sk,sk->s", d, frame.tangents))


def site_motion(frame: SiteFrame, normal_m, label_pitches, transport_m, along_m=None) -> tuple:
    """Transverse and longitudinal site motion from a record of raw readings (module docstring).

    Parameters
    ----------
    normal_m, label_pitches : array (T, 10)
        :func:`site_readings` per sample (NaN where the chain left the band).
    transport_m : array (T,)
        Prescribed transport X(t) of the material along -S (sprocket angle / phi_s * L_run), m.
    along_m : array (T, 10), optional
        The carried sites' displacement along ``t`` (:func:`site_readings`), m (None: 0).

    Returns
    -------
    transverse_m, longitudinal_m : ndarray (T, 10)
        ``V = b - b_static`` and ``U = X - (sigma - sigma_static)``, m.
    """
    b = np.asarray(normal_m, float)
    lab = np.asarray(label_pitches, float)
    x = np.asarray(transport_m, float)
    n = frame.n_pins
    transverse = b - frame.static_normal_m[None, :]
    # unwrap the label over the loop (one sample moves far less than half the loop), NaN-safe
    rel = lab - frame.static_label_pitches[None, :]
    rel = np.remainder(rel + 0.5 * n, n) - 0.5 * n          # (-n/2, n/2] before unwrapping in time
    finite = np.isfinite(rel)
    last = np.maximum.accumulate(np.where(finite, np.arange(len(rel))[:, None], 0), axis=0)
    filled = np.where(finite, rel, np.take_along_axis(np.where(finite, rel, 0.0), last, axis=0))
    ang = np.unwrap(filled * (2.0 * np.pi / n), axis=0) * (n / (2.0 * np.pi))
    ang[~finite] = np.nan
    longitudinal = (x[:, None] / frame.pitch_m - ang) * frame.pitch_m
    if along_m is not None:
        static = 0.0 if frame.static_along_m is None else frame.static_along_m[None, :]
        longitudinal = longitudinal + (np.asarray(along_m, float) - static)
    return transverse, longitudinal


def input_names(rollers: bool = False) -> tuple:
    """Names of the continuum's boundary inputs in its order (``continuum.inputs.INPUTS``, built
    here from the loop layout: the multibody imports only the shared layer), then the rollers'."""
    front, rear = LAYOUT.roadwheels
    inner = [w for w in (site.replace("-", "_") for site in LAYOUT.polygonal_sites) if w not in LAYOUT.roadwheels]
    names = (f"{front}_longitudinal_m", f"{front}_transverse_m", *(f"{w}_transverse_m" for w in inner),
             f"{rear}_longitudinal_m", f"{rear}_transverse_m")
    return names + (tuple(f"{r}_transverse_m" for r in LAYOUT.rollers) if rollers else ())


def continuum_inputs(transverse_m, longitudinal_m, rollers: bool = False) -> np.ndarray:
    """The continuum's boundary inputs (:func:`input_names` order = ``continuum.inputs.INPUTS``,
    then the rollers' transverse inputs when ``rollers``) from the site motion, (n_inputs, T) in m.

    Roadwheels: U and V of their site (span 1 start, span 5 end).  A wheel between two spans: the
    mean of the transverse motion of the arriving span's end and the leaving span's start.
    """
    v = np.asarray(transverse_m, float)
    u = np.asarray(longitudinal_m, float)
    col = {name: i for i, name in enumerate(SITES)}
    front, rear = LAYOUT.roadwheels
    first, last = LAYOUT.spans[0], LAYOUT.spans[-1]

    def between(wheel):
        a, b = LAYOUT.spans_over(wheel)
        return 0.5 * (v[:, col[(a, "end")]] + v[:, col[(b, "start")]])

    rows = []
    for name in input_names(rollers):
        wheel, direction = name[:-2].rsplit("_", 1)
        if wheel == front:
            rows.append((u if direction == "longitudinal" else v)[:, col[(first, "start")]])
        elif wheel == rear:
            rows.append((u if direction == "longitudinal" else v)[:, col[(last, "end")]])
        else:
            rows.append(between(wheel))
    return np.array(rows)


__all__ = ["SITES", "SITE_NAMES", "SiteFrame", "site_frame", "site_geometry", "site_readings", "site_motion",
           "continuum_inputs", "input_names", "harmonic_phasors"]


def harmonic_phasors(time_s, signals, frequency_hz: float, start_s: float | None = None) -> np.ndarray:
    """Complex first-harmonic amplitudes X of signals, ``x(t) ~ mean + Re(X e^{i 2 pi f t})``.

    Least squares on [1, cos, sin] over the whole periods after ``start_s``
    (:func:`continuum.shared.metrics.whole_periods_window`; None: every sample).

    Parameters
    ----------
    time_s : array (T,)
    signals : array (T,) or (T, k)
        Any unit (e.g. the site motion in m).
    frequency_hz : float

    Returns
    -------
    complex or ndarray (k,) complex
        In the unit of ``signals``; the convention of :func:`continuum.inputs.polygonal_phasors`.
    """
    from continuum.shared.metrics import whole_periods_window
    t = np.asarray(time_s, float)
    y = np.asarray(signals, float)
    if start_s is not None:
        m = whole_periods_window(t, frequency_hz, start_s)
        t, y = t[m], y[m]
    w = 2.0 * np.pi * float(frequency_hz) * t
    a = np.column_stack([np.ones_like(w), np.cos(w), np.sin(w)])
    coef = np.linalg.lstsq(a, y, rcond=None)[0]
    return coef[1] - 1j * coef[2]
