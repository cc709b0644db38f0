"""The simulated cell: the Viper s850, its gripper, a table, one placing area and the held
object in PyBullet, served as a Zenoh arm node with the keys of docs/protocol.md (the same as
the hardware driver's) plus ``{prefix}/sim/ground_truth``. See sim_backend/README.md.

- :mod:`sim_backend.config`: the ``[sim]`` table of the daemon's TOML file
- :mod:`sim_backend.cell`: the PyBullet world and its controller, stepped at a fixed rate
- :mod:`sim_backend.node`: the Zenoh node (``placebot sim``)
- :mod:`sim_backend.render`: a picture of the scene
"""
