"""``trackvib polygonal --model continuum``: steady-state response to polygonal action vs speed.

Paper sec 4.4.2, Fig 9: transverse kinematic inputs at the front roadwheel, idler, sprocket and
rear roadwheel with the (A11) amplitudes, frequency Omega = 2 pi V / L_pitch (23) and phases from
the fractional pitch counts of the geometry; ``--modes``-mode expansion, modal damping
``--damping``.  The phases swing strongly with the pitch length, so the result also carries the
envelope over pitch lengths within +-2 % (``pitch_band_*`` keys, shaded in the plot).

``--corrections a,b``: issue 16's corrections (:mod:`continuum.corrections`); ``transport`` takes each
speed as the track speed, ``roller-sites`` adds the support rollers (their amplitudes and phases in the JSON).
"""
from __future__ import annotations

import numpy as np

from comparisons import cases
from continuum.shared.errors import check_int
from continuum.shared.layout import LAYOUT

#: Default speed points of the Fig 9 sweep (281, data/excitations.toml).
DEFAULT_POINTS = cases.fig9_points("continuum")
PITCH_BAND = 0.02


def _spanmap(a) -> dict:
    return LAYOUT.span_map([float(x) for x in a[:, i]] for i in range(LAYOUT.n_spans))


def run(args) -> dict:
    from comparisons.commands import refuse_multibody_flags
    refuse_multibody_flags(args)
    from continuum import forcing
    from continuum.shared import params

    points = DEFAULT_POINTS if args.points is None else args.points
    speeds_mph = forcing.check_speed_range(args.vmin_mph, args.vmax_mph, points)
    modes = check_int("--modes", args.modes, 1)
    damping = forcing.check_damping(args.damping)
    from comparisons.realised import corrections_flag
    cs, realised = corrections_flag(args)
    from continuum.corrections import sprocket_condition
    sprocket = sprocket_condition(cs, realised, args.sprocket)
    r = forcing.polygonal_response(params.load_circuit(), speeds_mph * params.MPH, modes, damping,
                                   pitch_band_fraction=PITCH_BAND, corrections=cs, realised=realised,
                                   sprocket=args.sprocket)
    sites = forcing.polygonal_sites_from_geometry()
    out = {
        "model": "continuum",
        "modes": int(modes),
        "damping": damping,
        "sprocket": sprocket,
        "pitch_length_m": float(r.pitch_length_m),
        "pitch_band_fraction": PITCH_BAND,
        "site_amplitudes_m": [float(x) for x in sites.amplitudes_m()],
        "site_phases_rad": [float(x) for x in sites.phases_rad()],
        "speed_mph": [float(x) for x in speeds_mph],
        "frequency_hz": [float(x) for x in r.frequency_hz],
        "midspan_transverse_amplitude_m": _spanmap(np.abs(r.midspan_transverse_m)),
        "pitch_band_min_m": _spanmap(r.band_min_m),
        "pitch_band_max_m": _spanmap(r.band_max_m),
    }
    if cs:
        from continuum.corrections import ordered
        out["corrections"] = list(ordered(cs))
        if "roller-sites" in cs:
            from continuum.corrections import corrected_model
            rs = corrected_model(params.load_circuit(), cs, modes, damping, realised=realised).roller_sites
            out["roller_amplitudes_m"] = [float(abs(x)) for x in rs.phasors()]
            out["roller_phases_rad"] = [float(np.angle(x) % (2 * np.pi)) for x in rs.phasors()]
    return out


def table(result) -> str:
    v = np.array(result["speed_mph"])
    lines = [f"continuum polygonal action, {result['modes']} modes, damping {result['damping']:g}, "
             f"pitch {result['pitch_length_m']:g} m (band +-{result['pitch_band_fraction'] * 100:g} %)",
             "span  peak amplitude (m)  at (mph)   band max (m)"]
    for s in LAYOUT.span_keys:
        a = np.array(result["midspan_transverse_amplitude_m"][s])
        lines.append(f"{s:>4s}  {a.max():18.4g}  {v[a.argmax()]:8.3f}   {max(result['pitch_band_max_m'][s]):12.4g}")
    return "\n".join(lines)


def plot(result, args):
    from comparisons.output import pyplot
    plt = pyplot()

    v = np.array(result["speed_mph"])
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for s in LAYOUT.span_keys:
        line, = ax.plot(v, np.array(result["midspan_transverse_amplitude_m"][s]) * 100, label=f"span {s}")
        ax.fill_between(v, np.array(result["pitch_band_min_m"][s]) * 100, np.array(result["pitch_band_max_m"][s]) * 100,
                        color=line.get_color(), alpha=0.2, lw=0)
    ax.set_xlabel("vehicle speed (mph)")
    ax.set_ylabel("mid-span transverse amplitude (cm)")
    ax.set_title(f"continuum: polygonal action (cf. Fig 9); bands: pitch +-{result['pitch_band_fraction'] * 100:g} %")
    ax.legend()
    fig.tight_layout()
    return fig
