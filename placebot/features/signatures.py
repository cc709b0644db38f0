"""Signatures of geometry (features 24-119): points binned by spherical angles about the
placing point (paper: Features, Fig. 4d); the regions are those of
:mod:`placebot.features.regions`.

Per region Omega_ab: the object's points in it (24-55), the area's points in it within
``radius_factor`` x rho_max (56-87, rho_max the distance of the object's farthest point), and
c_ab / t_ab (88-119): the distance of the object's farthest point in it over that of the
area's nearest (``empty`` where either is missing). The object's side is
:mod:`placebot.features.object_signature`, the area's :mod:`placebot.features.environment_signature`.
"""

from __future__ import annotations

import numpy as np

from placebot.features.environment_signature import environment_signatures
from placebot.features.object_signature import object_signatures
from placebot.features.rotations import RotatedObject
from placebot.features.tree import PointTree


def ratio_features(c_ab: np.ndarray, t_ab: np.ndarray, empty: float) -> np.ndarray:
    """c_ab / t_ab (C,32), ``empty`` where either is missing (or t_ab is 0)."""
    ok = np.isfinite(c_ab) & np.isfinite(t_ab) & (t_ab > 0)
    return np.where(ok, c_ab / np.where(ok, t_ab, 1.0), empty)


def signature_features(
    rotated: RotatedObject,
    t: np.ndarray,
    p: np.ndarray,
    tree: PointTree,
    radius_factor: float,
    empty: float,
) -> np.ndarray:
    """(C,96) for C placements of the object (``rotated``, translations t (C,3) [m]) with
    placing points p (C,3) [m] in the area given by its kd-tree."""
    counts_o, c_ab, rho_max = object_signatures(list(rotated.regions), rotated.points, rotated.rot, t, p)
    counts_e, t_ab = environment_signatures(tree, p, (radius_factor * rho_max) ** 2)  # r^2 as the reference
    return np.concatenate([counts_o, counts_e, ratio_features(c_ab, t_ab, empty)], axis=1)
