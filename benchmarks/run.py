"""The trackvib benchmark suite: ``python benchmarks/run.py [--quick] [--json]``.

Each ``benchmarks/bench_<area>.py`` defines ``cases(quick: bool) -> list[dict]`` where a case is
``{"key": str, "setup": callable -> callable, "target_s": float | None, "repeats": int}``:
``setup()`` builds inputs outside the timing and returns the zero-argument function to time.
Optional case keys: ``"warmup": False`` (no untimed first call: for runs of minutes) and
``"value": "returned"`` (the figure is the number the function returns, e.g. a wall time per
simulated second measured inside it, instead of the call's wall time).
Times are medians of the repeats, measured in this one run; compare ratios, not absolute
seconds (2-core noisy machine).  ``extras(results) -> dict`` (optional) derives ratios etc.
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _modules():
    for path in sorted(HERE.glob("bench_*.py")):
        spec = importlib.util.spec_from_file_location(f"trackvib_bench_{path.stem}", path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        yield mod


def time_case(case) -> float:
    fn = case["setup"]()
    if case.get("warmup", True):
        fn()  # warm-up (imports, caches)
    values = []
    for _ in range(case.get("repeats", 5)):
        t0 = time.perf_counter()
        out = fn()
        elapsed = time.perf_counter() - t0
        values.append(float(out) if case.get("value") == "returned" else elapsed)
    return statistics.median(values)


def run(quick=False, progress=True) -> dict:
    results, targets = {}, {}
    load_before = os.getloadavg()
    mods = list(_modules())
    for mod in mods:
        for case in mod.cases(quick):
            if progress:
                print(f"  timing {case['key']} ...", file=sys.stderr, flush=True)
            results[case["key"]] = time_case(case)
            targets[case["key"]] = case.get("target_s")
    for mod in mods:
        if hasattr(mod, "extras"):
            results.update(mod.extras(results))
    results["targets_s"] = targets
    results["machine"] = {"platform": platform.platform(), "python": platform.python_version(),
                          "processor": platform.processor() or platform.machine(),
                          "cores": os.cpu_count(),
                          "load_average_1_5_15_min_before": [round(x, 2) for x in load_before],
                          "load_average_1_5_15_min_after": [round(x, 2) for x in os.getloadavg()]}
    return results


def table(results: dict) -> str:
    lines = [f"{'case':36s} {'value':>12s} {'target':>10s}"]
    for key, val in results.items():
        if key in ("targets_s", "machine"):
            continue
        tgt = results["targets_s"].get(key)
        if not isinstance(val, (int, float)):
            lines.append(f"{key:36s} {val}")
            continue
        lines.append(f"{key:36s} {val:12.4g} {'' if tgt is None else f'{tgt:10.3g}'}")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    res = run(args.quick)
    print(json.dumps(res) if args.json else table(res))


if __name__ == "__main__":
    main()
