"""Collision checking of the arm, the gripper and the held object against the table, the
placing area and the arm itself (Pinocchio geometry models, coal)."""
