"""The Adept Viper s850 on its SmartController (eV+): the framed TCP protocol
(:mod:`drivers.viper.wire`), the eV+ server program (``placebot_server.v2``), the PC-side
Zenoh arm node (:mod:`drivers.viper.node`), the gripper on the controller's digital I/O
(:mod:`drivers.viper.gripper_io`) and a controller emulator (:mod:`drivers.viper.emulator`).
The protocol is documented in ``drivers/viper/README.md``."""
