"""formats.mjcf."""
