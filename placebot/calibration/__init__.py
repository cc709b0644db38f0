"""Camera calibration: board detection, view selection, stereo intrinsics and extrinsics,
eye-to-hand calibration, and the calibration files the daemon and the camera nodes read.

Pure functions on numpy arrays and OpenCV; the procedures that drive the arm and the camera
live in the top-level ``calibration/`` tool and ``placebot calibrate``.
"""
