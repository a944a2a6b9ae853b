"""Benchmark: exudyn test span, build + statics + linearised modes (multibody/rig.py, the test-span rig).

Each case times one full ``build_test_span`` (assemble, static solve, tension/sag checks) plus
``span_modes`` (ComputeLinearizedSystem, banded eigen-solution of all modes below 150 Hz,
classification) at the default span length and tension, N = 7, 20, 80 pitches.
Target: <= 0.05 s at N = 80 (issue 4).
"""


def _case(n):
    def setup():
        from multibody import rig as ts

        def run():
            model = ts.build_test_span(pitches=n)
            return ts.span_modes(model, 150.0)
        return run
    return setup


def cases(quick):
    out = [{"key": "multibody_span_modes_s", "setup": _case(7), "target_s": None, "repeats": 5},
           {"key": "multibody_span_modes_n20_s", "setup": _case(20), "target_s": None, "repeats": 5},
           {"key": "multibody_span_modes_n80_s", "setup": _case(80), "target_s": 0.05, "repeats": 3 if quick else 7}]
    return out


def extras(results):
    a, b = results.get("multibody_span_modes_s"), results.get("multibody_span_modes_n80_s")
    return {"multibody_span_n80_over_n7": b / a} if a and b else {}
