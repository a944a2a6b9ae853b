"""Experimental physical contact of the running track (engagement = "contact"): the contact curves,
the terrain hand-over and the parameter switch (fast, no time integration).

The time integration with friction does not converge yet (multibody/running.py, "Physical contact"):
the default engagement stays "seats".
"""
import math

import numpy as np
import pytest

from continuum.shared.errors import TrackvibError
from multibody.engagement import rim_segments, sprocket_segments
from multibody.running import _ground_pose, load_running_parameters


def _lengths(segs):
    return np.hypot(segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1])


def test_default_engagement_is_seats():
    p = load_running_parameters()
    assert p.engagement == "seats"
    with pytest.raises(TrackvibError):
        p.replace(engagement="glue")


def test_rim_is_closed_ccw_with_outward_right_normal():
    r, n = 0.295, 120
    segs = rim_segments(r, n)
    assert np.allclose(segs[1:, :2], segs[:-1, 2:]) and np.allclose(segs[0, :2], segs[-1, 2:])
    ell = _lengths(segs)
    assert np.ptp(ell) < 1e-12
    d = segs[:, 2:] - segs[:, :2]
    right = np.column_stack([d[:, 1], -d[:, 0]])            # exudyn: exterior on the right
    mid = 0.5 * (segs[:, :2] + segs[:, 2:])
    assert np.all(np.einsum("nk,nk->n", right, mid) > 0)    # outward
    rad_mid, rad_vertex = np.hypot(*mid.T), np.hypot(*segs[:, :2].T)
    assert abs(0.5 * (rad_mid.mean() + rad_vertex.mean()) - r) < 1e-9


def test_sprocket_profile_gaps_on_pitch_circle():
    R, rp, z = 0.34, 0.025, 11
    segs = sprocket_segments(R, rp, z, 0.13, 0.06, 0.04, phase_rad=0.3)
    ell = _lengths(segs)
    assert np.ptp(ell) < 0.15 * ell.mean()                   # equal lengths except at flank corners
    pts = segs[:, :2]
    rad = np.hypot(*pts.T)
    # vertices lie on the chords of the profile polygon: within its sagitta (< 0.1 mm) of the design radii
    assert abs(rad.min() - (R - rp)) < 1e-4 and abs(rad.max() - (R - rp + 0.04)) < 1e-4
    ang = np.arctan2(pts[:, 1], pts[:, 0])
    for k in range(z):                                       # every gap centre lies on the gap bottom
        a = 0.3 + 2 * math.pi * k / z
        i = np.argmin(np.abs(np.angle(np.exp(1j * (ang - a)))))
        assert abs(rad[i] - (R - rp)) < 1e-4
    assert np.all(np.diff(np.unwrap(ang)) > 0)               # counter-clockwise
    with pytest.raises(TrackvibError):
        sprocket_segments(R, rp, z, 0.2, 0.1, 0.04)


@pytest.mark.parametrize("h", [12.0, 100.0])
def test_ground_pose_hand_over_is_smooth_and_covers_the_lower_run(h):
    travel = np.linspace(0.0, 5 * h, 20001)
    x = np.array([[_ground_pose(s, i, h)[0] for i in (0, 1)] for s in travel])
    act = np.array([[_ground_pose(s, i, h)[1] for i in (0, 1)] for s in travel])
    assert np.all(act.sum(axis=1) == 1)                      # exactly one body carries
    ds = travel[1] - travel[0]
    dx = np.diff(x, axis=0) / ds
    assert np.max(np.abs(np.diff(dx, axis=0))) < 1e-2        # C1 in travel (no jumps of the velocity)
    for i in (0, 1):                                          # carrying body moves at -1 (terrain speed)
        a = act[1:, i] & act[:-1, i]
        assert np.allclose(dx[a, i], -1.0, atol=1e-6)
        # the carrying segment [x - H, x + H] covers the lower run [-5, 0] m
        assert np.all(x[act[:, i], i] - h <= -5.0) and np.all(x[act[:, i], i] + h >= 0.0)
