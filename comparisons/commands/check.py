"""``trackvib check [--set NAME ...] [--reference-dir DIR] [--json]``: the frozen-reference check.

Recomputes the canonical cases of :mod:`comparisons.reference` (all sets, or those named by
``--set``) and compares them with the stored files (``data/reference/*.json``, or ``DIR``, or
``$TRACKVIB_REFERENCE_DIR``) within the tolerance stated per key.  Exit status 0 when every set
passes, 1 on a drift (each drift names the set, the quantity, its new value, the reference and the
tolerance), 2 on a user error (unknown set, missing reference file).

JSON: ``passed`` (bool), ``reference_dir``, ``sets`` = {name: {``passed``, ``description``,
``keys`` (number of checked quantities), ``differences`` (list of {``key``, ``index``, ``value``,
``reference``, ``rtol``, ``atol``, ``compare``, ``metric``, ``message``})}}.
"""
from __future__ import annotations

import json

from continuum.shared.errors import TrackvibError


def add_parser(sub) -> None:
    """Register ``check`` on the ``trackvib`` sub-command parser."""
    from comparisons.reference import REFERENCE_DIR_ENV, SETS

    p = sub.add_parser("check", help="recompute the canonical cases and compare them with the frozen references "
                                     "(exit 1 on a drift)")
    p.add_argument("--set", action="append", dest="sets", metavar="NAME", default=None,
                   help=f"check only this reference set (repeatable; default all): {', '.join(SETS)}")
    p.add_argument("--reference-dir", default=None, metavar="DIR",
                   help=f"folder of the reference files (default ${REFERENCE_DIR_ENV} if set, else data/reference)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout (default: a table)")


def run(args) -> dict:
    import os

    from comparisons import reference

    names = list(dict.fromkeys(args.sets)) if args.sets else list(reference.SETS)
    for n in names:
        if n not in reference.SETS:
            raise TrackvibError(f"--set: unknown reference set {n!r}; valid: {', '.join(reference.SETS)}")
    old = os.environ.get(reference.REFERENCE_DIR_ENV)
    if args.reference_dir is not None:
        if not os.path.isdir(args.reference_dir):
            raise TrackvibError(f"--reference-dir: {args.reference_dir!r} is not a folder")
        os.environ[reference.REFERENCE_DIR_ENV] = str(args.reference_dir)
    try:
        folder = str(reference.reference_dir())
        for n in names:                      # fail on a missing file before any computation
            reference.read(n)
        detail = reference.check_detailed(names)
    finally:
        if args.reference_dir is not None:
            if old is None:
                os.environ.pop(reference.REFERENCE_DIR_ENV, None)
            else:
                os.environ[reference.REFERENCE_DIR_ENV] = old
    sets = {n: {"passed": not d["differences"], **d} for n, d in detail.items()}
    return json.loads(json.dumps({"passed": all(s["passed"] for s in sets.values()), "reference_dir": folder,
                                  "sets": sets}, allow_nan=False, default=float))


def exit_code(result: dict) -> int:
    """0 when every checked set passes, 1 on a drift."""
    return 0 if result["passed"] else 1


def table(result: dict) -> str:
    sets = result["sets"]
    width = max([len("set")] + [len(n) for n in sets])
    lines = [f"{'set'.ljust(width)}  status    quantities  drifts", "-" * (width + 32)]
    for name, s in sets.items():
        status = "ok" if s["passed"] else "DRIFT"
        lines.append(f"{name.ljust(width)}  {status.ljust(8)}  {s['keys']:>10d}  {len(s['differences']):>6d}")
    drifts = [(n, d) for n, s in sets.items() for d in s["differences"]]
    if drifts:
        lines.append("")
        lines.append("drifts (quantity: new value vs reference, tolerance):")
        for name, d in drifts:
            lines.append(f"  {name}.{d['message']}")
    n_bad = sum(not s["passed"] for s in sets.values())
    lines.append("")
    lines.append(f"{len(sets) - n_bad} of {len(sets)} reference sets pass (references: {result['reference_dir']})"
                 + ("" if not n_bad else "; rewrite a set only for an intended change: "
                                         "python -m comparisons.reference --write SET"))
    return "\n".join(lines)
