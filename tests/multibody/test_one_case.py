"""One circuit case for both models: the same CircuitParameters object sets P0 of the continuum and
of the multibody circuit, in the Python API and through the CLI's ``--tension``.

Tolerances: the multibody tensioner stops when the length-weighted mean free-span tension is
within ``tension_relative_tolerance`` (data/circuit_multibody.toml) of P0; the CLI's per-span
means are averaged with the realised span chords, so their mean agrees to that tolerance plus the
difference between chord and layout weights (1e-3 is ample).
"""
from argparse import Namespace

import numpy as np
import pytest

from comparisons import cases
from continuum.modes import circuit_modes as continuum_modes
from continuum.shared.errors import TrackvibError
from multibody import circuit as cc

P0 = 50000.0


@pytest.fixture(scope="module")
def default_case():
    return cases.circuit()


@pytest.fixture(scope="module")
def low_case():
    return cases.circuit(static_tension_n=P0)


def _multibody(circuit):
    model = cc.build_circuit(circuit)
    cc.solve_static(model)
    return model, cc.modes(model, 12.0)


def test_one_object_sets_p0_of_both_models(default_case, low_case):
    assert low_case.static_tension_n == P0 and default_case.static_tension_n > P0
    rtol = float(cc.load_circuit_multibody_defaults()["tension_relative_tolerance"])
    # continuum: every span element carries P0
    cont_low, cont_default = continuum_modes(low_case, 12.0), continuum_modes(default_case, 12.0)
    assert all(s.tension_n == P0 for s in cont_low.chain.spans)
    # multibody: the tensioner sets the mean free-span tension to the same P0
    (mb_low, modes_low), (_, modes_default) = _multibody(low_case), _multibody(default_case)
    assert mb_low.static_tension_n == P0 and mb_low.circuit is low_case
    assert mb_low.static.target_tension_n == pytest.approx(P0, rel=rtol)
    # the fundamental falls with P0 in both models (taut-string scaling ~ sqrt(P0) at most)
    ratio = np.sqrt(P0 / default_case.static_tension_n)
    for low, high in ((cont_low.frequencies_hz[0], cont_default.frequencies_hz[0]),
                      (modes_low.frequencies_hz[0], modes_default.frequencies_hz[0])):
        assert low < high
        assert low / high == pytest.approx(ratio, rel=0.05)


def test_flags_map_to_the_same_case():
    circuit, options = cases.circuit_from_flags(Namespace(tension=P0, pitches=156, bending_stiffness=100.0))
    assert circuit == cases.circuit(static_tension_n=P0)
    assert options == {"pitches": 156, "bending_stiffness_nm_per_rad": 100.0}
    cc.CircuitOptions(**options)  # the keyword arguments are the multibody options
    assert cases.circuit_from_flags(Namespace())[0] == cases.circuit()
    with pytest.raises(TrackvibError, match="--tension"):
        cases.circuit_from_flags(Namespace(tension=0.0))
    with pytest.raises(TrackvibError, match="--span-length"):
        cases.circuit_from_flags(Namespace(span_length=2.0))


def test_cli_tension_gives_the_same_p0_to_both_models(cli_json):
    cont = cli_json("modes", "--model", "continuum", "--case", "circuit", "--tension", P0)
    mb = cli_json("modes", "--model", "multibody", "--case", "circuit", "--tension", P0, "--fmax", 5)
    assert cont["static_tension_n"] == P0
    assert mb["target_tension_n"] == P0
    pins = [np.asarray(mb["static_pin_positions_m"][s]) for s in sorted(mb["static_pin_positions_m"], key=int)]
    lengths = np.array([np.hypot(*(p[-1] - p[0])) for p in pins])  # the realised chords, m
    mean = float(np.dot(mb["static_tension_n"], lengths) / lengths.sum())
    assert mean == pytest.approx(P0, rel=1e-3)


def test_untensioned_case_is_for_the_multibody_only(default_case):
    loose = cc.untensioned(default_case)
    assert loose.static_tension_n == 0.0 and default_case.static_tension_n > 0
    with pytest.raises(TrackvibError, match="slack"):
        cc.build_circuit(loose)  # with gravity: no static state near the reference
    with pytest.raises(TrackvibError, match="tension"):
        cc.equivalent_circuit_parameters(static_tension_n=0.0)  # the continuum refuses P0 = 0
