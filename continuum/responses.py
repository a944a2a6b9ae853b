"""Result records of the continuum forced response: harmonic (Fig 8), polygonal (Fig 9), roadarm (Fig 11).

Plain frozen dataclasses, shared by every solver of the forced circuit -- the modal expansion
(:mod:`continuum.forcing`), the direct boundary-value solve (:mod:`continuum.direct`) and the
massless baseline (:mod:`continuum.massless`) -- so that their results compare column by column.
Paper sections: 4.4.1 (harmonic roadwheel input, Fig 8), 4.4.2 (polygonal action, Fig 9),
4.4.3 (roadarm motion over obstacles, Fig 11).  Per-span arrays have one column (or row) per span
of the loop layout (:data:`continuum.shared.layout.LAYOUT`), span 1 first.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .shared.layout import LAYOUT


@dataclass(frozen=True)
class HarmonicResponse:
    """Steady-state response to one harmonic input (complex amplitudes, ``x(t) = Re(X e^{iwt})``).

    Attributes
    ----------
    frequency_hz : ndarray (F,)
    midspan_transverse_m : complex ndarray (F, n_spans)
        Mid-span transverse displacement of every span, m.
    dynamic_tension_n : complex ndarray (F, n_spans)
        Dynamic tension ``EA eps`` of every span, N.
    method : str
        ``"modal"``, ``"direct"`` or ``"massless"``.
    modes : int or None
        Retained modes (modal method).
    input, direction : str
    amplitude_m : float
    """

    frequency_hz: np.ndarray
    midspan_transverse_m: np.ndarray
    dynamic_tension_n: np.ndarray
    method: str
    modes: int | None
    input: str
    direction: str
    amplitude_m: float

    def to_frame(self):
        """Amplitudes as a DataFrame: ``frequency_hz``, ``midspan_transverse_amplitude_m_span<i>``,
        ``dynamic_tension_amplitude_n_span<i>``."""
        import pandas as pd
        cols = {"frequency_hz": self.frequency_hz}
        for i, span in enumerate(LAYOUT.spans):
            cols[f"midspan_transverse_amplitude_m_span{span}"] = np.abs(self.midspan_transverse_m[:, i])
        for i, span in enumerate(LAYOUT.spans):
            cols[f"dynamic_tension_amplitude_n_span{span}"] = np.abs(self.dynamic_tension_n[:, i])
        return pd.DataFrame(cols)


def split_outputs(y: np.ndarray, axis: int = -1) -> tuple:
    """``(mid-span V, dynamic tension)`` of an output array whose ``axis`` (``-1`` or ``0``) runs over
    the outputs of :func:`continuum.inputs.output_names` (V of every span, then every tension)."""
    n = LAYOUT.n_spans
    if axis == 0:
        return y[:n], y[n:]
    return y[..., :n], y[..., n:]


@dataclass(frozen=True)
class PolygonalResponse:
    """Steady-state response to polygonal action versus vehicle speed (paper sec 4.4.2, Fig 9).

    Attributes
    ----------
    speed_m_s, frequency_hz : ndarray (V,)
        Vehicle speed and pitch-passing frequency ``V / L_pitch``.
    midspan_transverse_m : complex ndarray (V, n_spans)
        Nominal pitch.
    band_min_m, band_max_m : ndarray (V, n_spans)
        Envelope of the mid-span amplitude over pitch lengths ``(1 +- band) L_pitch`` (phases,
        amplitudes (A11) and Omega (23) all recomputed), m.
    pitch_length_m, pitch_band_fraction : float
    modes : int
    """

    speed_m_s: np.ndarray
    frequency_hz: np.ndarray
    midspan_transverse_m: np.ndarray
    band_min_m: np.ndarray
    band_max_m: np.ndarray
    pitch_length_m: float
    pitch_band_fraction: float
    modes: int


@dataclass(frozen=True)
class RoadarmResponse:
    """Time response to roadarm motion with polygonal action superposed (paper sec 4.4.3, Fig 11).

    Attributes
    ----------
    time_s : ndarray (T,)
    alpha_front_rad, alpha_rear_rad : ndarray (T,)
    midspan_transverse_m, dynamic_tension_n : ndarray (n_spans, T)
    speed_m_s : float or None
        Vehicle speed of the superposed polygonal action (None: roadarm motion only).
    polygonal_frequency_hz : float or None
    modes : int
    """

    time_s: np.ndarray
    alpha_front_rad: np.ndarray
    alpha_rear_rad: np.ndarray
    midspan_transverse_m: np.ndarray
    dynamic_tension_n: np.ndarray
    speed_m_s: float | None
    polygonal_frequency_hz: float | None
    modes: int
