"""The idler tensioner: the static iteration that sets the mean free-span tension to P0.

One iteration for the closed circuit's statics (:func:`multibody.circuit.solve_static`) and the
running track (:func:`multibody.running.build_running_track`).  The idler sits on a slide (the
track adjuster); its offset d along the slide direction is iterated by the secant method,
``d_{k+1} = d_k - (T(d_k) - P0) / s_k`` with s_k the secant slope dT/dd of the last two states
(first slope: a belt-length estimate of the caller), until the target tension T (a
length-weighted mean over the free spans) is within the relative tolerance of P0.  The slide
offers a finite travel; a tension that needs more cannot be reached (error).

The settings come from the model's data file (``data/circuit_multibody.toml``,
``data/running.toml``): ``tensioner_direction``, ``tensioner_travel_m``,
``tension_relative_tolerance``, ``tensioner_max_iterations`` and ``span_tension_spread``
(the largest relative departure of a span's static tension from P0 accepted as a tensioned
state; more is a spurious equilibrium).

Public API
----------
``Tensioner`` (``Tensioner.from_table(table)``), ``TensionerResult``,
``tension_to_target(tension_at, target_n, slope_n_per_m, tensioner, *, base_offset_m=0.0,
who="multibody") -> TensionerResult``, ``check_span_tensions(means_n, target_n, tensioner, who)``.

Units: SI (m, N, N/m).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from continuum.shared.errors import TrackvibError, check_int, check_positive

KEYS = ("tensioner_direction", "tensioner_travel_m", "tension_relative_tolerance", "tensioner_max_iterations",
        "span_tension_spread")


@dataclass(frozen=True)
class Tensioner:
    """Settings of the idler slide and of its static iteration.

    Parameters
    ----------
    direction : tuple of 2 float
        Unit vector of the slide (+ lengthens the loop).
    travel_m : float
        Largest |offset| from the geometric idler position, m.
    relative_tolerance : float
        Stop when |T - P0| <= relative_tolerance * P0.
    max_iterations : int
        Largest number of idler moves.
    span_tension_spread : float
        Largest relative departure of a span's static tension from P0 of a valid state.
    """

    direction: tuple
    travel_m: float
    relative_tolerance: float
    max_iterations: int
    span_tension_spread: float

    def __post_init__(self):
        d = np.asarray(self.direction, float)
        if d.shape != (2,) or not np.all(np.isfinite(d)) or np.hypot(*d) == 0:
            raise TrackvibError(f"tensioner_direction must be a non-zero 2-vector, got {self.direction!r}")
        object.__setattr__(self, "direction", tuple(float(v) for v in d / np.hypot(*d)))
        check_positive("tensioner_travel_m", self.travel_m, "m")
        check_positive("tension_relative_tolerance", self.relative_tolerance)
        check_int("tensioner_max_iterations", self.max_iterations, 1)
        check_positive("span_tension_spread", self.span_tension_spread)

    @classmethod
    def from_table(cls, table) -> "Tensioner":
        """The settings of a data table (:class:`continuum.shared.tables.Table`) holding :data:`KEYS`."""
        if not hasattr(table, "require"):  # a plain mapping
            from continuum.shared.tables import Table
            table = Table(dict(table), "(tensioner settings)", None)
        table.require(*KEYS)
        return cls(direction=tuple(table["tensioner_direction"]), travel_m=table.number("tensioner_travel_m"),
                   relative_tolerance=table.number("tension_relative_tolerance"),
                   max_iterations=table["tensioner_max_iterations"],
                   span_tension_spread=table.number("span_tension_spread"))


@dataclass(frozen=True)
class TensionerResult:
    """Outcome of :func:`tension_to_target`.

    Attributes
    ----------
    offset_m : float
        Final idler offset along the slide (relative to the start of the iteration), m.
    tension_n : float
        Target tension of the final state, N.
    slope_n_per_m : float
        Last secant slope dT/dd, N/m (the stiffness of the loop against the slide).
    iterations : int
        Idler moves made.
    """

    offset_m: float
    tension_n: float
    slope_n_per_m: float
    iterations: int


def tension_to_target(tension_at: Callable[[float], float], target_n: float, slope_n_per_m: float,
                      tensioner: Tensioner, *, base_offset_m: float = 0.0, who: str = "multibody") -> TensionerResult:
    """Secant iteration of the idler offset until ``tension_at(offset)`` equals ``target_n``.

    Parameters
    ----------
    tension_at : callable
        Sets the idler offset d (m, along the slide, relative to the start), solves the statics
        and returns the target tension T(d), N.  Called first with d = 0.
    target_n : float
        P0, N (> 0).
    slope_n_per_m : float
        First estimate of dT/dd, N/m.
    tensioner : Tensioner
    base_offset_m : float
        Offset of the start from the geometric idler position, m (counted in the travel).
    who : str
        Model name for the error messages.

    Raises
    ------
    TrackvibError
        When the offset would leave the travel or the iteration does not converge.
    """
    p0 = check_positive("static_tension_n (P0)", target_n, "N")
    tol = tensioner.relative_tolerance * p0
    x, t = 0.0, float(tension_at(0.0))
    slope = float(slope_n_per_m)
    steps = 0
    while abs(t - p0) > tol:
        if steps >= tensioner.max_iterations:
            raise TrackvibError(f"{who}: tensioner did not converge to P0 = {p0:g} N in {tensioner.max_iterations} "
                                f"iterations (mean span tension {t:.6g} N)")
        x_new = x + (p0 - t) / slope
        if abs(base_offset_m + x_new) > tensioner.travel_m:
            raise TrackvibError(f"{who}: tensioner cannot reach P0 = {p0:g} N: the idler would have to move "
                                f"{base_offset_m + x_new:+.4g} m along its slide (travel +-{tensioner.travel_m:g} m, "
                                "tensioner_travel_m)")
        t_new = float(tension_at(x_new))
        steps += 1
        if x_new != x and t_new != t and abs(t_new - p0) > tol:
            slope = (t_new - t) / (x_new - x)
        x, t = x_new, t_new
    return TensionerResult(offset_m=x, tension_n=t, slope_n_per_m=slope, iterations=steps)


def check_span_tensions(means_n, target_n: float, tensioner: Tensioner, who: str = "multibody") -> None:
    """Raise unless every span's static tension is finite and within the spread of P0 (a tensioned state)."""
    means = np.asarray(means_n, float)
    if not np.all(np.isfinite(means)) or np.any(np.abs(means / target_n - 1.0) > tensioner.span_tension_spread):
        raise TrackvibError(f"{who}: spurious static state (span tensions {np.round(means)} N, P0 = {target_n:g} N)")
