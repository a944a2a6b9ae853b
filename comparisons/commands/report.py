"""``trackvib report``: run the paper's cases through both models and write the fidelity report."""
from comparisons.report import make_report
from continuum.shared.sweep import Sweeper, thread_policy
from continuum.shared.errors import check_int


def run(args):
    from comparisons.studies import running as running_study
    workers = None if args.workers is None else check_int("--workers", args.workers, 0)
    if getattr(args, "ensemble", None) is not None:
        running_study.REPORT_ENSEMBLE = check_int("--ensemble", args.ensemble, 1)
    sweeper = Sweeper.default(scheduler=args.scheduler, workers=workers, progress=not args.json)
    try:
        out = make_report(args.out, quick=args.quick, sweeper=sweeper, progress=not args.json)
        out["threads"] = thread_policy(sweeper)
        out["ensemble_members"] = running_study.report_members(args.quick)
        return out
    finally:
        sweeper.close()
