"""formats.urdf."""
