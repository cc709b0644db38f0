"""The calibration files: the stereo calibration (OpenCV FileStorage YAML), each camera's ROS
``camera_info`` YAML, and the daemon's ``[camera]`` TOML section; writers (atomic) and readers."""
