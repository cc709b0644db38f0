"""The calibration tool at the cell: views of a board (recorded, synthetic or captured from the
camera node), the poses the arm is driven through for hand-eye, and the runs behind
``placebot calibrate stereo|hand-eye``. The math and the files are in ``placebot.calibration``."""
