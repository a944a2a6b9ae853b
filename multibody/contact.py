"""Physical pin-wheel contact in exudyn's C++ (``engagement = "contact"`` of :mod:`multibody.running`).

In the plane a pin is a circle of radius r_p about the pin point of its pitch body, and every
contact partner is a circle too, so one exudyn ``ObjectContactSphereSphere`` per (pin, partner)
pair carries the engagement (penalty normal force, regularised Coulomb friction, all in C++ with
exudyn's discontinuous iteration; no per-step Python contact decision):

* **rim** of a rubber-tyred wheel (idler, roadwheels) and the gap bottom of the sprocket: a circle
  of radius R - r_p about the wheel centre (a pin resting on it has its centre on the pitch circle
  R); the wheel's rotation enters the slip velocity (Position + Orientation markers), so rolling
  without slip emerges from friction;
* **sprocket teeth**: circles of radius r_t on the sprocket's pitch circle, centred between the pin
  seats (``teeth`` per turn): the drive torque passes through tooth-pin normal forces;
* **ground** under the lower run: a circle of very large radius R_g whose top is the pin-centre
  line minus r_p, rotating at V / R_g about its (prescribed) centre, so its surface moves rearward at
  the track speed V (the terrain in the hull frame) and friction ties the lower run to it.

exudyn's force law (``ObjectContactSphereSphere``, impactModel 0, no plasticity): with the gap
g = |p_1 - p_0| - (r_0 + r_1) < 0 the normal force on sphere 1 is (k (-g) - d dg/dt) along n
(n from centre 0 to centre 1), the friction force -v_t mu f_n / v_reg for |v_t| < v_reg and
-mu f_n v_t / |v_t| beyond, v_t the tangential slip velocity of the two contact points (at r_0 + g/2
and r_1 + g/2 from the centres, each with its body's rotation).  The tests check this law.

Public API
----------
``add_sphere_contact(mbs, marker_0, marker_1, radius_0_m, radius_1_m, stiffness_n_per_m,
damping_n_s_per_m, friction, regularisation_m_s, active=True) -> int``;
``tooth_angles_rad(seat_phase_rad, teeth) -> ndarray``; ``seat_phase_rad(pins, centre, radius_m, teeth)``;
``ground_sphere_centre(...)``; ``contact_forces(mbs, objects) -> ndarray``.
Units: SI (m, s, N, rad).
"""
from __future__ import annotations

import math

import numpy as np

from continuum.shared.errors import TrackvibError, check_int, check_nonnegative, check_positive

TWO_PI = 2.0 * math.pi
#: data coordinates of ObjectContactSphereSphere (gap, |v_t|, impact velocity, plastic overlap)
DATA_COORDINATES = 4


def add_sphere_contact(mbs, marker_0: int, marker_1: int, radius_0_m: float, radius_1_m: float,
                       stiffness_n_per_m: float, damping_n_s_per_m: float, friction: float,
                       regularisation_m_s: float, active: bool = True) -> int:
    """One ``ObjectContactSphereSphere`` between two rigid-body markers (circles in the plane).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    marker_0, marker_1 : int
        ``MarkerBodyRigid`` (Position + Orientation) at the circle centres.
    radius_0_m, radius_1_m : float
        Circle radii, m (> 0).
    stiffness_n_per_m, damping_n_s_per_m : float
        Normal contact stiffness k (N/m, > 0) and damping d (N s/m, >= 0).
    friction : float
        Coulomb coefficient mu (>= 0; 0 = frictionless).
    regularisation_m_s : float
        Slip speed below which friction is viscous (exudyn ``frictionProportionalZone``), m/s, > 0.
    active : bool
        ``activeConnector``.

    Returns
    -------
    int
        The object number.
    """
    import exudyn.itemInterface as ei
    r0 = check_positive("contact radius_0_m", radius_0_m, "m")
    r1 = check_positive("contact radius_1_m", radius_1_m, "m")
    k = check_positive("contact stiffness", stiffness_n_per_m, "N/m")
    d = check_nonnegative("contact damping", damping_n_s_per_m, "N s/m")
    mu = check_nonnegative("friction coefficient", friction, "")
    vreg = check_positive("friction regularisation", regularisation_m_s, "m/s")
    node = mbs.AddNode(ei.NodeGenericData(initialCoordinates=[1.0, 0.0, 0.0, 0.0],
                                          numberOfDataCoordinates=DATA_COORDINATES))
    return mbs.AddObject(ei.ObjectContactSphereSphere(
        markerNumbers=[int(marker_0), int(marker_1)], nodeNumber=node, spheresRadii=[r0, r1],
        contactStiffness=k, contactDamping=d, dynamicFriction=mu, frictionProportionalZone=vreg,
        impactModel=0, activeConnector=bool(active)))


def seat_phase_rad(pins, centre, radius_m: float, teeth: int, band_m: float = 0.01) -> float:
    """Angle (rad, sprocket frame at zero rotation) of a pin seat such that the seats lie on the
    static pins of the wrap in the least-squares sense.

    Parameters
    ----------
    pins : (n, 2) array
        Static pin points, m.
    centre : (2,) array
        Sprocket centre, m.
    radius_m : float
        Pitch radius, m.
    teeth : int
        Seats (= teeth) per turn, >= 3.

    Raises
    ------
    TrackvibError
        If no pin lies within ``band_m`` of the pitch circle.
    """
    z = check_int("sprocket_teeth", teeth, 3)
    rel = np.asarray(pins, float) - np.asarray(centre, float)
    rel = rel[np.abs(np.hypot(rel[:, 0], rel[:, 1]) - radius_m) < band_m]
    if not len(rel):
        raise TrackvibError("sprocket: no static pin on the pitch circle (seat phase undefined)")
    ang = np.unwrap(np.sort(np.arctan2(rel[:, 1], rel[:, 0])))
    tooth = TWO_PI / z
    return float(np.mean(ang - np.round((ang - ang.min()) / tooth) * tooth))


def tooth_angles_rad(seat_phase: float, teeth: int) -> np.ndarray:
    """Angles (rad) of the tooth centres, midway between the pin seats ``seat_phase + 2 pi k / z``."""
    z = check_int("sprocket_teeth", teeth, 3)
    return seat_phase + TWO_PI * (np.arange(z) + 0.5) / z


def tooth_clearance_m(pitch_radius_m: float, teeth: int, pin_radius_m: float, tooth_radius_m: float) -> float:
    """Gap (m) between a pin centred in its seat on the pitch circle and either neighbouring tooth.

    Raises
    ------
    TrackvibError
        If the tooth and the pin overlap in the seat (no clearance).
    """
    z = check_int("sprocket_teeth", teeth, 3)
    chord = 2.0 * pitch_radius_m * math.sin(math.pi / (2 * z))
    gap = chord - pin_radius_m - tooth_radius_m
    if gap <= 0.0:
        raise TrackvibError(f"sprocket: tooth_radius_m = {tooth_radius_m} m leaves no seat for the pin "
                            f"(must be < {chord - pin_radius_m:.4f} m)")
    return gap


def ground_sphere_centre(line_point, slope: float, offset_m: float, radius_m: float) -> np.ndarray:
    """Centre (m) of the ground circle of radius ``radius_m`` whose top lies ``offset_m`` below the
    line y = y_0 + slope (x - x_0) at the line point (x_0, y_0) (the pin-centre line)."""
    n = np.array([-slope, 1.0]) / math.hypot(slope, 1.0)
    return np.asarray(line_point, float) - (offset_m + radius_m) * n


def contact_forces(mbs, objects) -> np.ndarray:
    """Global contact force vectors (N, (n, 2)) acting on marker 1 (the pin) of the given contact
    objects (exudyn's ``Force`` output is the left-hand-side term, minus that force)."""
    import exudyn as exu
    out = np.zeros((len(objects), 2))
    for i, obj in enumerate(objects):
        f = mbs.GetObjectOutput(int(obj), exu.OutputVariableType.Force)
        out[i] = -f[0], -f[1]
    return out


class CandidatePairs:
    """Broad phase of the sphere contacts: which (pin, partner) objects are active.

    exudyn differentiates every *active* contact object numerically in each Jacobian, open or not
    (~1 300 pairs: 17 ms per Jacobian), so only pairs whose gap is below ``band_m`` are kept active.
    This decides nothing about the contact itself (a pair more than ``band_m`` apart carries no
    force either way; normal force, stick and slip are exudyn's): :meth:`update` must run often
    enough that no pair closes ``band_m`` between two calls, which it checks (``late``).

    Parameters
    ----------
    objects, pins : int arrays (m,)
        Contact object and pin index of each pair (the pin is marker 1).
    partners : int array (m,)
        Wheel index of the partner's body, -1 for the ground body.
    local_m : (m, 2) array
        Partner circle centre in its body frame, m.
    radii_m : (m,) array
        Partner radius + pin radius, m.
    band_m : float
        Activation gap, m (> 0).
    stiffness_n_per_m, damping_n_s_per_m : (m,) arrays, optional
        Normal stiffness and damping of each pair (for the power balance, :mod:`multibody.contact_power`).
    """

    def __init__(self, objects, pins, partners, local_m, radii_m, band_m: float, stiffness_n_per_m=None,
                 damping_n_s_per_m=None):
        self.objects = np.asarray(objects, dtype=int)
        self.pins = np.asarray(pins, dtype=int)
        self.partners = np.asarray(partners, dtype=int)
        self.local_m = np.asarray(local_m, float)
        self.radii_m = np.asarray(radii_m, float)
        self.band_m = check_positive("contact_activation_band_m", band_m, "m")
        m = len(self.objects)
        self.stiffness_n_per_m = np.zeros(m) if stiffness_n_per_m is None else np.asarray(stiffness_n_per_m, float)
        self.damping_n_s_per_m = np.zeros(m) if damping_n_s_per_m is None else np.asarray(damping_n_s_per_m, float)
        self.active = np.ones(len(self.objects), dtype=bool)
        self.late = 0            # activations of pairs already closer than 0 (band too small)
        self.switches = 0

    def gaps(self, pins, wheel_centres, wheel_angles, ground_centre) -> np.ndarray:
        """Gap (m) of every pair from pin points (n, 2), wheel centres (w, 2) and angles (w,), and the
        ground circle centre (2,)."""
        w = np.clip(self.partners, 0, None)
        c, s = np.cos(wheel_angles[w]), np.sin(wheel_angles[w])
        loc = self.local_m
        centre = wheel_centres[w] + np.column_stack([c * loc[:, 0] - s * loc[:, 1], s * loc[:, 0] + c * loc[:, 1]])
        centre[self.partners < 0] = ground_centre
        d = pins[self.pins] - centre
        return np.hypot(d[:, 0], d[:, 1]) - self.radii_m

    def update(self, mbs, gaps) -> None:
        """Activate the pairs with gap < band, deactivate the others (exudyn ``activeConnector``)."""
        want = gaps < self.band_m
        changed = np.nonzero(want != self.active)[0]
        for i in changed:
            mbs.SetObjectParameter(int(self.objects[i]), "activeConnector", bool(want[i]))
        self.late += int(np.count_nonzero(want[changed] & (gaps[changed] < 0.0)))
        self.switches += len(changed)
        self.active = want


def gaps_to_data(mbs, objects) -> None:
    """Write each sphere contact's current gap into its data coordinate 0 and zero its slip record
    (Initial, Current and StartOfStep): within a step exudyn takes contact and stick/slip from the
    last PostNewton (data), so after a switch-on the first step must see the real gaps."""
    import exudyn as exu
    gaps = [float(np.ravel(mbs.GetObjectOutput(int(o), exu.OutputVariableType.DisplacementLocal))[0])
            for o in objects]
    idx = [mbs.systemData.GetObjectLTGData(int(o)) for o in objects]
    for cfg in (exu.ConfigurationType.Initial, exu.ConfigurationType.Current, exu.ConfigurationType.StartOfStep):
        data = np.array(mbs.systemData.GetDataCoordinates(cfg))
        for g, i in zip(gaps, idx):
            data[i[0]] = g
            data[i[1]] = 0.0
        mbs.systemData.SetDataCoordinates(data, cfg)
