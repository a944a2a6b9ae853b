"""Rest statics, like for like: every model's free spans against the funicular law.

Reference: a chain loaded by one pitch weight per pin hangs on the funicular polygon whose pins
lie on w cos(theta) x (L - x) / (2 T) below the chord of its end pins (multibody/rest_sag.py).  The
running track (seats and contact) and the multibody circuit are each held to it with their own
chord and tension.  Measured deviations: <= 2e-5 m at any pin, <= 0.95 % at the station (contact
span 1, steep: the tension changes along it); tolerances 5e-5 m and 1.5 %.  Spans 1-4 carry the
circuit's tension within 2 % (measured 0.6-1.9 %); span 5 does not (+5.8 % seats, +4.9 % contact;
not the sprocket held at rest: with its static torque iterated to zero span 5 stays at 64.7 kN;
cause open, benchmarks/README.md "rest statics").
"""
import numpy as np
import pytest

from continuum.shared.errors import TrackvibError
from multibody import circuit as mc
from multibody import running as rn
from multibody.rest_sag import chord_sag, circuit_rest_sags, running_rest_sags


def test_chord_sag_of_a_funicular_polygon_is_the_law():
    length, m, tension, mass, g, theta = 2.0, 10, 5e4, 6.0, 9.81, 0.3
    x = np.linspace(0.0, length, m + 1)
    w = mass * g / (length / m)
    d = w * np.cos(theta) * x * (length - x) / (2 * tension)
    t = np.array([np.cos(theta), np.sin(theta)])
    n_down = np.array([np.sin(theta), -np.cos(theta)])
    pins = x[:, None] * t + d[:, None] * n_down
    cs = chord_sag(pins, tension, mass, g)
    assert cs.chord_m == pytest.approx(length, rel=1e-12)
    assert cs.inclination_rad == pytest.approx(theta, rel=1e-12)
    assert np.max(np.abs(cs.sag_m - cs.parabola_m)) < 1e-12
    # m even: the middle is a pin, polygon and continuous parabola agree there
    assert cs.station_sag_m == pytest.approx(cs.continuum_sag_m, rel=1e-12)
    straight = chord_sag(x[:, None] * t, tension, mass, g)
    assert np.max(np.abs(straight.sag_m)) < 1e-15 and straight.station_parabola_m > 1e-3
    with pytest.raises(TrackvibError):
        chord_sag(pins[:2], tension, mass, g)


@pytest.fixture(scope="module")
def tables():
    model = mc.build_circuit()
    out = {"circuit": circuit_rest_sags(model, mc.solve_static(model))}
    for eng in ("seats", "contact"):
        out[eng] = running_rest_sags(rn.build_running_track(params=rn.load_running_parameters().replace(engagement=eng)))
    return out


@pytest.mark.parametrize("model", ["circuit", "seats", "contact"])
def test_rest_sags_follow_the_funicular_law(tables, model):
    df = tables[model]
    assert list(df["span"]) == [1, 2, 3, 4, 5]
    assert (df["free_pins"] >= 3).all()
    assert (df["max_pin_deviation_m"] < 5e-5).all()
    assert (df["station_error_fraction"].abs() < 0.015).all()


@pytest.mark.parametrize("model", ["seats", "contact"])
def test_running_spans_1_to_4_carry_the_circuit_tension(tables, model):
    run, circ = tables[model], tables["circuit"]
    ratio = run["tension_n"].to_numpy() / circ["tension_n"].to_numpy()
    assert np.all(np.abs(ratio[:4] - 1) < 0.02)
