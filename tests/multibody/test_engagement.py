"""Seat/ground decisions of multibody/engagement.update_seats (pure numpy, no exudyn).

The ground under the lower run may move with the roadwheels (bump course): a pin seats on the
ground when it reaches the *local* ground height moving down, and leaves it when it is more than
the release deflection above that height.
"""
import numpy as np

from multibody.engagement import SeatState, update_seats


def _decide(pins_y, vel_y, ground_height=None, on_ground=False):
    n = len(pins_y)
    pins = np.column_stack([np.linspace(0.5, 1.5, n), pins_y])
    vel = np.column_stack([np.zeros(n), vel_y])
    centres = np.array([[10.0, 10.0]])   # one wheel far away: no wheel contact
    state = SeatState(wheel=-np.ones(n, dtype=int), ground=np.full(n, on_ground), armed=np.ones((n, 1), dtype=bool))
    return update_seats(state, pins, vel, centres, np.zeros((1, 2)), np.array([0.3]), np.zeros(1),
                        np.zeros((n, 2)), np.array([[0.0, 2 * np.pi]]), (0.0, 2.0), 1e-5, 2.7e-5,
                        ground_height=ground_height)


def test_pin_seats_at_the_local_ground_height():
    y = np.array([0.05, 0.05, -0.001])
    v = -0.1 * np.ones(3)
    _, _, g_on, _ = _decide(y, v)                                       # static ground y = 0
    assert g_on == [2]
    _, _, g_on, _ = _decide(y, v, ground_height=np.array([0.06, 0.04, 0.0]))   # raised under pin 0
    assert g_on == [0, 2]
    _, _, g_on, _ = _decide(y, -v, ground_height=np.array([0.06, 0.04, 0.0]))  # moving up: no contact
    assert g_on == []


def test_pin_leaves_a_lowered_ground():
    y = np.zeros(2)
    _, _, _, g_off = _decide(y, np.zeros(2), on_ground=True)
    assert g_off == []
    _, _, _, g_off = _decide(y, np.zeros(2), ground_height=np.array([-0.05, 0.0]), on_ground=True)
    assert g_off == [0]
