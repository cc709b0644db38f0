"""Labels of placements: stable (simulation), preferred (declarative rules), valid = both."""
