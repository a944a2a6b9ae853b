"""``trackvib bench``: runs the suite in ``benchmarks/`` (source checkout)."""
import importlib.util
from pathlib import Path

from continuum.shared.errors import TrackvibError


def _suite():
    path = Path(__file__).resolve().parents[2] / "benchmarks" / "run.py"
    if not path.exists():
        raise TrackvibError("the benchmark suite (benchmarks/run.py) is not present: run from a source checkout")
    spec = importlib.util.spec_from_file_location("trackvib_benchmarks", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def run(args):
    return _suite().run(quick=args.quick, progress=not args.json)


def table(result):
    return _suite().table(result)
