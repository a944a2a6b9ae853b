"""Rest sag of the free spans against the funicular (parabola) law, the same measure for every model.

A free span of a pin-jointed chain at rest carries the weight m_p g of one pitch at each pin; its
pins lie on the funicular polygon of those loads, whose vertices sit on the parabola

    d(x) = w cos(theta) x (L - x) / (2 T)

below the chord of length L (inclination theta) between the span's two end pins, w = m_p g / l the
weight per unit length, T the span tension (the chordwise pull changes T by the weight's chord
component along an inclined span; the mean tension is used, an error of order
w L sin(theta) / (2 T) at the ends).  The law is the continuum's own static sag shape (its
quasi-static span, Irvine's parameter ~ 0), so a model whose pins follow it from its *own*
tension and chord has the continuum's statics for that geometry: this is how the rest statics of
the running track (``engagement`` seats or contact) and of the multibody circuit are compared like
with like, although their geometries differ (78 pitches of 0.197 m move the running idler 6.7 cm
forward; the contact pins sink into the rims).

The end pins of a span are the pins next to its free pins that a wheel or a roller holds: a pin
within ``hold_tolerance_m`` of a wheel's pitch circle (or inside it: contact penetration), a pitch
whose link lies on a roller.  The sag is measured along the chord's downward normal at every
interior pin; ``station_sag_m`` is its value at the chord middle (interpolated between pins).

Public API
----------
``ChordSag`` (dataclass), ``chord_sag(pins, tension_n, pitch_mass_kg, gravity_m_s2)``,
``running_rest_sags(track) -> pandas.DataFrame``, ``circuit_rest_sags(model, static) -> DataFrame``.
Units: SI (m, N, kg, rad).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from continuum.shared.errors import TrackvibError

#: distance beyond a wheel's pitch circle (m) within which a pin counts as held by it (seats put
#: seated pins on the circle to round-off; contact pins sink inside it)
HOLD_TOLERANCE_M = 5e-4


@dataclass(frozen=True)
class ChordSag:
    """Sag of one free span's pins below the chord of its end pins.

    Attributes
    ----------
    chord_m : float
        Chord length L between the end pins, m.
    inclination_rad : float
        Chord inclination theta to the horizontal, rad.
    x_m, sag_m, parabola_m : ndarray
        Chordwise position, measured sag and funicular-law sag of every interior pin, m.
    station_sag_m, station_parabola_m : float
        Both at the chord middle, each linear between the two pins around it (the polygon's value;
        the law's pins joined by straight pitches), m.
    continuum_sag_m : float
        The continuous parabola at the chord middle, w cos(theta) L^2 / (8 T) (the continuum's
        static sag of this chord and tension; it exceeds the polygon's by up to w l^2 / (8 T) when
        the middle falls between two pins), m.
    free_pins : int
    """

    chord_m: float
    inclination_rad: float
    x_m: np.ndarray
    sag_m: np.ndarray
    parabola_m: np.ndarray
    station_sag_m: float
    station_parabola_m: float
    continuum_sag_m: float
    free_pins: int


def chord_sag(pins, tension_n: float, pitch_mass_kg: float, gravity_m_s2: float) -> ChordSag:
    """Sag of ``pins`` (m+1, 2; end pins first and last, loop order) below their end chord, with
    the funicular law at tension ``tension_n`` (N) and pitch weight ``pitch_mass_kg`` g."""
    p = np.asarray(pins, float)
    if len(p) < 3:
        raise TrackvibError(f"chord_sag: a span needs at least one free pin between its end pins, got {len(p)} pins")
    if not tension_n > 0:
        raise TrackvibError(f"chord_sag: tension_n must be > 0 N, got {tension_n}")
    d = p[-1] - p[0]
    length = float(math.hypot(*d))
    t = d / length
    n = np.array([t[1], -t[0]])               # a normal of the chord ...
    if n[1] > 0:                              # ... pointing down (gravity side)
        n = -n
    theta = math.atan2(abs(d[1]), abs(d[0]))
    x = (p[1:-1] - p[0]) @ t
    sag = (p[1:-1] - p[0]) @ n
    ell = length / (len(p) - 1)               # load spacing along the chord
    w = pitch_mass_kg * gravity_m_s2 / ell
    parabola = w * math.cos(theta) * x * (length - x) / (2.0 * tension_n)
    xs = np.concatenate([[0.0], x, [length]])
    mid = 0.5 * length
    return ChordSag(chord_m=length, inclination_rad=theta, x_m=x, sag_m=sag, parabola_m=parabola,
                    station_sag_m=float(np.interp(mid, xs, np.concatenate([[0.0], sag, [0.0]]))),
                    station_parabola_m=float(np.interp(mid, xs, np.concatenate([[0.0], parabola, [0.0]]))),
                    continuum_sag_m=float(w * math.cos(theta) * mid * mid / (2.0 * tension_n)),
                    free_pins=len(x))


def _rows(sags, tensions, model) -> "pandas.DataFrame":
    import pandas as pd
    rows = []
    for s, (cs, ten) in enumerate(zip(sags, tensions), start=1):
        err = cs.sag_m - cs.parabola_m
        rows.append({"model": model, "span": s, "tension_n": float(ten), "chord_m": cs.chord_m,
                     "inclination_rad": cs.inclination_rad, "free_pins": cs.free_pins,
                     "station_sag_m": cs.station_sag_m, "station_parabola_m": cs.station_parabola_m,
                     "station_error_fraction": cs.station_sag_m / cs.station_parabola_m - 1.0,
                     "continuum_sag_m": cs.continuum_sag_m,
                     "max_pin_deviation_m": float(np.max(np.abs(err)))})
    return pd.DataFrame(rows)


def _held_pins(track, pins, q) -> np.ndarray:
    """Pins held by a wheel (within HOLD_TOLERANCE_M of its pitch circle or inside) or by a roller
    (a pin of a pitch whose link lies on the roller: the segment within the tolerance of its rim)."""
    from .running import ROLLERS
    idx_w = track.indices()["wheel"]
    centres = track.wheel_centres_m + q[idx_w[:, :2]]
    radii = track.wheel_radii_m
    held = np.zeros(len(pins), dtype=bool)
    rollers = set(int(r) for r in ROLLERS)
    for w in range(len(radii)):
        if w in rollers:
            continue
        held |= np.hypot(*(pins - centres[w]).T) <= radii[w] + HOLD_TOLERANCE_M
    nxt = np.roll(pins, -1, axis=0)
    for w in rollers:
        d = nxt - pins
        u = np.clip(((centres[w] - pins) * d).sum(axis=1) / (d * d).sum(axis=1), 0.0, 1.0)
        dist = np.hypot(*(pins + u[:, None] * d - centres[w]).T)
        on = np.nonzero(dist <= radii[w] + HOLD_TOLERANCE_M)[0]
        held[on] = True
        held[(on + 1) % len(pins)] = True
    return held


def running_rest_sags(track) -> "pandas.DataFrame":
    """Rest sags of the five free spans of a built running track (its static state), one row per
    span: tension (the track's ``static_tension_n``), chord, inclination, free pins, station sag
    measured and by the funicular law, their relative difference and the largest pin deviation."""
    from .running import SPANS, _pin_points, span_of_points
    q = np.asarray(track.mbs.systemData.GetODE2Coordinates())
    pins = _pin_points(track, q)
    held = _held_pins(track, pins, q)
    region = span_of_points(track, pins)
    n = len(pins)
    sags = []
    for s in SPANS:
        free = np.nonzero((region == s) & ~held)[0]
        if not len(free):
            raise TrackvibError(f"running_rest_sags: span {s} has no free pin at rest")
        # the free pins of a span are one run in loop order (it may wrap around index 0)
        order = np.sort((free - free[0]) % n) + free[0]
        first, last = int(order[0]) % n, int(order[-1]) % n
        if len(order) != (last - first) % n + 1:
            raise TrackvibError(f"running_rest_sags: the free pins of span {s} are not one run")
        a, b = (first - 1) % n, (last + 1) % n
        if not (held[a] and held[b]):
            raise TrackvibError(f"running_rest_sags: span {s}: an end pin is not held by a wheel or roller")
        idx = [(a + k) % n for k in range((b - a) % n + 1)]
        sags.append(chord_sag(pins[idx], float(track.static_tension_n[s - 1]), track.chain.pitch_mass_kg,
                              track.chain.gravity_m_s2))
    return _rows(sags, track.static_tension_n, f"running ({track.params.engagement})")


def circuit_rest_sags(model, static) -> "pandas.DataFrame":
    """The same table for the multibody circuit (:mod:`multibody.circuit`) in its static state
    ``static`` (:class:`multibody.circuit.StaticState`: the span pins with their end pins, the mean
    bushing tension per span)."""
    from .circuit import SEGMENTS, SPANS
    sags = [chord_sag(static.pin_positions_m[s], static.mean_tension_n[s - 1],
                      model.chains[SEGMENTS.index(f"span{s}")].pitch_mass_kg, model.gravity_m_s2) for s in SPANS]
    return _rows(sags, static.mean_tension_n, "circuit")

