"""Figures of the continuum modes: the Fig 7 analog (each circuit mode drawn on the track geometry)."""
from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

#: displayed peak displacement of a mode (shapes are normalised to a 1 m peak), m
DISPLAY_AMPLITUDE_M = 0.25


def _load_geometry():
    try:
        from .shared.geometry import load_geometry
        return load_geometry()
    except Exception:  # geometry data not available: draw on an unrolled axis instead
        return None


def _draw_geometry(ax, geometry):
    import matplotlib.patches as mpatches
    for c, r in zip(geometry.wheel_centres_m, geometry.wheel_radii_m):
        ax.add_patch(mpatches.Circle(c, r, fill=False, color="0.75", lw=0.8))
    for c in geometry.roadwheel_centres_m:
        ax.add_patch(mpatches.Circle(c, geometry.roadwheel_radius_m, fill=False, color="0.85", lw=0.6))
    for a, b in zip(geometry.span_start_points_m, geometry.span_end_points_m):
        ax.plot([a[0], b[0]], [a[1], b[1]], color="0.6", lw=0.8, ls="--")


def plot_circuit_modes(modes, geometry=None, n: int = 4, unrolled: bool | None = None) -> Figure:
    """Draw the first ``n`` modes (Fig 7 analog).

    Parameters
    ----------
    modes : continuum.modes.CircuitModes
    geometry : continuum.shared.geometry.TrackGeometry, optional
        Track geometry to draw on; loaded from data/ when omitted (circuit case).
    n : int
        Number of modes drawn (at most ``modes.n_modes``).
    unrolled : bool, optional
        Force the unrolled view: V_i(S) over the arc length of the upper run (the test span is
        always drawn unrolled).

    Returns
    -------
    matplotlib.figure.Figure
        Each mode's deformed spans P(S) + a (U t + V n), a = DISPLAY_AMPLITUDE_M, with the
        frequency, kind and dominant span in the title.
    """
    n = max(1, min(int(n), modes.n_modes)) if modes.n_modes else 0
    if unrolled is None:
        unrolled = modes.case != "circuit"
    if not unrolled and geometry is None:
        geometry = _load_geometry()
    if geometry is None or len(geometry.span_start_points_m) != modes.chain.n_spans:
        unrolled = True
    fig = Figure(figsize=(9.0, 1.9 * max(n, 1) + 0.6), layout="constrained")
    if n == 0:
        ax = fig.add_subplot(1, 1, 1)
        ax.text(0.5, 0.5, f"no modes below {modes.fmax_hz:g} Hz", ha="center", va="center")
        ax.set_axis_off()
        return fig
    axes = fig.subplots(n, 1, squeeze=False)[:, 0]
    colours = ["C0", "C1", "C2", "C3", "C4"]
    for j, ax in enumerate(axes):
        if unrolled:
            offset = 0.0
            for i, s in enumerate(modes.sample_positions_m):
                colour = colours[i % len(colours)]
                ax.plot(offset + s, modes.sampled_v_m[i][:, j], color=colour, label=f"span {i + 1}")
                ax.plot(offset + s, modes.sampled_u_m[i][:, j], color=colour, ls=":", lw=0.8)
                ax.axvline(offset + s[-1], color="0.8", lw=0.6)
                offset += s[-1]
            ax.axhline(0.0, color="0.6", lw=0.6)
            ax.set_ylabel("V (solid), U (dotted)")
        else:
            _draw_geometry(ax, geometry)
            for i, s in enumerate(modes.sample_positions_m):
                a = np.asarray(geometry.span_start_points_m[i])
                b = np.asarray(geometry.span_end_points_m[i])
                t = np.asarray(geometry.span_tangents[i])
                nrm = np.asarray(geometry.span_normals[i])
                base = a + np.outer(s / s[-1], b - a)
                disp = DISPLAY_AMPLITUDE_M * (np.outer(modes.sampled_u_m[i][:, j], t)
                                              + np.outer(modes.sampled_v_m[i][:, j], nrm))
                pts = base + disp
                ax.plot(pts[:, 0], pts[:, 1], color=colours[i % len(colours)], lw=1.6)
            ax.set_aspect("equal")
            ax.set_ylabel("y, m")
        ax.set_title(f"mode {j + 1}: {modes.frequencies_hz[j]:.3f} Hz, {modes.kind[j]}, "
                     f"span {int(modes.dominant_span[j])}", fontsize=9)
    axes[-1].set_xlabel("arc length along the upper run S, m" if unrolled else "x (forward), m")
    if unrolled:
        axes[0].legend(fontsize=7, ncol=5, loc="upper right")
    fig.suptitle(f"continuum {modes.case} modes ({modes.stretching} stretching); "
                 + ("shapes normalised to a 1 m peak" if unrolled else
                    f"peak displacement drawn as {DISPLAY_AMPLITUDE_M:g} m"), fontsize=10)
    return fig
