"""``trackvib polygonal --model multibody``: steady polygonal-action response of the running track.

The multibody running track of :mod:`multibody.running` (pitches seating on the wheels; the
polygonal excitation emerges from the polygon geometry) is run to steady state at each speed:
sprocket ramp, running tensioner, decay, then a window of whole pitch periods.  One exudyn run per
speed through :func:`continuum.shared.sweep.run_cases` (``--workers N`` Dask workers, 0 = serial in
this process, ``--scheduler ADDRESS`` an existing cluster; default one worker per core when Dask is
installed; a tqdm bar on stderr; bit-identical numbers for every choice).  ``--damping`` is the ratio matched on each span's fundamental (passed to the model) (per-span transverse
Rayleigh damping, see the module docstring of :mod:`multibody.running`); ``--modes`` is not used
(the time simulation keeps all dynamics).  The reported amplitude is that of the pitch-passing
harmonic Omega = 2 pi V / L at the fixed mid-span stations (``midspan_half_peak_to_peak_m``: the
half peak-to-peak, which includes the higher harmonics).
"""
from __future__ import annotations

import numpy as np

from continuum.shared.errors import TrackvibError, check_int, check_range
from continuum.shared.params import MPH

DEFAULT_POINTS = 14
SPANS = ("1", "2", "3", "4", "5")


def _speeds(args) -> np.ndarray:
    points = DEFAULT_POINTS if args.points is None else check_int("--points", args.points, 1, 200)
    vmin, vmax = args.vmin_mph, args.vmax_mph
    if not (np.isfinite(vmin) and vmin > 0):
        raise TrackvibError(f"--vmin-mph must be > 0 mph for the running track (a finite speed), got {vmin!r}")
    if not (np.isfinite(vmax) and vmin <= vmax <= 30.0):
        raise TrackvibError(f"--vmax-mph must lie in [--vmin-mph, 30] mph, got {vmax!r}")
    if points == 1 or vmin == vmax:
        return np.array([float(vmin)] * (1 if vmin == vmax else points))
    return np.linspace(vmin, vmax, points)


def sweeper_from_args(args, default_workers=None):
    """The :class:`~continuum.shared.sweep.Sweeper` of ``--workers N`` (0 = serial in this process)
    and ``--scheduler ADDRESS`` (bad values: one-line error, exit 2); ``default_workers`` when
    neither is given (None: one local worker per core)."""
    from continuum.shared.sweep import Sweeper
    workers = getattr(args, "workers", None)
    if workers is not None:
        workers = check_int("--workers", workers, 0)
    elif getattr(args, "scheduler", None) is None:
        workers = default_workers
    return Sweeper.default(scheduler=getattr(args, "scheduler", None), workers=workers, progress=not args.json)


def run(args) -> dict:
    from comparisons.studies.running import polygonal_sweep
    from continuum.shared.sweep import thread_policy
    from multibody import running

    speeds = _speeds(args)
    damping = check_range("--damping", args.damping, 0.0, 0.5)
    if damping >= 0.5:
        raise TrackvibError(f"--damping must lie in [0, 0.5), got {args.damping!r}")
    params = running.load_running_parameters()
    with sweeper_from_args(args) as sweeper:
        df = polygonal_sweep(speeds, sweeper, damping_ratio=float(damping))
        policy = thread_policy(sweeper)
    out = {
        "model": "multibody",
        "damping": float(damping),
        "time_step_s": [float(running.production_time_step_s(params, v * MPH)) for v in df["speed_mph"]],
        "speed_mph": [float(v) for v in df["speed_mph"]],
        "pitch_passing_hz": [float(v) for v in df["pitch_passing_hz"]],
        "midspan_transverse_amplitude_m": {s: [float(v) for v in df[f"amplitude_span{s}_m"]] for s in SPANS},
        "midspan_half_peak_to_peak_m": {s: [float(v) for v in df[f"half_ptp_span{s}_m"]] for s in SPANS},
        "mean_span_tension_n": [float(v) for v in df["mean_span_tension_n"]],
        "threads": policy,
    }
    return out


def table(result) -> str:
    lines = [f"multibody running track, polygonal action (damping {result['damping']:g} on each span's "
             f"fundamental, dt {'/'.join(f'{h:g}' for h in sorted(set(result['time_step_s']), reverse=True))} s)",
             "speed_mph  f_pp_hz   " + "  ".join(f"span{s}_m" for s in SPANS)]
    for k, v in enumerate(result["speed_mph"]):
        amps = "  ".join(f"{result['midspan_transverse_amplitude_m'][s][k]:8.4g}" for s in SPANS)
        lines.append(f"{v:9.3f}  {result['pitch_passing_hz'][k]:7.3f}   {amps}")
    return "\n".join(lines)


def plot(result, args):
    """One panel per span: multibody (pitch-passing harmonic and half peak-to-peak) and, when it
    is available, the continuum model at the same damping."""
    from matplotlib.figure import Figure

    v = np.array(result["speed_mph"])
    cont = None
    try:
        from continuum import forcing
        from continuum.shared import params
        vc = np.linspace(max(0.05, v.min()), v.max(), 281)
        r = forcing.polygonal_response(params.load_circuit(), vc * params.MPH, 8, result["damping"])
        cont = (vc, np.abs(r.midspan_transverse_m))
    except Exception:  # the continuum curve is an optional overlay
        cont = None
    fig = Figure(figsize=(8, 10), constrained_layout=True)
    axes = fig.subplots(5, 1, sharex=True)
    for i, s in enumerate(SPANS):
        ax = axes[i]
        ax.plot(v, np.array(result["midspan_transverse_amplitude_m"][s]) * 100, "o-", label="multibody (Omega harmonic)")
        ax.plot(v, np.array(result["midspan_half_peak_to_peak_m"][s]) * 100, "s--", ms=3, lw=0.8,
                label="multibody (half peak-to-peak)")
        if cont is not None:
            ax.plot(cont[0], cont[1][:, i] * 100, "k-", lw=0.8, label="continuum (8 modes)")
        ax.set_ylabel(f"span {s} (cm)")
        if i == 0:
            ax.legend(fontsize=7)
            ax.set_title("polygonal action: steady mid-span amplitude (cf. Fig 9)")
    axes[-1].set_xlabel("vehicle speed (mph)")
    return fig
