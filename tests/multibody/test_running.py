"""Running multibody track (multibody/running.py): statics, damping calibration, a short run.

The short run (4 mph, 3 s simulated) is shared by the checks through a module fixture: it is
the one expensive item of this file (~10-20 s on 2 cores).
"""
import math

import numpy as np
import pytest

from continuum.shared.errors import TrackvibError
from continuum.shared.params import MPH, load_circuit, load_track
from multibody import running as R

SPEED_MPH = 4.0
DURATION_S = 3.0
STEADY_S = 1.8


@pytest.fixture(scope="module")
def static_track():
    return R.build_running_track()


#: static pin points of the short run's track (set by the fixture)
STATIC_PINS = {}


@pytest.fixture(scope="module")
def short_run():
    tr = R.build_running_track()
    STATIC_PINS["pins"] = tr.pin_positions(np.asarray(tr.mbs.systemData.GetODE2Coordinates()))
    res = R.simulate(tr, SPEED_MPH * MPH, DURATION_S, tensioner_lock_time_s=1.5)
    return tr, res


def test_static_tension_and_sag(static_track):
    """Tensioner: length-weighted mean free-span tension = P0 (tolerance of data/running.toml);
    every span within 5 % of P0 (spans differ by rho g x height and the sprocket's held torque);
    span-3 sag near the parabolic estimate rho g L^2 / (8 T) (within 25 %: rollers are link
    contacts, the chain polygon is not a string)."""
    tr = static_track
    p0 = load_circuit().static_tension_n
    mean = float(np.sum(tr.static_tension_n * tr.span_lengths_m) / np.sum(tr.span_lengths_m))
    assert abs(mean / p0 - 1) <= tr.params.tension_relative_tolerance * 1.01
    assert np.all(np.abs(tr.static_tension_n / p0 - 1) < 0.05)
    track = load_track()
    sag3 = track.density_kg_per_m * track.gravity_m_s2 * tr.span_lengths_m[2] ** 2 / (8 * tr.static_tension_n[2])
    assert tr.static_midspan_sag_m[2] == pytest.approx(sag3, rel=0.25)


def test_span3_fundamental_near_taut_string(static_track):
    """Span-3 fundamental vs the taut string 1/(2L) sqrt(T/rho): within 5 % (sag raises a
    symmetric mode by a few %; the paper's 3.7 Hz)."""
    tr = static_track
    track = load_track()
    f_string = math.sqrt(tr.static_tension_n[2] / track.density_kg_per_m) / (2 * tr.span_lengths_m[2])
    assert tr.span_fundamental_hz[2] == pytest.approx(f_string, rel=0.05)
    assert np.argmin(tr.span_fundamental_hz) == 2


@pytest.fixture(scope="module")
def seats_track():
    return R.build_running_track(params=R.load_running_parameters().replace(engagement="seats"))


def test_damping_calibrated_on_span_fundamentals(seats_track):
    """Damped eigenvalues of the linearised running-track damping on the seat statics (the
    calibration's state): the mode at each span's calibrated fundamental has zeta = 5 % within
    0.5 % (transverse share of that mode < 1 for spans 1 and 5, which are coupled to the lower run:
    those two are only checked to be damped)."""
    dc = R.damping_check(seats_track)
    f = np.array(dc["frequency_hz"])
    z = np.array(dc["damping_ratio"])
    for span in (2, 3, 4):
        k = np.argmin(np.abs(f - seats_track.span_fundamental_hz[span - 1]))
        assert z[k] == pytest.approx(0.05, abs=0.005), (span, f[k], z[k])
    assert np.all(z[:10] > 0.005)


def test_contact_damping_is_the_calibrated_dashpots_plus_the_rims():
    """The contact engagement keeps the seat statics' dashpots (same span fundamentals, calibrated
    before the contacts go on) and its rim contacts add their own damping: the long spans 3 and 4
    (free of the rims) keep 5 % within 0.5 % at their contact-statics fundamentals (2-3 % below the
    seats', the soft rims), span 2 (next to the idler's rubber rim) gets more, never less, at most
    6.5 %; every mode below 30 Hz is damped (> 0.5 %), the ground circle's prescribed body held
    (no 2.4 Hz lower-run mode of a free 1 kg body)."""
    tr = R.build_running_track(params=R.load_running_parameters().replace(engagement="contact"))
    dc = R.damping_check(tr)
    f = np.array(dc["frequency_hz"])
    z = np.array(dc["damping_ratio"])
    for span in (3, 4):
        k = np.argmin(np.abs(f - tr.span_fundamental_hz[span - 1]))
        assert f[k] == pytest.approx(tr.span_fundamental_hz[span - 1], rel=0.04)
        assert z[k] == pytest.approx(0.05, abs=0.005), (span, f[k], z[k])
    k2 = np.argmin(np.abs(f - tr.span_fundamental_hz[1]))
    assert 0.05 <= z[k2] <= 0.065, (f[k2], z[k2])
    below = f < 30.0
    assert below.sum() >= 15 and np.all(z[below] > 0.005) and f.min() > 3.0
    # the mode labels: span fundamentals where the calibration put them, the lower run's own modes
    lab = dc["dominant"]
    for span in (2, 3, 4):
        k = np.argmin(np.abs(f - tr.span_fundamental_hz[span - 1]))
        assert lab[k] == f"span{span}", (span, f[k], lab[k])
    assert "lower run" in lab and set(lab) <= {f"span{s}" for s in range(1, 6)} | set(R.MODE_REGIONS)
    # like for like: a continuum mode takes the damping of the same span's multibody mode, so the
    # continuum's span-2 fundamental (7.58 Hz) gets the contact's span-2 fundamental's (6.90 Hz),
    # not the idler-rotation mode's nearer in frequency (7.61 Hz, 19 %)
    from comparisons.studies import forced
    from continuum import forcing
    model = forcing.model_for(load_circuit(), 8, 0.05)
    zc = forced.matched_damping_for(model, dc)
    j2 = int(np.nonzero(np.argmax(model.span_energy_share, axis=1) == 1)[0][0])
    k2 = np.argmin(np.abs(f - tr.span_fundamental_hz[1]))
    assert zc[j2] == z[k2]


def test_running_tension_stays_near_p0(short_run):
    """Running tensioner then lock: the length-weighted mean free-span tension averaged over the
    steady window is P0 within 2 %.  Polygonal action also changes the span lengths between the
    wheel polygons at the pitch-passing rate (the longitudinal part of eqs (19)-(22)), i.e. a
    dynamic tension EA dL / L of ~10-25 kN at 4 mph: instantaneous mean tension stays within 20 %
    of P0 and no station goes slack (> 0.4 P0) or exceeds 1.6 P0."""
    tr, res = short_run
    p0 = load_circuit().static_tension_n
    m = R.steady_window(res, STEADY_S)
    assert np.mean(res.mean_span_tension_n[m]) == pytest.approx(p0, rel=0.02)
    after = res.time_s > 1.0
    assert np.all(np.abs(res.mean_span_tension_n[after] / p0 - 1) < 0.20)
    assert np.all(res.station_tension_n[after] > 0.4 * p0)
    assert np.all(res.station_tension_n[after] < 1.6 * p0)


def test_pitch_passing_in_spectrum(short_run):
    """The pitch-passing frequency V / L_run appears: the largest spectral peak of the span with
    the largest response lies within one frequency bin of it (or of its 2nd harmonic), and the
    harmonic amplitude at Omega is > 10 x the spectrum median."""
    tr, res = short_run
    fpp = res.pitch_passing_hz
    assert fpp == pytest.approx(SPEED_MPH * MPH / tr.running_pitch_m)
    st = R.steady_amplitudes(res, STEADY_S)
    span = int(np.argmax(st["midspan_transverse_amplitude_m"]))
    f, a = R.spectrum(res, STEADY_S, span)
    df = f[1] - f[0]
    peak = f[np.argmax(a[1:]) + 1]
    assert min(abs(peak - fpp), abs(peak - 2 * fpp)) <= 1.01 * df
    assert st["midspan_transverse_amplitude_m"][span] > 10 * np.median(a)
    assert st["midspan_transverse_amplitude_m"][span] > 1e-3


def test_no_pitch_lost_and_seating(short_run):
    """Every pin stays within 5 cm of the static belt path (sag + polygon + vibration), the
    idler and sprocket always carry seated pins (contact: pins within 2 cm of the pitch circle),
    and the chain ran around: the final pins are the static pins shifted along the loop by the
    pitches the sprocket drove (the ramp's mean speed is V / 2), to within one pitch; with the
    seats, every travelled pitch engaged at least three wheels."""
    tr, res = short_run
    assert np.max(res.max_path_deviation_m) < 0.05
    assert np.all(res.seated_count[:, R.IDLER] >= 2)
    assert np.all(res.seated_count[:, R.SPROCKET] >= 2)
    travelled_pitches = SPEED_MPH * MPH * (DURATION_S - 0.5 * tr.params.ramp_time_s) / tr.running_pitch_m
    pins0 = STATIC_PINS["pins"]
    final = tr.pin_positions(np.asarray(tr.mbs.systemData.GetODE2Coordinates()))
    miss = [np.mean(np.hypot(*(final - np.roll(pins0, -k, axis=0)).T)) for k in range(tr.n_pins)]
    shift = int(np.argmin(miss))               # pin j now sits where pin j + shift sat (or - shift)
    shift = min(shift, tr.n_pins - shift)
    assert abs(shift - travelled_pitches % tr.n_pins) <= 1.0, (shift, travelled_pitches)
    if tr.params.engagement == "seats":
        assert res.engagements >= 3 * travelled_pitches  # front rw, idler, sprocket, rear rw at least


def test_energy_bounded(short_run):
    """Kinetic energy of the pitches in the steady part is within [0.5, 2] x the rigid-loop value
    1/2 M V^2 (the polygonal speed fluctuation and vibration move it by tens of %) and does not
    grow (last 0.6 s max <= 1.1 x the previous 0.6 s max)."""
    tr, res = short_run
    v = SPEED_MPH * MPH
    nominal = 0.5 * tr.chain.pitch_mass_kg * tr.n_pins * v * v
    t = res.time_s
    late = res.kinetic_energy_j[t > DURATION_S - 0.6]
    early = res.kinetic_energy_j[(t > DURATION_S - 1.2) & (t <= DURATION_S - 0.6)]
    assert np.all(late > 0.5 * nominal) and np.all(late < 2.0 * nominal)
    assert late.max() <= 1.1 * early.max()


def test_divergence_raises_trackvib_error():
    """A far too large time step: the run must stop with a TrackvibError naming what to try."""
    tr = R.build_running_track()
    with pytest.raises(TrackvibError, match="try"):
        R.simulate(tr, 6 * MPH, 1.0, time_step_s=2e-2, ramp_time_s=0.05)


def test_bad_input():
    tr = R.build_running_track()
    with pytest.raises(TrackvibError, match="speed"):
        R.simulate(tr, -1.0, 1.0)
    with pytest.raises(TrackvibError, match="speed_mph"):
        R.run_speed_case({"speed_mph": 0.0})


def test_prescribed_roadarm_hermite_reproduces_a_smooth_history():
    """250 Hz samples of alpha = 0.1 sin(2 pi 1.3 t) with exact rates: the C1 Hermite history
    matches alpha between the samples to 1e-7 rad (bound: the grid at half the step, h^2 a2 / 8 = 5e-8), is 0 before the
    start and holds the last value after the end."""
    t = np.arange(0.0, 3.0 + 1e-9, 0.004)
    w = 2 * math.pi * 1.3
    fn = R.prescribed_roadarm(t, 0.1 * np.sin(w * t), 0.1 * w * np.cos(w * t), start_s=4.5, time_step_s=5e-4)
    rng = np.random.default_rng(1)
    for x in rng.uniform(0.0, 3.0, 50):
        assert fn(4.5 + x) == pytest.approx(0.1 * math.sin(w * x), abs=1e-7)
    assert fn(1.0) == 0.0 and fn(4.5 + 3.5) == pytest.approx(0.1 * math.sin(w * t[-1]), abs=1e-15)


def test_convergence_study_change_on_halving():
    """change_on_halving = max span change / largest span amplitude at the halved step; NaN for
    the smallest step and for steps that are not exact halvings (stand-in runs, no exudyn)."""
    amps = {1e-3: [0.010, 0.020, 0.100, 0.0, 0.0], 5e-4: [0.011, 0.020, 0.098, 0.0, 0.0],
            2.5e-4: [0.011, 0.020, 0.099, 0.0, 0.0]}

    class Stand:
        def map(self, fn, cases, desc=None):
            return [{"speed_mph": c["speed_mph"], "time_step_s": c["time_step_s"],
                     "midspan_transverse_amplitude_m": amps[c["time_step_s"]], "mean_span_tension_n": 6e4,
                     "wall_time_s": 3.0, "simulated_s": 1.5} for c in cases]

    from comparisons.studies.running import convergence_study
    df = convergence_study((2.0,), (5e-4, 1e-3, 2.5e-4), Stand())
    assert df["time_step_s"].tolist() == [1e-3, 5e-4, 2.5e-4]
    np.testing.assert_allclose(df["change_on_halving"].iloc[:2], [0.002 / 0.098, 0.001 / 0.099])
    assert math.isnan(df["change_on_halving"].iloc[2]) and np.all(df["rtf"] == 2.0)


def test_model_module_imports_no_comparisons():
    """multibody/ is below comparisons/: the studies live in comparisons.studies.running."""
    import pathlib
    root = pathlib.Path(R.__file__).parent
    for f in root.glob("*.py"):
        for line in f.read_text().splitlines():
            assert not line.strip().startswith(("import comparisons", "from comparisons")), (f.name, line)


def test_damping_like_for_like_continuum_gets_the_running_zeta(seats_track):
    """Damping like for like (issue 14): the running track's physical dashpots give 5 % only on
    each span's fundamental (measured zeta per damped eigenvalue below 30 Hz: 5.0-5.3 % there,
    1-3 % on the other modes), so the continuum gets the multibody's zeta(omega) in the
    running-track comparisons: each continuum mode the zeta of the nearest multibody mode.  Checked
    on the seat statics (the calibration's state; the contact's damping: the test above)."""
    from comparisons.studies import forced
    from continuum import forcing
    dc = R.damping_check(seats_track)
    f = np.array(dc["frequency_hz"])
    z = np.array(dc["damping_ratio"])
    below = f < 30.0
    assert below.sum() >= 15 and np.all(z[below] > 0.005) and np.all(z[below] < 0.2)
    assert np.sum(np.abs(z[below] - 0.05) < 0.005) >= 5          # the five span fundamentals
    assert np.sum(z[below] < 0.03) >= 8                            # the rest: not 5 %
    model = forcing.model_for(load_circuit(), 8, 0.05)
    zc = forced.matched_damping_for(model, dc)
    fc = model.frequencies_rad_s / (2 * np.pi)
    labels = np.array(dc["dominant"], dtype=object)
    spans = np.argmax(model.span_energy_share, axis=1) + 1
    for fk, sk, zk in zip(fc, spans, zc):
        same = np.nonzero(labels == f"span{sk}")[0]          # the same span's modes, nearest in frequency
        assert len(same) and zk == z[same[np.argmin(np.abs(f[same] - fk))]]
    # the span fundamentals (continuum mode 1 = span 3, 2 = span 4) get the calibrated 5 %
    assert zc[0] == pytest.approx(0.05, abs=0.005) and zc[1] == pytest.approx(0.05, abs=0.005)


def test_ground_under_the_lower_run_follows_the_end_of_step_roadwheels():
    """Seats on moving roadarms (the seats' ground connectors; the contact engagement's ground
    circle is checked in test_contact.py): the engaged ground connectors' heights are the line between the
    rear and front roadwheel centres where the step ENDS (the prescribed axle positions of the same
    step), not where it started (review finding: a staircase one step behind the wheels).  The front
    arm turns at 2 rad/s, so a one-step lag would be ~0.4 mm at the front; the test allows 1 % of the
    lag (the pins' x, taken at the start of the step, moves by V dt = 0.45 mm within it)."""
    rate, dt, n = 2.0, 5e-4, 40
    tr = R.build_running_track(params=R.load_running_parameters().replace(engagement="seats"))
    R.simulate(tr, 2 * MPH, n * dt, time_step_s=dt, roadarm_front=lambda t: rate * t, roadarm_rear=lambda t: 0.0)
    q = np.asarray(tr.mbs.systemData.GetODE2Coordinates())
    pins = tr.pin_positions(q)
    c = tr.wheel_centres_m
    y_front = q[tr.indices()["wheel"][R.FRONT_RW, 1]]          # end of the last step
    y_rear = q[tr.indices()["wheel"][R.REAR_RW, 1]]
    assert abs(y_rear) < 1e-12

    x_front = c[R.FRONT_RW, 0] + q[tr.indices()["wheel"][R.FRONT_RW, 0]]

    def line(dy_front):
        s = np.clip((pins[:, 0] - c[R.REAR_RW, 0]) / (x_front - c[R.REAR_RW, 0]), 0.0, 1.0)
        return s * dy_front

    on = np.nonzero(tr.state.ground)[0]
    assert len(on) > 5
    offset = np.array([tr.mbs.GetObjectParameter(int(tr.ground_connectors[j]), "offset")[1] for j in on])
    # where the front wheel was one step earlier (the model clock runs one step ahead of exudyn's:
    # the final wheel sits at alpha((n + 1) dt), the step before at alpha(n dt))
    y_before = R._roadwheel_centre(tr, 0, rate * n * dt)[1]
    now = line(y_front)[on]
    lag = np.max(np.abs(now - line(y_before)[on]))
    assert lag > 1e-4
    assert np.max(np.abs(offset - now)) < 0.01 * lag
