"""The N-mode continuum model as a state-space system (reduced-order model export, paper sec 4.3).

From the modal equations of :mod:`continuum.modal`,
``b'' + 2 zeta w b' + w^2 b = -G q'' - P q`` and ``y = C_s q + C_m b``, the boundary
accelerations are removed by the change of state ``x1 = b + G q``, ``x2 = x1' - 2 zeta w G q``:

    x1' = x2 + 2 zeta w G q
    x2' = -w^2 x1 - 2 zeta w x2 + (w^2 G - P - 4 zeta^2 w^2 G) q
    y   = C_m x1 + (C_s - C_m G) q

so the inputs are the six boundary *displacements* (and, through
:func:`continuum.inputs.roadarm_input_matrix`, the roadarm angles) -- what a vehicle model
provides -- and the model is proper (feed-through D, no input derivatives).  States are ordered
``[x1_1, x2_1, x1_2, x2_2, ...]`` (mode by mode).
"""
from __future__ import annotations

import numpy as np
import scipy.signal

from .modal import ModalForcedModel


def state_space_matrices(model: ModalForcedModel):
    """``(A, B, C, D)`` of the N-mode model: shapes (2N, 2N), (2N, n_inputs), (n_outputs, 2N),
    (n_outputs, n_inputs) (6 inputs and 10 outputs for the paper's circuit)."""
    w = model.frequencies_rad_s
    z = model.damping_ratio
    g = model.inertia_participation
    p = model.stiffness_participation
    n = len(w)
    a = np.zeros((2 * n, 2 * n))
    b = np.zeros((2 * n, g.shape[1]))
    c = np.zeros((model.modal_output.shape[0], 2 * n))
    for j in range(n):
        i = 2 * j
        a[i, i + 1] = 1.0
        a[i + 1, i] = -w[j] ** 2
        a[i + 1, i + 1] = -2 * z * w[j]
        b[i] = 2 * z * w[j] * g[j]
        b[i + 1] = w[j] ** 2 * g[j] - p[j] - 4 * z**2 * w[j] ** 2 * g[j]
        c[:, i] = model.modal_output[:, j]
    d = model.static_output - model.modal_output @ g
    return a, b, c, d


def to_state_space(model: ModalForcedModel) -> scipy.signal.StateSpace:
    """The model as :class:`scipy.signal.StateSpace` (continuous time, SI units).

    Input and output names are attached as attributes ``input_names``/``output_names``.
    """
    sys = scipy.signal.StateSpace(*state_space_matrices(model))
    sys.input_names = tuple(model.input_names)
    sys.output_names = tuple(model.output_names)
    return sys


def npz_arrays(model: ModalForcedModel, extra: dict | None = None) -> dict:
    """The arrays of the ``.npz`` export.

    ``A``, ``B``, ``C``, ``D``, ``input_names``, ``output_names``, ``frequencies_hz``,
    ``damping_ratio``, ``D_acceleration`` (the second mode-acceleration term: add
    ``D_acceleration @ q''`` to ``y`` when the input accelerations are known; zeros if the model
    has none), plus any ``extra`` arrays (e.g. ``roadarm_input_matrix``).
    """
    a, b, c, d = state_space_matrices(model)
    arrays = dict(A=a, B=b, C=c, D=d, input_names=np.array(model.input_names),
                  output_names=np.array(model.output_names),
                  frequencies_hz=model.frequencies_rad_s / (2 * np.pi),
                  damping_ratio=np.array(model.damping_ratio),
                  D_acceleration=(model.acceleration_output if model.acceleration_output is not None
                                  else np.zeros_like(d)))
    for k, v in (extra or {}).items():
        arrays[k] = np.asarray(v)
    return arrays


def save_npz(model: ModalForcedModel, file, extra: dict | None = None) -> None:
    """Write :func:`npz_arrays` to ``file`` (a path or binary file object).

    Not atomic by itself: the CLI (``trackvib export``) writes through
    :func:`comparisons.output.atomic_path`.
    """
    np.savez(file, **npz_arrays(model, extra))


def load_npz(path) -> scipy.signal.StateSpace:
    """Read an exported model back as a named :class:`scipy.signal.StateSpace`."""
    with np.load(path, allow_pickle=False) as f:
        sys = scipy.signal.StateSpace(f["A"], f["B"], f["C"], f["D"])
        sys.input_names = tuple(str(x) for x in f["input_names"])
        sys.output_names = tuple(str(x) for x in f["output_names"])
    return sys


def frequency_response_from_matrices(a, b, c, d, frequency_hz) -> np.ndarray:
    """``H[f] = C (i w I - A)^-1 B + D`` for each frequency: shape (F, n_out, n_in)."""
    w = 2 * np.pi * np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    eye = np.eye(a.shape[0])
    sol = np.linalg.solve(1j * w[:, None, None] * eye[None] - a[None], np.broadcast_to(b, (len(w),) + b.shape))
    return np.einsum("os,fsi->foi", c, sol) + d[None]
