"""The place-request daemon: its protocol (keys, JSON payloads and their schemas, error
codes), TOML configuration, the request queue and worker, the pipeline of stages (rank,
verify, plan, execute), sd_notify and the daemon process itself. See docs/protocol.md."""
