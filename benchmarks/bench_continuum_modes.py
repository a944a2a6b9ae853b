"""Continuum eigenanalysis timings (issue 2): circuit modes below 20 Hz with shapes, both variants."""
from __future__ import annotations


def _circuit(stretching):
    def setup():
        from continuum import modes
        from continuum.shared import params
        p = params.load_circuit()

        def run():
            # complete root list (exact count), certified against the Ritz model, shapes sampled,
            # modal masses, energies and tensions: everything circuit_modes returns
            return modes.circuit_modes(p, 20.0, stretching)
        return run
    return setup


def _test_span():
    from continuum import modes
    from continuum.shared import params
    p = params.load_test_span()
    return lambda: modes.test_span_modes(p, 150.0)


def cases(quick: bool) -> list:
    out = [{"key": "continuum_modes_s", "setup": _circuit("quasi-static"), "target_s": 0.010,
            "repeats": 5 if quick else 20},
           {"key": "continuum_test_span_modes_s", "setup": _test_span, "target_s": None,
            "repeats": 3 if quick else 10}]
    if not quick:
        out.append({"key": "continuum_modes_dynamic_s", "setup": _circuit("dynamic"), "target_s": None,
                    "repeats": 3})
    return out
