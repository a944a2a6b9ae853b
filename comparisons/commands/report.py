"""``trackvib report``: run the paper's cases through both models and write the fidelity report."""
from comparisons.report import make_report
from continuum.shared.sweep import Sweeper
from continuum.shared.errors import check_int


def run(args):
    if args.workers is not None:
        check_int("--workers", args.workers, 1)
    sweeper = Sweeper.default(scheduler=args.scheduler, workers=args.workers, progress=not args.json)
    try:
        return make_report(args.out, quick=args.quick, sweeper=sweeper, progress=not args.json)
    finally:
        sweeper.close()
