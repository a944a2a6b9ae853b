"""``trackvib report``: run the paper's cases through both models and write the fidelity report."""
import shlex
import sys

from comparisons.report import make_report
from continuum.shared.sweep import Sweeper
from continuum.shared.errors import check_int


def command_line() -> str:
    """The command as typed (``trackvib`` + the arguments of this process)."""
    return shlex.join(["trackvib", *sys.argv[1:]])


def run(args):
    if args.workers is not None:
        check_int("--workers", args.workers, 1)
    sweeper = Sweeper.default(scheduler=args.scheduler, workers=args.workers, progress=not args.json)
    try:
        return make_report(args.out, quick=args.quick, sweeper=sweeper, progress=not args.json,
                           command=command_line())
    finally:
        sweeper.close()


def table(result) -> str:
    """What the terminal shows: studies, missing ones, time, and last the path of ``index.html``."""
    lines = [f"studies: {', '.join(result['studies'])}"]
    for key, why in result.get("missing", {}).items():
        lines.append(f"not available: {key}: {why}")
    lines.append(f"elapsed: {result['elapsed_s']:.1f} s; report folder: {result['out']}")
    lines.append(result["index"])
    return "\n".join(lines)
