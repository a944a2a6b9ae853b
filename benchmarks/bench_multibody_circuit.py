"""Benchmark: closed multibody circuit, build + statics (tensioner) + linearised modes (multibody/circuit.py).

``multibody_circuit_modes_s`` times one ``build_circuit`` (78 pitches, assemble), ``solve_static``
(sparse Newton, secant tensioner iteration to P0, tension/sag validation) and ``modes`` below
20 Hz (ComputeLinearizedSystem, eigen-solution, classification, pin shapes).  Target: <= 0.5 s
(issue 5).  ``multibody_circuit_modes_n312_s``: the same with the pitch quartered (312 pitches,
sparse shift-invert eigen-solution), no target.
"""


def _case(pitches):
    def setup():
        from multibody import circuit as cc

        options = cc.CircuitOptions(pitches=pitches)

        def run():
            model = cc.build_circuit(options=options)
            cc.solve_static(model)
            return cc.modes(model, 20.0)
        return run
    return setup


def cases(quick):
    out = [{"key": "multibody_circuit_modes_s", "setup": _case(None), "target_s": 0.5, "repeats": 3 if quick else 7}]
    if not quick:
        out.append({"key": "multibody_circuit_modes_n312_s", "setup": _case(312), "target_s": None, "repeats": 3})
    return out


def extras(results):
    a, b = results.get("multibody_circuit_modes_s"), results.get("multibody_circuit_modes_n312_s")
    return {"multibody_circuit_n312_over_n78": b / a} if a and b else {}
