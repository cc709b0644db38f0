"""Motion: the Viper s850 model, kinematics, collisions, Ruckig trajectories and the place motion."""
