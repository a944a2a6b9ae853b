"""Massless (spring-only) track baseline and its bandwidth against the continuum (paper sec 4.2, 5).

A massless track -- the model class of the vehicle codes the paper cites (quasi-static track
stretching [1-5], the track super-element [4]) -- responds to the boundary motions of eqs
(17)-(22) with its *static* configuration at every instant: here the exact static solution of
the same sagged circuit, :func:`continuum.lifting.static_lifting` (uniform dynamic strain, span
parabolas), with the wheels massless too.  Its frequency response is flat; the continuum's
departs from it as the first track modes are approached.  The *bandwidth* of the massless
model for an output is the lowest frequency at which its complex relative error against the
continuum response exceeds a tolerance (default 10 %); the paper estimates it "less than 3 Hz".
"""
from __future__ import annotations

import numpy as np

from .inputs import default_amplitude, harmonic_input_index
from .lifting import static_lifting
from .responses import HarmonicResponse, split_outputs
from .shared.errors import TrackvibError, check_range
from .shared.layout import LAYOUT


def massless_frequency_response(params, frequency_hz) -> np.ndarray:
    """FRF ``H[f, output, input]`` of the massless track (frequency independent), outputs and
    inputs as :class:`continuum.modal.ModalForcedModel`."""
    f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    lift = static_lifting(params)
    h = np.vstack([lift.midspan_transverse().T, params.track.ea_n * lift.strain.T]).astype(complex)
    return np.broadcast_to(h, (len(f),) + h.shape).copy()


def massless_harmonic_response(params, frequency_hz, input: str = "front-roadwheel",
                               direction: str = "longitudinal", amplitude_m: float | None = None) -> HarmonicResponse:
    """Harmonic roadwheel input through the massless track."""
    b = harmonic_input_index(input, direction)
    amp = default_amplitude(amplitude_m)
    h = massless_frequency_response(params, frequency_hz)[:, :, b] * amp
    v_mid, tension = split_outputs(h)
    return HarmonicResponse(np.atleast_1d(np.asarray(frequency_hz, float)), v_mid, tension,
                            method="massless", modes=0, input=input, direction=direction, amplitude_m=amp)


def first_exceedance_hz(frequency_hz, error, tolerance: float) -> float:
    """Lowest frequency where ``error`` crosses ``tolerance`` (linear interpolation on the grid);
    ``inf`` if it never does on the grid."""
    f = np.asarray(frequency_hz, float)
    e = np.asarray(error, float)
    above = np.nonzero(e > tolerance)[0]
    if len(above) == 0:
        return float("inf")
    k = above[0]
    if k == 0:
        return float(f[0])
    f0, f1, e0, e1 = f[k - 1], f[k], e[k - 1], e[k]
    return float(f0 + (tolerance - e0) * (f1 - f0) / (e1 - e0))


def massless_bandwidth(massless: HarmonicResponse, continuum: HarmonicResponse, tolerance: float = 0.10):
    """Bandwidth of the massless model per span and output.

    Parameters
    ----------
    massless, continuum : HarmonicResponse
        Same input and frequency grid (ascending).
    tolerance : float
        Relative error ``|H_massless - H_continuum| / |H_continuum|`` allowed, in (0, 1).

    Returns
    -------
    pandas.DataFrame
        Columns ``span``, ``midspan_transverse_bandwidth_hz``, ``dynamic_tension_bandwidth_hz``
        (``inf``: within tolerance over the whole grid).
    """
    import pandas as pd

    tol = check_range("tolerance", tolerance, 0.0, 1.0, low_open=True)
    if not np.array_equal(massless.frequency_hz, continuum.frequency_hz):
        raise TrackvibError("massless and continuum responses must share one frequency grid")
    f = continuum.frequency_hz
    rows = []
    with np.errstate(divide="ignore", invalid="ignore"):
        for i, span in enumerate(LAYOUT.spans):
            ev = np.abs(massless.midspan_transverse_m[:, i] - continuum.midspan_transverse_m[:, i]) / \
                np.abs(continuum.midspan_transverse_m[:, i])
            et = np.abs(massless.dynamic_tension_n[:, i] - continuum.dynamic_tension_n[:, i]) / \
                np.abs(continuum.dynamic_tension_n[:, i])
            rows.append({"span": span,
                         "midspan_transverse_bandwidth_hz": first_exceedance_hz(f, np.nan_to_num(ev, nan=np.inf), tol),
                         "dynamic_tension_bandwidth_hz": first_exceedance_hz(f, np.nan_to_num(et, nan=np.inf), tol)})
    return pd.DataFrame(rows)
