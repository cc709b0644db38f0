"""Hardware nodes of the real cell: the Viper s850 arm and its gripper (``drivers.viper``) and
the Bumblebee2 stereo camera (``drivers.bumblebee2``). Each serves the same Zenoh keys as its
simulated twin in ``sim_backend/``; they import placebot's layers 1-4 only, never the daemon."""
