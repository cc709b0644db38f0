"""Candidate placements: locations in the area's bounding box x a fixed set of orientations,
lowered onto the area, with placements in collision removed."""
