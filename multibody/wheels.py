"""Wheel bodies of the multibody track models: a rigid disc on a held axle.

One builder for the closed circuit (:mod:`multibody.circuit`) and the running track
(:mod:`multibody.running`).  A wheel is an exudyn ``NodeRigidBody2D`` + ``ObjectRigidBody2D``
(translational mass only to keep the mass matrix regular: the axle is held) whose centre x, y
are held by ``ObjectConnectorCoordinate`` constraints to a ground node (``offset`` = prescribed
centre displacement, m: the tensioner slide, a roadarm angle).  Its rotation is either free, held
(active constraint: a prescribed angle, e.g. the driven sprocket or a roadwheel that does not
turn) or lockable (an inactive constraint that statics switches on for wheels carrying no pin).

Public API
----------
``WheelBody`` (indices), ``ground_coordinate_markers(mbs) -> tuple``,
``add_wheel(mbs, centre, inertia_kg_m2, mass_kg, *, rotation="free", ground_markers=None) -> WheelBody``.

Units: SI (m, kg, kg m^2).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from continuum.shared.errors import check_choice

from .chain import hidden

ROTATION = ("free", "held", "lockable")


@dataclass(frozen=True)
class WheelBody:
    """exudyn items of one wheel.

    Attributes
    ----------
    node, body : int
        ``NodeRigidBody2D`` and ``ObjectRigidBody2D``.
    axle : tuple of int
        x and y ``ObjectConnectorCoordinate`` of the centre (``offset`` in m).
    rotation : int or None
        Rotation constraint (None when the wheel turns freely).
    centre : ndarray (2,)
        Reference centre, m.
    """

    node: int
    body: int
    axle: tuple
    rotation: int | None
    centre: np.ndarray


def ground_coordinate_markers(mbs) -> tuple:
    """x, y, rotation ``MarkerNodeCoordinate`` of a new ground node (shared by held axles)."""
    import exudyn.itemInterface as ei
    gnode = mbs.AddNode(ei.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0], visualization=hidden()))
    return tuple(mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=gnode, coordinate=c)) for c in (0, 1, 2))


def add_wheel(mbs, centre, inertia_kg_m2: float, mass_kg: float, *, rotation: str = "free",
              ground_markers: tuple | None = None) -> WheelBody:
    """Add a wheel whose centre is held at ``centre`` (m) by coordinate constraints.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    centre : (2,) array
        Reference centre, m.
    inertia_kg_m2 : float
        Polar moment of inertia about the axle, kg m^2.
    mass_kg : float
        Translational mass (enters nothing: the centre is held), kg.
    rotation : {"free", "held", "lockable"}
        Free to turn; held by an active constraint; or with an inactive constraint to switch on.
    ground_markers : tuple of 3 int, optional
        Ground coordinate markers (:func:`ground_coordinate_markers`); default a new ground node.

    Returns
    -------
    WheelBody
    """
    import exudyn.itemInterface as ei
    check_choice("wheel rotation", rotation, ROTATION)
    x, y = float(centre[0]), float(centre[1])
    gm = ground_coordinate_markers(mbs) if ground_markers is None else ground_markers
    node = mbs.AddNode(ei.NodeRigidBody2D(referenceCoordinates=[x, y, 0.0], visualization=hidden()))
    body = mbs.AddObject(ei.ObjectRigidBody2D(nodeNumber=node, mass=float(mass_kg), inertia=float(inertia_kg_m2),
                                              visualization={"show": False, "graphicsDataUserFunction": 0,
                                                             "graphicsData": []}))

    def hold(coordinate, active=True):
        mw = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=coordinate))
        return mbs.AddObject(ei.ObjectConnectorCoordinate(markerNumbers=[gm[coordinate], mw], offset=0.0,
                                                          activeConnector=active, visualization=hidden()))

    axle = (hold(0), hold(1))
    rot = None if rotation == "free" else hold(2, active=(rotation == "held"))
    return WheelBody(node=node, body=body, axle=axle, rotation=rot, centre=np.array([x, y]))
