"""The cell's own security: the ``[security]`` configuration, Zenoh's mutual TLS, user/password
authentication and access control generated from it, the cell's certificates
(``placebot security init``), and the per-client rate limit."""
