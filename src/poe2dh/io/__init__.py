"""The front door: :func:`load` (a model file; :func:`loads` its text) -> :class:`Source`, :func:`export`
(a table -> text of any format of :data:`REGISTRY`), and the registry that maps file kinds to readers and
``--format`` names to writers.

Every read and write below it goes through :mod:`poe2dh.textio` (size bound, strict JSON and XML,
atomic writes).
"""

from poe2dh.io.registry import (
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
