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
    p.add_argument("--model", required=True, choices=MODELS, help="which model to run")


def build_parser() -> argparse.ArgumentParser:
    """The ``trackvib`` parser; physical defaults from the canonical cases (``data/``)."""
    fig8 = cases.fig8()
    modes, damping = cases.continuum_modes(), cases.modal_damping_ratio()
    vmin_mph, vmax_mph = cases.fig9_speed_range_mph()
    parser = _Parser(prog="trackvib", description="Continuum vs multibody track vibration benchmark")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, required=True)

    p = sub.add_parser("modes", help="natural frequencies and modes")
    _model_arg(p)
    p.add_argument("--case", required=True, choices=("test-span", "circuit"))
    p.add_argument("--fmax", type=float, default=None, help="highest frequency, Hz (20 circuit / 150 test span)")
    p.add_argument("--stretching", choices=("quasi-static", "dynamic"), default="quasi-static",
                   help="continuum span stretching model")
    p.add_argument("--pitches", type=int, default=None, help="multibody: number of pitches")
    p.add_argument("--span-length", type=float, default=None, help="test span chord length, m")
    p.add_argument("--tension", type=float, default=None, help="static tension, N (test span; circuit: P0 of both models)")
    p.add_argument("--bending-stiffness", type=float, default=None, help="multibody bushing k_t, N m/rad")
    _corrections_arg(p)
    p.add_argument("--like", choices=("multibody",), default=None,
                   help="continuum circuit: the multibody circuit's static geometry, wrapped inertias and wheel "
                        "conditions (= --corrections geometry,wrap-inertia,boundary from the multibody statics)")
    _common(p, plot=True)

    p = sub.add_parser("frf", help="harmonic frequency response")
    _model_arg(p)
    p.add_argument("--case", choices=("circuit", "test-span"), default="circuit")
    p.add_argument("--input", choices=("front-roadwheel", "rear-roadwheel", "actuator"), default=None)
    p.add_argument("--direction", choices=("longitudinal", "transverse"), default="longitudinal")
    p.add_argument("--amplitude", type=float, default=fig8.amplitude_m, help="input amplitude, m")
    p.add_argument("--fmin", type=float, default=0.0, help="Hz")
    p.add_argument("--fmax", type=float, default=None, help="Hz (14 circuit / 140 test span)")
    p.add_argument("--points", type=int, default=cases.fig8_points())
    p.add_argument("--modes", type=int, default=modes, help="continuum: retained modes")
    p.add_argument("--damping", type=float, default=damping, help="modal damping ratio")
    _corrections_arg(p)
    p.add_argument("--speed-mph", type=float, default=None,
                   help="continuum --corrections transport: track speed relative to the hull, mph (default at rest)")
    _common(p, plot=True)

    p = sub.add_parser("polygonal", help="steady-state response to polygonal action vs speed")
    _model_arg(p)
    p.add_argument("--vmin-mph", type=float, default=vmin_mph)
    p.add_argument("--vmax-mph", type=float, default=vmax_mph)
    p.add_argument("--points", type=int, default=None,
                   help=f"{cases.fig9_points('continuum')} continuum / {cases.fig9_points('multibody')} multibody")
    p.add_argument("--modes", type=int, default=modes)
    p.add_argument("--damping", type=float, default=damping)
    p.add_argument("--workers", type=int, default=None, help="multibody: Dask workers (0 = serial in process)")
    p.add_argument("--scheduler", default=None, help="multibody: address of an existing Dask scheduler")
    _corrections_arg(p)
    _common(p, plot=True)

    p = sub.add_parser("bump", help=f"{cases.bump_duration_s():g} s bump-course response")
    _model_arg(p)
    p.add_argument("--duration", type=float, default=cases.bump_duration_s(), help="s")
    p.add_argument("--modes", type=int, default=modes)
    p.add_argument("--sample-rate", type=float, default=cases.bump_sample_rate_hz(), help="output sampling, Hz")
    p.add_argument("--ensemble", type=int, default=None, help="multibody: ensemble members (>= 3 usable)")
    p.add_argument("--workers", type=int, default=None, help="multibody: Dask workers (0 = serial in process)")
    p.add_argument("--scheduler", default=None, help="multibody: address of an existing Dask scheduler")
    _corrections_arg(p)
    _common(p, plot=True)

    p = sub.add_parser("export", help="N-mode continuum model as a state-space .npz")
    p.add_argument("--modes", type=int, default=modes)
    p.add_argument("--out", default="trackvib-statespace.npz")
    p.add_argument("--json", action="store_true")

    p = sub.add_parser("report", help="run the paper's cases through both models and write the report")
    p.add_argument("--out", default="trackvib-report")
    p.add_argument("--quick", action="store_true")
    p.add_argument("--ensemble", type=int, default=None, help="bump-course ensemble members (8; 4 quick)")
    p.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler")
    p.add_argument("--workers", type=int, default=None, help="local Dask workers (0 = serial in process)")
    p.add_argument("--json", action="store_true")

    p = sub.add_parser("bench", help="benchmark suite")
    p.add_argument("--quick", action="store_true")
    p.add_argument("--json", action="store_true")

    from comparisons.commands import check
    check.add_parser(sub)
    return parser


def _corrections_arg(p):
    p.add_argument("--corrections", default=None, metavar="A,B,...",
                   help="continuum: comma-separated corrections of issue 16 (geometry, wrap-inertia, boundary, dynamic-stretching, roller-sites, transport, bending, measured-input); default none = the paper")


def _common(p, plot=False):
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    if plot:
        p.add_argument("--plot", default=None, metavar="FILE.png", help="write a figure")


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
    for flag, attr in (("--corrections", "corrections"), ("--speed-mph", "speed_mph"), ("--like", "like")):
        if getattr(args, attr, None) is not None and getattr(args, "model", None) != "continuum":
            raise TrackvibError(f"{flag} applies to --model continuum only (the multibody is the reference)")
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
