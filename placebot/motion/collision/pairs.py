"""Which of the arm's own collision objects are checked against each other.

Every collision object of the URDF hangs on one joint of the reduced model (the six arm
joints; the gripper's fingers are locked, so the gripper body and both fingers hang on
``joint_6`` with the flange ``link_6``). A pair of the arm's objects is **excluded** when

- both hang on the same joint (``same body``): their relative pose never changes, so there is
  nothing to check; in the URDF they overlap by design where they are joined (the flange
  rotor, the gripper body and the fingers), and ``base_link`` is fixed to the world; or
- one hangs on the joint that moves the other's joint (``adjacent links``): links joined by a
  joint overlap at that joint by design (the housings around each axis), so a checker would
  report them at every configuration. For the Viper this is ``base_link``-``link_1``,
  ``link_1``-``link_2``, ..., ``link_4``-``link_5`` and ``link_5`` with the flange, the gripper
  and the fingers. The last can never touch: joint 6 turns them about an axis through the wrist
  centre, and the gripper starts 8 cm beyond it, outside the wrist housing (radius 4.5 cm,
  whose farthest point is 6.4 cm from the centre).

Every other pair is **checked** (e.g. the gripper against the forearm ``link_4`` and the upper
arm ``link_2``, the forearm against the base). The held object is treated the same way (see
:mod:`placebot.motion.collision.scene`): it hangs on ``joint_6``, so its pairs with the flange,
the gripper body and the fingers that hold it are not checked; its pairs with every other link
are, and so are its pairs with the table and the area.
"""

from __future__ import annotations

from dataclasses import dataclass

import pinocchio as pin

SAME_BODY = "same body"
ADJACENT = "adjacent links"


@dataclass(frozen=True)
class SelfPair:
    """Two of the arm's collision objects (indices into the collision model, names) and, for
    an excluded pair, why (:data:`SAME_BODY` or :data:`ADJACENT`; empty when checked)."""

    first: int
    second: int
    first_name: str
    second_name: str
    excluded_because: str = ""

    @property
    def checked(self) -> bool:
        return not self.excluded_because

    def to_json(self) -> dict:
        return {
            "pair": [self.first_name, self.second_name],
            "checked": self.checked,
            "excluded_because": self.excluded_because or None,
        }


def exclusion_reason(parents: list[int], joint_a: int, joint_b: int) -> str:
    """Why objects on joints ``joint_a`` and ``joint_b`` of a model with joint ``parents`` are
    not checked against each other, or ``""`` if they are."""
    if joint_a == joint_b:
        return SAME_BODY
    if parents[joint_a] == joint_b or parents[joint_b] == joint_a:
        return ADJACENT
    return ""


def self_pairs(model: pin.Model, collision_model: pin.GeometryModel) -> list[SelfPair]:
    """Every pair of ``collision_model``'s objects, in index order, marked checked or excluded."""
    parents = [int(p) for p in model.parents]
    objs = collision_model.geometryObjects
    out = []
    for i in range(len(objs)):
        for j in range(i + 1, len(objs)):
            why = exclusion_reason(parents, objs[i].parentJoint, objs[j].parentJoint)
            out.append(SelfPair(i, j, objs[i].name, objs[j].name, why))
    return out
