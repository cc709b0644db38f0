"""The ground truth's judgement of a released object: has it settled, is it stable, is it
preferred, by the rules of the dataset's labels.

The cell does not know about placements: the placement the arm carried out is where the
object was when the gripper's plates let it go. After the release the object moves under
physics; once it has settled (slower than a speed and an angular speed for a window, at
least a minimum time after the release, or at a time cap) its rest pose is compared with the
release pose: stable when its centre of mass moved at most ``stable_translation_m`` and it
turned at most ``stable_rotation_deg`` (``placebot.physics.stability``'s thresholds), and
preferred by ``placebot.labels.preferences.preferred`` on the rest pose in the area's frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from placebot.geometry.transforms import invert, rotation_angle
from placebot.labels.preferences import preferred
from placebot.shapes.base import Shape
from sim_backend.config import SimConfig

OUTCOME_STATES: tuple[str, ...] = ("held", "settling", "settled")


@dataclass(frozen=True, eq=False)
class Outcome:
    """Where the object is in its life: ``held`` (in the gripper), ``settling`` (released,
    still moving) or ``settled`` (judged). ``released_s`` [s, sim time] and
    ``T_base_object_released`` (4,4) are the release; ``moved_m`` [m] and ``turned_deg``
    [deg] how far it went since (so far, while settling); ``stable`` and ``preferred`` once
    settled (None before)."""

    state: str
    released_s: float | None = None
    T_base_object_released: np.ndarray | None = None
    moved_m: float | None = None
    turned_deg: float | None = None
    stable: bool | None = None
    preferred: bool | None = None

    def to_json(self) -> dict[str, Any]:
        T = self.T_base_object_released
        return {
            "state": self.state,
            "released_s": self.released_s,
            "T_base_object_released": None if T is None else np.asarray(T).tolist(),
            "moved_m": self.moved_m,
            "turned_deg": self.turned_deg,
            "stable": self.stable,
            "preferred": self.preferred,
        }


def displacement(obj: Shape, T_base_object_from: np.ndarray, T_base_object_to: np.ndarray) -> tuple[float, float]:
    """How far the centre of mass of ``obj`` moved [m] and how far it turned [deg] between two
    poses (4,4) of its model frame."""
    c0 = T_base_object_from[:3, :3] @ obj.com_m + T_base_object_from[:3, 3]
    c1 = T_base_object_to[:3, :3] @ obj.com_m + T_base_object_to[:3, 3]
    turned = float(rotation_angle(T_base_object_from[:3, :3], T_base_object_to[:3, :3]))
    return float(np.linalg.norm(c1 - c0)), math.degrees(turned)


def judge_rest(
    obj: Shape,
    area: Shape,
    T_base_area: np.ndarray,
    T_base_object_released: np.ndarray,
    T_base_object_rest: np.ndarray,
    stable_translation_m: float,
    stable_rotation_deg: float,
) -> Outcome:
    """The judgement of an object that came to rest at ``T_base_object_rest`` (4,4) after its
    release at ``T_base_object_released`` (4,4), in ``area`` at ``T_base_area`` (4,4)."""
    moved, turned = displacement(obj, T_base_object_released, T_base_object_rest)
    T_area_object = invert(T_base_area) @ T_base_object_rest
    pref = bool(preferred(obj, area, T_area_object[None])[0])
    stable = moved <= stable_translation_m and turned <= stable_rotation_deg
    return Outcome("settled", None, T_base_object_released, moved, turned, stable, pref)


class SettleWatcher:
    """Follows the object from its release until it has settled, then judges it."""

    def __init__(self, config: SimConfig, obj: Shape, area: Shape, T_base_area: np.ndarray) -> None:
        self._cfg = config
        self._obj, self._area, self._T_base_area = obj, area, T_base_area
        self._outcome = Outcome("held")
        self._calm_since: float | None = None

    @property
    def outcome(self) -> Outcome:
        return self._outcome

    @property
    def settling(self) -> bool:
        return self._outcome.state == "settling"

    def grasped(self) -> None:
        """The gripper holds the object (again): no judgement."""
        self._outcome = Outcome("held")
        self._calm_since = None

    def released(self, time_s: float, T_base_object: np.ndarray) -> None:
        """The plates let the object go at sim time ``time_s`` [s], at ``T_base_object`` (4,4)."""
        self._outcome = Outcome("settling", time_s, np.array(T_base_object, dtype=float), 0.0, 0.0)
        self._calm_since = None

    def update(
        self, time_s: float, T_base_object: np.ndarray, velocity_m_s: np.ndarray, angular_velocity_rad_s: np.ndarray
    ) -> bool:
        """Watch the object's state at sim time ``time_s`` [s]; True when it has just settled."""
        o = self._outcome
        if o.state != "settling":
            return False
        assert o.released_s is not None and o.T_base_object_released is not None
        c = self._cfg
        calm = (
            float(np.linalg.norm(velocity_m_s)) < c.settle_speed_m_s
            and float(np.linalg.norm(angular_velocity_rad_s)) < c.settle_angular_speed_rad_s
        )
        if not calm:
            self._calm_since = None
        elif self._calm_since is None:
            self._calm_since = time_s
        since = time_s - o.released_s
        settled = (
            calm
            and self._calm_since is not None
            and time_s - self._calm_since >= c.settle_window_s
            and since >= c.settle_min_s
        )
        if settled or since >= c.settle_max_s:
            j = judge_rest(
                self._obj,
                self._area,
                self._T_base_area,
                o.T_base_object_released,
                T_base_object,
                c.stable_translation_m,
                c.stable_rotation_deg,
            )
            self._outcome = Outcome(
                "settled", o.released_s, o.T_base_object_released, j.moved_m, j.turned_deg, j.stable, j.preferred
            )
            return True
        moved, turned = displacement(self._obj, o.T_base_object_released, T_base_object)
        self._outcome = Outcome("settling", o.released_s, o.T_base_object_released, moved, turned)
        return False
