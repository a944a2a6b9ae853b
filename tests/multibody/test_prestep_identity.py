"""The faster running-track pre-step gives bit-identical numbers (no exudyn needed).

The contact-switching running track is chaotic: a last-bit change in a seat decision changes the
trajectory.  The pre-step helpers were rewritten with fewer numpy calls; each is compared here, with
``np.array_equal`` (bit for bit), against the original formulation (kept below as ``_ref_*``) on
random states, and the element-wise numpy functions they rely on are checked to give the same bits
on strided and contiguous inputs (the rewrite passes contiguous (n, w) arrays where the original
passed strided views).
"""
import copy
import math
from types import SimpleNamespace

import numpy as np
import pytest

from multibody import running as mr
from multibody.engagement import TWO_PI, SeatState, link_contacts, update_seats


# ----------------------------------------------------------------------------- originals
def _ref_update_seats(state, pins, pin_vel, centres, centre_vel, radii, angles, anchors_world, sectors,
                      ground_band_x, release_deflection_m, ground_release_deflection_m, rearm_distance_m=0.0,
                      ground_height=None):
    engage, release, g_on, g_off = [], [], [], []
    seated = state.wheel >= 0
    js = np.nonzero(seated)[0]
    if len(js):
        w = state.wheel[js]
        rel = pins[js] - centres[w]
        d = np.hypot(rel[:, 0], rel[:, 1])
        u = rel / d[:, None]
        pull = np.einsum("nk,nk->n", pins[js] - anchors_world[js], u)
        ang = np.arctan2(rel[:, 1], rel[:, 0])
        inside = ((ang - sectors[w, 0]) % TWO_PI) <= (sectors[w, 1] - sectors[w, 0])
        departing = ((ang - sectors[w, 0]) % TWO_PI) <= 0.5 * (sectors[w, 1] - sectors[w, 0])
        release = [int(j) for j in js[((pull > release_deflection_m) & departing) | ~inside]]
        for j in release:
            state.armed[j, state.wheel[j]] = False
    free = ~seated
    rel = pins[:, None, :] - centres[None, :, :]
    d = np.hypot(rel[..., 0], rel[..., 1])
    state.armed |= d > radii[None, :] + rearm_distance_m
    cand_j, cand_w = np.nonzero((d <= radii[None, :]) & free[:, None] & state.armed)
    for j, w in zip(cand_j, cand_w):
        r = rel[j, w]
        if (pin_vel[j] - centre_vel[w]) @ r > 0.0:
            continue
        ang = math.atan2(r[1], r[0])
        if (ang - sectors[w, 0]) % TWO_PI > sectors[w, 1] - sectors[w, 0]:
            continue
        if any(e[0] == j for e in engage):
            continue
        engage.append((int(j), int(w), centres[w] + radii[w] * r / d[j, w]))
    x_lo, x_hi = ground_band_x
    lift = pins[:, 1] if ground_height is None else pins[:, 1] - ground_height
    off = state.ground & ((lift > ground_release_deflection_m) | (pins[:, 0] < x_lo) | (pins[:, 0] > x_hi)
                          | seated)
    g_off = [int(j) for j in np.nonzero(off)[0]]
    engaging = {e[0] for e in engage}
    cand = (~state.ground) & (~seated) & (lift <= 0.0) & (pin_vel[:, 1] <= 0.0) \
        & (pins[:, 0] >= x_lo) & (pins[:, 0] <= x_hi)
    for j in np.nonzero(cand)[0]:
        if j not in engaging:
            g_on.append(int(j))
    for j in engaging:
        if state.ground[j] and j not in g_off:
            g_off.append(j)
    return engage, release, g_on, g_off


def _ref_link_contacts(active, left, right, centres, radii, release_deflection_m):
    d = right - left
    ell2 = np.einsum("nk,nk->n", d, d)
    rel = centres[None, :, :] - left[:, None, :]
    u = np.clip(np.einsum("nrk,nk->nr", rel, d) / ell2[:, None], 0.0, 1.0)
    closest = left[:, None, :] + u[..., None] * d[:, None, :]
    dist = np.hypot(*(closest - centres[None, :, :]).transpose(2, 0, 1))
    local_x = (u - 0.5) * np.sqrt(ell2)[:, None]
    touching = dist < radii[None, :]
    engage = [(int(i), int(k)) for i, k in zip(*np.nonzero(touching & (active == 0)))]
    release = [(int(i), int(k)) for i, k in
               zip(*np.nonzero((active == 1) & (dist > radii[None, :] + release_deflection_m)))]
    return engage, release, local_x


def _ref_pin_points(track, q, v):
    idx = track.indices()["chain"]
    pose = track.chain.reference_poses + q[idx]
    half = 0.5 * track.chain.pitch_length_m
    c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
    pins = pose[:, :2] - half * np.column_stack([c, s])
    vv = v[idx]
    return pins, vv[:, :2] - half * vv[:, 2:3] * np.column_stack([-s, c])


def _ref_pitch_ends(track, q):
    idx = track.indices()["chain"]
    pose = track.chain.reference_poses + q[idx]
    half = 0.5 * track.chain.pitch_length_m
    e = np.column_stack([np.cos(pose[:, 2]), np.sin(pose[:, 2])])
    return pose[:, :2] - half * e, pose[:, :2] + half * e


def _ref_span_of_points(track, pts):
    out = np.zeros(len(pts), dtype=int)
    for i in range(len(mr.SPANS)):
        rel = pts - track.stations_m[i]
        a = rel @ track.span_tangents[i]
        b = rel @ track.span_normals[i]
        inside = (np.abs(a) < 0.5 * track.span_lengths_m[i]) & (np.abs(b) < 0.25)
        out[inside & (out == 0)] = i + 1
    return out


def _ref_station_crossings(track, pins):
    out = np.full(len(mr.SPANS), np.nan)
    nxt = np.roll(pins, -1, axis=0)
    for i in range(len(mr.SPANS)):
        c, t, nrm = track.stations_m[i], track.span_tangents[i], track.span_normals[i]
        a0, a1 = (pins - c) @ t, (nxt - c) @ t
        b0, b1 = (pins - c) @ nrm, (nxt - c) @ nrm
        cross = (np.sign(a0) != np.sign(a1)) & (np.abs(b0) < 0.5) & (np.abs(a0) < 0.5) & (np.abs(a1) < 0.5)
        k = np.nonzero(cross)[0]
        if len(k):
            k = k[0]
            f = a0[k] / (a0[k] - a1[k])
            out[i] = b0[k] + f * (b1[k] - b0[k])
    return out


def _ref_bushing_tensions(track, q):
    left, right = _ref_pitch_ends(track, q)
    return track.chain.bushing.radial_stiffness_n_per_m * np.hypot(*(left - np.roll(right, 1, axis=0)).T)


def _ref_span_mean_tension(track, q, pins):
    ten = _ref_bushing_tensions(track, q)
    sp = _ref_span_of_points(track, pins)
    means = np.array([np.mean(ten[sp == i]) if np.any(sp == i) else np.nan for i in mr.SPANS])
    return float(np.nansum(means * track.span_lengths_m) / np.sum(track.span_lengths_m[np.isfinite(means)])), means


# ----------------------------------------------------------------------------- fixtures
N_PINS = 60


def _track(rng):
    """A mock running track: a ring of pitches around the origin crossing five span regions."""
    ang = np.linspace(0.0, TWO_PI, len(mr.SPANS), endpoint=False)
    stations = 0.8 * np.column_stack([np.cos(ang), np.sin(ang)])
    tangents = np.column_stack([-np.sin(ang), np.cos(ang)])
    normals = np.column_stack([np.cos(ang), np.sin(ang)])
    idx = 3 + np.arange(3 * N_PINS).reshape(N_PINS, 3)
    theta = np.linspace(0.0, TWO_PI, N_PINS, endpoint=False)
    poses = np.column_stack([0.8 * np.cos(theta), 0.8 * np.sin(theta), theta + 0.5 * math.pi])
    chain = SimpleNamespace(reference_poses=poses, pitch_length_m=TWO_PI * 0.8 / N_PINS,
                            bushing=SimpleNamespace(radial_stiffness_n_per_m=1.7e8))
    return SimpleNamespace(indices=lambda: {"chain": idx}, chain=chain, stations_m=stations, span_tangents=tangents,
                           span_normals=normals, span_lengths_m=rng.uniform(0.4, 0.6, len(mr.SPANS)))


def _state(rng, scale=1e-3):
    n = 3 + 3 * N_PINS + 3
    return rng.normal(size=n) * scale, rng.normal(size=n)


def _same(a, b):
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return isinstance(b, np.ndarray) and a.dtype == b.dtype and np.array_equal(a, b, equal_nan=True)
    if isinstance(a, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return type(a) is type(b) and (a == b or (a != a and b != b))


# ----------------------------------------------------------------------------- tests
def test_elementwise_functions_ignore_strides():
    rng = np.random.default_rng(3)
    a = rng.normal(size=(50000, 2)) * 10.0 ** rng.uniform(-3, 2, size=(50000, 1))
    x, y = a[:, 0], a[:, 1]
    xc, yc = x.copy(), y.copy()
    for f in (np.hypot, np.arctan2):
        assert np.array_equal(f(x, y), f(xc, yc))
    for f in (np.sin, np.cos):
        assert np.array_equal(f(x), f(xc))


@pytest.mark.parametrize("seed", range(4))
def test_pitch_geometry_identical(seed):
    rng = np.random.default_rng(seed)
    tr = _track(rng)
    q, qd = _state(rng, 0.05)
    pins, vel = _ref_pin_points(tr, q, qd)
    left, right = _ref_pitch_ends(tr, q)
    new_left, new_right, new_vel = mr._pitch_ends(tr, q, qd)
    assert _same(new_left, left) and _same(new_right, right) and _same(new_vel, vel) and _same(left, pins)
    assert all(_same(x, y) for x, y in zip(mr._pin_points(tr, q, qd), (pins, vel)))
    assert _same(mr._pin_points(tr, q), pins)
    assert all(_same(x, y) for x, y in zip(mr._pitch_ends(tr, q), (left, right)))


@pytest.mark.parametrize("seed", range(4))
def test_span_measurements_identical(seed):
    rng = np.random.default_rng(seed)
    tr = _track(rng)
    q, _ = _state(rng, 0.02)
    pins = _ref_pin_points(tr, q, q)[0]
    assert _same(mr.span_of_points(tr, pins), _ref_span_of_points(tr, pins))
    assert _same(mr.station_crossings(tr, pins), _ref_station_crossings(tr, pins))
    ref_mean, ref_means = _ref_span_mean_tension(tr, q, pins)
    new_mean, new_means = mr._span_mean_tension(tr, q, pins)
    assert _same(new_mean, ref_mean) and _same(new_means, ref_means)
    ten = mr.bushing_tensions(tr, q)
    assert _same(ten, _ref_bushing_tensions(tr, q))
    mean2, means2 = mr._span_mean_tension(tr, q, pins, ten=ten, span=mr.span_of_points(tr, pins))
    assert _same(mean2, ref_mean) and _same(means2, ref_means)
    assert _same(mr.station_tensions(tr, q, pins, ten=ten), mr.station_tensions(tr, q, pins))
    # a span without pins (its mean NaN, left out of the weighting) and a station without a crossing
    far = pins.copy()
    far[_ref_span_of_points(tr, pins) == 3] += 10.0
    ref_mean, ref_means = _ref_span_mean_tension(tr, q, far)
    new_mean, new_means = mr._span_mean_tension(tr, q, far)
    assert np.isnan(ref_means[2]) and _same(new_mean, ref_mean) and _same(new_means, ref_means)
    assert _same(mr.station_crossings(tr, far), _ref_station_crossings(tr, far))


def _seat_case(rng):
    n, w = 40, 6
    centres = rng.uniform(-1.0, 1.0, size=(w, 2))
    radii = rng.uniform(0.1, 0.3, size=w)
    # pins around the wheels, near their pitch circles (many candidates, seated and free)
    owner = rng.integers(0, w, size=n)
    phi = rng.uniform(0.0, TWO_PI, size=n)
    rad = radii[owner] * (1.0 + rng.normal(scale=0.02, size=n))
    pins = centres[owner] + rad[:, None] * np.column_stack([np.cos(phi), np.sin(phi)])
    pins[:8, 1] = rng.normal(scale=2e-3, size=8)          # some on the ground line
    pins[:8, 0] = rng.uniform(-0.5, 0.5, size=8)
    wheel = np.where(rng.uniform(size=n) < 0.4, owner, -1)
    state = SeatState(wheel=wheel, ground=(rng.uniform(size=n) < 0.3) & (wheel < 0),
                      armed=rng.uniform(size=(n, w)) < 0.8)
    anchors = pins + rng.normal(scale=1e-3, size=(n, 2))
    a0 = rng.uniform(-math.pi, math.pi, size=w)
    sectors = np.column_stack([a0, a0 + rng.uniform(0.5, 5.0, size=w)])
    args = (pins, rng.normal(size=(n, 2)), centres, rng.normal(scale=0.1, size=(w, 2)), radii, np.zeros(w), anchors,
            sectors, (-0.4, 0.4), 2e-4, 1e-4, 2e-3)
    return state, args


@pytest.mark.parametrize("seed", range(40))
@pytest.mark.parametrize("moving_ground", [False, True])
def test_update_seats_identical(seed, moving_ground):
    rng = np.random.default_rng(seed)
    state, args = _seat_case(rng)
    gh = rng.normal(scale=2e-3, size=len(args[0])) if moving_ground else None
    s_ref, s_new = copy.deepcopy(state), copy.deepcopy(state)
    ref = _ref_update_seats(s_ref, *args, ground_height=gh)
    new = update_seats(s_new, *args, ground_height=gh)
    assert _same(list(new), list(ref))
    assert _same(s_new.armed, s_ref.armed) and _same(s_new.wheel, s_ref.wheel) and _same(s_new.ground, s_ref.ground)


@pytest.mark.parametrize("seed", range(20))
def test_link_contacts_identical(seed):
    rng = np.random.default_rng(seed)
    n = 30
    left = rng.uniform(-1.0, 1.0, size=(n, 2))
    phi = rng.uniform(0.0, TWO_PI, size=n)
    right = left + 0.15 * np.column_stack([np.cos(phi), np.sin(phi)])
    centres = rng.uniform(-1.0, 1.0, size=(2, 2))
    radii = np.array([0.4, 0.6])
    active = (rng.uniform(size=(n, 2)) < 0.3).astype(int)
    ref = _ref_link_contacts(active, left, right, centres, radii, 1e-3)
    new = link_contacts(active, left, right, centres, radii, 1e-3)
    assert _same(list(new), list(ref))
