"""The ``placebot`` command line."""
