"""Files in and out: one module per format, its reader and writer side by side, one registry over them.

:func:`load` reads any model file (URDF, xacro, MJCF, SDFormat, POE matrix or JSON, D-H JSON/CSV/YAML; :func:`loads`
its text) into a
:class:`Source`; :func:`export` writes a D-H table in any format of :data:`REGISTRY`.  Every read and
write goes through :mod:`poe2dh.formats._io` (size bound, strict JSON and XML, atomic writes).
"""

from poe2dh.formats import display  # noqa: F401  (fills the core's renderer table: print(model))
from poe2dh.formats.registry import (
    FORMATS,
    REGISTRY,
    Format,
    Source,
    convert_source,
    export,
    load,
    loads,
    read_table,
)

__all__ = ["FORMATS", "Format", "REGISTRY", "Source", "convert_source", "export", "load", "loads", "read_table"]
