"""The ``trackvib`` command line (contract: shared/notes/cli.md).

Thin by design: parse, dispatch to ``comparisons.commands.<command>_<model>.run(args)``, print
JSON or a table, write plots atomically.  Physical defaults (3.05 cm, 5 % damping, 8 modes,
0.2-7 mph, 90 s, 200 Hz) come from the canonical cases of :mod:`comparisons.cases` (``data/``).  User errors (:class:`continuum.shared.errors.TrackvibError`)
become ``trackvib: error: <message>`` on stderr with exit status 2 and no traceback.
"""
from __future__ import annotations

import argparse
import importlib
import json
import math
import sys

from comparisons import cases
from continuum.shared.errors import TrackvibError
from continuum.shared.metrics import json_clean

MODELS = ("continuum", "multibody")


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line and exit 2 (no usage dump)."""

    def error(self, message):
        sys.stderr.write(f"trackvib: error: {message}\n")
        raise SystemExit(2)


def _model_arg(p):
    p.add_argument("--model", required=True, choices=MODELS,
                   help="which model: continuum (the paper's) or multibody (exudyn reference); required")


def build_parser() -> argparse.ArgumentParser:
    """The ``trackvib`` parser; physical defaults from the canonical cases (``data/``)."""
    fig8 = cases.fig8()
    modes, damping = cases.continuum_modes(), cases.modal_damping_ratio()
    vmin_mph, vmax_mph = cases.fig9_speed_range_mph()
    parser = _Parser(prog="trackvib", description="Continuum vs multibody track vibration benchmark. "
                     "Units: SI (m, N, Hz, s, rad) except speeds in mph.")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, required=True)

    p = sub.add_parser("modes", help="natural frequencies and modes",
                       description="Natural frequencies (and mode shapes with --json / --plot) of the test span or "
                                   "the track circuit.")
    _model_arg(p)
    p.add_argument("--case", required=True, choices=("test-span", "circuit"),
                   help="test-span (the paper's 7-pitch rig) or circuit (the closed track); required")
    p.add_argument("--fmax", type=float, default=None, metavar="HZ",
                   help="highest frequency listed, Hz (default 20 for the circuit, 150 for the test span)")
    p.add_argument("--stretching", choices=("quasi-static", "dynamic"), default="quasi-static",
                   help="continuum only: quasi-static = the paper's model; dynamic keeps the longitudinal inertia "
                        "(default quasi-static)")
    p.add_argument("--pitches", type=int, default=None, metavar="N",
                   help="multibody only: number of pitches, a count (default from data/: 7 test span, circuit layout)")
    p.add_argument("--span-length", type=float, default=None, metavar="M",
                   help="test span chord length, m (default: the inferred length of data/test_span.toml)")
    p.add_argument("--tension", type=float, default=None, metavar="N_FORCE",
                   help="static tension, N (test span; circuit: P0 of both models) (default from data/)")
    p.add_argument("--bending-stiffness", type=float, default=None, metavar="NM_PER_RAD",
                   help="multibody bushing bending stiffness k_t, N m/rad (default from data/bushing.toml)")
    _corrections_arg(p)
    p.add_argument("--like", choices=("multibody",), default=None,
                   help="continuum circuit: the multibody circuit's static geometry, wrapped inertias and wheel "
                        "conditions (= --corrections geometry,wrap-inertia,boundary from the multibody statics); "
                        "default: the paper's circuit")
    _common(p, plot=True)

    p = sub.add_parser("frf", help="harmonic frequency response",
                       description="Steady harmonic response (amplitudes) to roadwheel or actuator motion.")
    _model_arg(p)
    p.add_argument("--case", choices=("circuit", "test-span"), default="circuit",
                   help="circuit or test-span (default circuit)")
    p.add_argument("--input", choices=("front-roadwheel", "rear-roadwheel", "actuator"), default=None,
                   help="driven point (default front-roadwheel for the circuit, actuator for the test span)")
    p.add_argument("--direction", choices=("longitudinal", "transverse"), default="longitudinal",
                   help="input direction relative to the span-1 tangent (default longitudinal)")
    p.add_argument("--amplitude", type=float, default=fig8.amplitude_m, metavar="M",
                   help=f"input amplitude, m (default {fig8.amplitude_m:g}, the paper's Fig 8)")
    p.add_argument("--fmin", type=float, default=0.0, metavar="HZ", help="lowest frequency, Hz (default 0)")
    p.add_argument("--fmax", type=float, default=None, metavar="HZ",
                   help="highest frequency, Hz (default 14 circuit / 140 test span)")
    p.add_argument("--points", type=int, default=cases.fig8_points(), metavar="N",
                   help=f"number of frequencies (default {cases.fig8_points()})")
    p.add_argument("--modes", type=int, default=modes, metavar="N",
                   help=f"continuum: retained modes (default {modes})")
    p.add_argument("--damping", type=float, default=damping, metavar="ZETA",
                   help=f"modal damping ratio of both models, fraction (default {damping:g})")
    _corrections_arg(p)
    _sprocket_arg(p)
    p.add_argument("--speed-mph", type=float, default=None, metavar="V",
                   help="continuum --corrections transport: track speed relative to the hull, mph (default at rest)")
    _common(p, plot=True)

    p = sub.add_parser("polygonal", help="steady-state response to polygonal action vs speed",
                       description="Steady mid-span amplitude under polygonal action over a range of vehicle speeds.")
    _model_arg(p)
    p.add_argument("--vmin-mph", type=float, default=vmin_mph, metavar="V",
                   help=f"lowest vehicle speed, mph (default {vmin_mph:g})")
    p.add_argument("--vmax-mph", type=float, default=vmax_mph, metavar="V",
                   help=f"highest vehicle speed, mph (default {vmax_mph:g})")
    p.add_argument("--points", type=int, default=None, metavar="N",
                   help=f"number of speeds (default {cases.fig9_points('continuum')} continuum / "
                        f"{cases.fig9_points('multibody')} multibody)")
    p.add_argument("--modes", type=int, default=modes, metavar="N", help=f"continuum: retained modes (default {modes})")
    p.add_argument("--damping", type=float, default=damping, metavar="ZETA",
                   help=f"modal damping ratio, fraction (default {damping:g})")
    _execution_args(p)
    _corrections_arg(p)
    _sprocket_arg(p)
    _common(p, plot=True)

    p = sub.add_parser("bump", help=f"{cases.bump_duration_s():g} s bump-course response",
                       description="Response to the bump course (roadarm histories of trackvib's vehicle model).")
    _model_arg(p)
    p.add_argument("--duration", type=float, default=cases.bump_duration_s(), metavar="S",
                   help=f"course duration, s (default {cases.bump_duration_s():g})")
    p.add_argument("--modes", type=int, default=modes, metavar="N", help=f"continuum: retained modes (default {modes})")
    p.add_argument("--sample-rate", type=float, default=cases.bump_sample_rate_hz(), metavar="HZ",
                   help=f"output sampling, Hz (default {cases.bump_sample_rate_hz():g})")
    p.add_argument("--ensemble", type=int, default=None, metavar="N",
                   help="multibody: ensemble members, a count with >= 3 usable (default: none, one deterministic run)")
    _execution_args(p)
    _corrections_arg(p)
    _sprocket_arg(p)
    _common(p, plot=True)

    p = sub.add_parser("export", help="N-mode continuum model as a state-space .npz",
                       description="Write the N-mode continuum model as a state-space system (A, B, C, D).")
    p.add_argument("--modes", type=int, default=modes, metavar="N", help=f"retained modes (default {modes})")
    p.add_argument("--out", default="trackvib-statespace.npz", metavar="FILE.npz",
                   help="output file (default trackvib-statespace.npz)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout (default: a table)")

    p = sub.add_parser("report", help="run the paper's cases through both models and write the report",
                       description="Run every study and write index.html, report.md, results.json, figures/ and "
                                   "tables/ into DIR atomically; prints the path of index.html last.")
    p.add_argument("--out", default="trackvib-report", metavar="DIR",
                   help="report folder, replaced as a whole (default trackvib-report in the current folder)")
    p.add_argument("--quick", action="store_true",
                   help="shortened runs: coarser grids, a 20 s continuum bump course, the multibody bump ensemble "
                        "over the first 2.0 s of the course after its 4.5 s lead-in (4 members), no multibody Fig 9 "
                        "speed sweep; ~2 min on 2 idle cores instead of 40-80 min with 2 Dask workers "
                        "(default: the full report)")
    p.add_argument("--ensemble", type=int, default=None, metavar="N",
                   help="bump-course ensemble members of the multibody running track, a count >= 3 (default 8; 4 with "
                        "--quick)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="address of an existing Dask scheduler, e.g. tcp://host:8786 (default: none, local)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="local Dask worker processes, 0 = serial in this process (default: one per CPU when dask is "
                        "installed, else serial)")
    p.add_argument("--json", action="store_true", help="print one JSON summary on stdout, no progress bar "
                   "(default: a short text summary)")

    p = sub.add_parser("bench", help="benchmark suite", description="Time the benchmark suite.")
    p.add_argument("--quick", action="store_true", help="the short suite (default: the full suite)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout (default: a table)")

    from comparisons.commands import check
    check.add_parser(sub)
    return parser


def _execution_args(p):
    """``--workers`` / ``--scheduler``: where the multibody running-track cases run."""
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="multibody: Dask workers, 0 = serial in this process (default: one per CPU when dask is "
                        "installed, else serial)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="multibody: address of an existing Dask scheduler (default: none, local)")


def _sprocket_arg(p):
    p.add_argument("--sprocket", choices=("free", "driven"), default=None,
                   help="continuum: sprocket condition, free (its inertia, the paper) or driven (rotation held, as the "
                        "running multibody track's prescribed-speed sprocket); default free, or the realised circuit's "
                        "under --corrections boundary (driven for polygonal/bump)")


def _corrections_arg(p):
    p.add_argument("--corrections", default=None, metavar="A,B,...",
                   help="continuum: comma-separated corrections of issue 16 (geometry, wrap-inertia, boundary, dynamic-stretching, roller-sites, transport, bending, measured-input); default none = the paper")


def _common(p, plot=False):
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout (default: a table)")
    if plot:
        p.add_argument("--plot", default=None, metavar="FILE.png", help="write a figure to FILE.png (default: none)")


def _command_module(args):
    """``comparisons.commands.<command>[_<model>]`` (every command exists for both models)."""
    name = args.command if not hasattr(args, "model") else f"{args.command}_{args.model}"
    return importlib.import_module(f"comparisons.commands.{name}")


def format_table(result: dict) -> str:
    """A readable rendering of a command's result: scalars first, then aligned columns."""
    lines, columns = [], {}
    for key, val in result.items():
        if isinstance(val, dict) and all(isinstance(v, list) for v in val.values()):
            for k, v in val.items():
                columns[f"{key}[{k}]"] = v
        elif isinstance(val, list) and val and not isinstance(val[0], (list, dict)):
            columns[key] = val
        else:
            lines.append(f"{key}: {_fmt(val)}")
    groups = {}
    for k, v in columns.items():
        groups.setdefault(len(v), []).append(k)
    for n, keys in groups.items():
        widths = [max(len(k), 12) for k in keys]
        lines.append("  ".join(k.rjust(w) for k, w in zip(keys, widths)))
        for i in range(n):
            lines.append("  ".join(_fmt(columns[k][i]).rjust(w) for k, w in zip(keys, widths)))
    return "\n".join(lines)


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}" if math.isfinite(v) else str(v)
    if isinstance(v, dict):
        return ", ".join(f"{k}={_fmt(x)}" for k, x in v.items())
    return str(v)


def run(argv=None) -> int:
    args = build_parser().parse_args(argv)
    for flag, attr in (("--corrections", "corrections"), ("--speed-mph", "speed_mph"), ("--like", "like"),
                       ("--sprocket", "sprocket")):
        if getattr(args, attr, None) is not None and getattr(args, "model", None) != "continuum":
            raise TrackvibError(f"{flag} applies to --model continuum only (the multibody is the reference; its "
                                f"sprocket is free in the circuit, driven in the running track)")
    module = _command_module(args)
    result = module.run(args)
    plot_path = getattr(args, "plot", None)
    if plot_path:
        if not hasattr(module, "plot"):
            raise TrackvibError(f"--plot is not available for {args.command} --model {args.model}")
        from comparisons.output import save_figure
        save_figure(module.plot(result, args), plot_path)
    if args.json:
        sys.stdout.write(json.dumps(json_clean(result), allow_nan=False) + "\n")
    else:
        text = module.table(result) if hasattr(module, "table") else format_table(result)
        sys.stdout.write(text + "\n")
    return module.exit_code(result) if hasattr(module, "exit_code") else 0


def main(argv=None) -> None:
    from continuum.shared.sweep import apply_thread_policy
    apply_thread_policy()       # one BLAS thread, set before numpy loads (continuum.shared.sweep)
    try:
        code = run(argv)
    except TrackvibError as exc:
        sys.stderr.write(f"trackvib: error: {exc}\n")
        code = 2
    except KeyboardInterrupt:
        sys.stderr.write("trackvib: interrupted\n")
        code = 130
    raise SystemExit(code)


if __name__ == "__main__":
    main()
