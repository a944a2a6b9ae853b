"""``trackvib report``: run the paper's cases through both models and write the fidelity report."""
import shlex
import sys

from comparisons.report import make_report
from continuum.shared.sweep import Sweeper, thread_policy
from continuum.shared.errors import check_int


def command_line() -> str:
    """The command as typed (``trackvib`` + the arguments of this process)."""
    return shlex.join(["trackvib", *sys.argv[1:]])


def run(args):
    from comparisons.studies import running as running_study
    workers = None if args.workers is None else check_int("--workers", args.workers, 0)
    if getattr(args, "ensemble", None) is not None:
        running_study.REPORT_ENSEMBLE = check_int("--ensemble", args.ensemble, 1)
    sweeper = Sweeper.default(scheduler=args.scheduler, workers=workers, progress=not args.json)
    try:
        out = make_report(args.out, quick=args.quick, sweeper=sweeper, progress=not args.json,
                          command=command_line())
        out["threads"] = thread_policy(sweeper)
        out["ensemble_members"] = running_study.report_members(args.quick)
        return out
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
