"""The place motion: approach, straight-line descent, release and retreat, planned collision-free
within the joint limits (:func:`plan_place`, :class:`PlacePlanner`)."""
