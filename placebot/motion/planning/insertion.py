"""The pre-place pose: how far the object is withdrawn from its placement along an insertion
direction before it goes in.

The object is withdrawn along the direction ``d`` (unit, area frame) by the distance that takes
its bounding box (in the area's frame, at the placement) clear of the area's bounding box by a
margin: along one axis of the area's frame, the object's box must end up beyond the area's.
That is the least ``t`` over the axes ``k`` with ``d_k != 0`` of

    (area_max_k + margin - object_min_k) / d_k     for d_k > 0
    (object_max_k - area_min_k + margin) / -d_k    for d_k < 0

(zero when the boxes are already apart along k), then at least ``minimum_m`` and at most
``maximum_m``. A plate standing in a rack's slot is withdrawn up above the pegs; a glass on a
stemware holder's rails slides out beyond the rails' end.
"""

from __future__ import annotations

import numpy as np

from placebot.geometry.transforms import transform_points
from placebot.shapes.base import Shape


def object_vertices(obj: Shape) -> np.ndarray:
    """All vertices (N,3) [m] of the object's convex parts, in its model frame."""
    return np.concatenate([p.vertices for p in obj.parts])


def withdrawal_distance_m(
    vertices_area: np.ndarray,
    area_bounds: np.ndarray,
    direction: np.ndarray,
    margin_m: float,
    minimum_m: float,
    maximum_m: float,
) -> float:
    """The distance [m] to withdraw an object with vertices ``vertices_area`` (N,3) (area frame,
    at its placement) along the unit ``direction`` (3,) so that its bounding box clears
    ``area_bounds`` (2,3) by ``margin_m``, within [``minimum_m``, ``maximum_m``]."""
    lo_o, hi_o = vertices_area.min(axis=0), vertices_area.max(axis=0)
    lo_a, hi_a = area_bounds
    best = np.inf
    for k in range(3):
        dk = float(direction[k])
        if abs(dk) < 1e-9:
            continue
        need = (hi_a[k] + margin_m - lo_o[k]) / dk if dk > 0 else (hi_o[k] - lo_a[k] + margin_m) / -dk
        best = min(best, max(need, 0.0))
    return float(min(max(best, minimum_m), maximum_m))


def preplace_pose(
    T_base_tcp_goal: np.ndarray, T_base_area: np.ndarray, direction_area: np.ndarray, distance_m: float
) -> np.ndarray:
    """The pre-place tool pose ``T_base_tcp`` (4,4): the goal moved ``distance_m`` [m] along
    ``direction_area`` (unit, area frame), without turning."""
    T = T_base_tcp_goal.copy()
    T[:3, 3] += distance_m * (T_base_area[:3, :3] @ np.asarray(direction_area, dtype=float))
    return T


def placed_vertices_area(obj: Shape, T_area_object: np.ndarray) -> np.ndarray:
    """The object's vertices (N,3) [m] in the area's frame at the placement ``T_area_object``."""
    return transform_points(T_area_object, object_vertices(obj))
