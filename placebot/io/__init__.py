"""File and payload I/O helpers: atomic writes, TOML reading, strict JSON."""
